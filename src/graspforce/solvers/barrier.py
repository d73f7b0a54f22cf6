"""``method="barrier"``: Bicchi's barrier cost for the internal forces, as SynGrasp's SGVcost.

Bicchi, "On the closure properties of robotic grasping", IJRR 14(4), 1995, and its use in
Gabiccini, Bicchi, Prattichizzo & Malvezzi, "On the role of hand synergies in the optimal
choice of grasping forces", Autonomous Robots 31:235-252, 2011, implemented in SynGrasp's
``SGVcost.m``: with lambda = -G^+ g + E y (E a basis of the controllable internal forces; here,
with no hand stiffness, the whole null space of G), each hard contact i has three constraints
sigma_ij <= 0 (contact frame, n = first axis):

    sigma_i1 = f_min - l_n                      (minimum normal force)       [N]
    sigma_i2 = ||lambda_i|| - f_max             (maximum contact force)      [N]
    sigma_i3 = ||lambda_i|| cos(atan mu) - l_n  (inside the friction angle)  [N]

Soft fingers (not in SGVcost, which is "suitable only for Hard Finger Contact model"; the
extension is the natural one): the friction-angle term uses the scaled force
u_i = S lambda_i = (l_n, l_t, l_o, mu l_m / mu_t), so sigma_i3 = ||u_i|| cos(atan mu) - l_n <= 0
is exactly the elliptic cone (l_t^2 + l_o^2)/mu^2 + l_m^2/mu_t^2 <= l_n^2 (still a convex
norm term); sigma_i2 bounds the force part ||(l_n, l_t, l_o)|| only (l_m is a moment [N m]);
sigma_i1 is unchanged.  For hard contacts S = I and both reduce to the terms above.

The cost is V(y) = sum_ij v(sigma_ij), v(s) = 1 / (2 s^2) for s < -k, else the C^1
quadratic continuation a s^2 + b s + c, a = 3 / (2 k^4), b = 4 / k^3, c = 3 / k^2 (so V is
finite, convex and smooth enough for a quasi-Newton method even from an infeasible start).
graspforce adds one term per finite torque limit, sigma = (tau_j - tau_U,j) / ||J_j|| and
(tau_L,j - tau_j) / ||J_j|| (normalised to [N], like the real-time kernel's rows), so the
answer respects the hand's strength; SGVcost has none.

It minimises a different objective from ``socp``: a barrier keeps every contact AWAY from
every boundary (a "centred" grip, margins on all sides), whereas ``socp`` minimises ||lambda||^2
and so releases contacts and puts others on their cone.  Barrier forces are larger and never
on a boundary.

Controllable subspace: ``internal_basis=E`` (m, r) restricts the internal forces to
lambda = -G^+ g + E y, SynGrasp's E of controllable internal forces (``SGVcost(w, y, pG, E,
...)``).  With hand stiffness, build it with the analysis layer (solvers do not import it)::

    E = gf.analysis.controllable_internal_forces(problem, contact=k_s, joint=k_q)
    gf.solve(problem, g, method="barrier", internal_basis=E)

E must lie in null(G) (||G E|| <= 1e-9 ||G|| ||E||, else InputError); it is orthonormalised
(SVD, rank above 1e-9 of its largest singular value), so any spanning set works.  Without it
the whole null space of G is used.  A load the restricted subspace cannot hold gives a
stationary point that breaks a constraint: not "optimal".

Options: ``f_min`` [N] (default: the problem's min_normal), ``f_max`` (default 10 x the
load's largest component [N]), ``k`` (SynGrasp's 0.01; here relative to the load, k = k x
max(|g|_inf, f_min), so the answer scales with the load), ``tol`` (1e-7).  Minimisation:
scipy's exact-Hessian trust region (``trust-exact``, analytic gradient and Hessian) from
y = 0 (the pseudoinverse solution).  The status is ``optimal`` when the cost's own
stationarity holds, ||dV/dy||_inf <= tol sum_ij |v'(sigma_ij)| (the gradient cancels to
round-off relative to its terms), and the forces pass the exact-constraint check (a
stationary point outside the feasible set means the load is probably infeasible: the
barrier cannot prove it, so the status is then ``numerical_error`` with that reason).
``Solution.objective`` is V.  Hard and soft contacts (soft: the extension above).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..errors import InputError
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["BarrierSolver", "barrier_terms"]


def barrier_terms(s: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """v(s), v'(s), v''(s) elementwise (SGVcost's barrier with its quadratic continuation)."""
    a, b, c = 3.0 / (2.0 * k**4), 4.0 / k**3, 3.0 / k**2
    inner = s < -k
    safe = np.where(inner, s, -k)
    v = np.where(inner, 0.5 / safe**2, a * s * s + b * s + c)
    dv = np.where(inner, -1.0 / safe**3, 2.0 * a * s + b)
    d2v = np.where(inner, 3.0 / safe**4, 2.0 * a)
    return v, dv, d2v


def _internal(problem: ForceProblem, basis: object) -> np.ndarray:
    """Orthonormal basis of span(E), E (m, r) checked to lie in null(G)."""
    m = problem.n_vars
    try:
        E = np.asarray(basis, dtype=float)
    except (TypeError, ValueError) as e:
        raise InputError("barrier option internal_basis must be a numeric (m, r) array") from e
    if E.ndim == 1 and E.size == m:
        E = E[:, None]
    if E.ndim != 2 or E.shape[0] != m or not np.all(np.isfinite(E)):
        raise InputError(
            f"barrier option internal_basis must be a finite ({m}, r) array (one column per "
            f"internal force), got shape {E.shape}"
        )
    if E.shape[1] == 0:
        return np.zeros((m, 0))
    scale = float(np.linalg.norm(problem.G, 2) * np.linalg.norm(E, 2))
    off = float(np.linalg.norm(problem.G @ E, 2))
    if scale == 0.0 or off > 1e-9 * scale:
        raise InputError(
            f"barrier option internal_basis must lie in the null space of G (internal forces: "
            f"G E = 0), got ||G E|| = {off:.3g} against ||G|| ||E|| = {scale:.3g}; build it "
            "with gf.analysis.controllable_internal_forces(problem, contact, joint)"
        )
    u, sv, _ = np.linalg.svd(E, full_matrices=False)
    return u[:, : int(np.sum(sv > 1e-9 * sv[0]))].copy()


@register("barrier")
class BarrierSolver(MethodSolver):
    """Bicchi's barrier (module docstring)."""

    #: actuator limit rows yes (problem.limit_rows); equality rows are refused (no interior)
    supports_actuation = True

    def __init__(
        self,
        problem: ForceProblem,
        f_min: float | None = None,
        f_max: float | None = None,
        k: float = 0.01,
        tol: float = 1e-7,
        internal_basis: object = None,
    ) -> None:
        super().__init__(problem)
        if problem.limit_rows.n_equalities:
            # a barrier needs an interior: the equality rows (lower == upper) have none
            raise InputError(
                "method 'barrier' takes an actuation's actuator limits but not its equality "
                f"rows ({problem.limit_rows.n_equalities} here: the joint torques an "
                "underactuated mechanism cannot make); use method='socp' for this problem"
            )
        for name, v in (("f_min", f_min), ("f_max", f_max)):
            if v is not None and (not np.isfinite(v) or v < 0):
                raise InputError(f"barrier option {name} must be a finite number >= 0 [N]")
        for name, v in (("k", k), ("tol", tol)):
            if not np.isfinite(v) or v <= 0:
                raise InputError(f"barrier option {name} must be a finite number > 0")
        p = problem
        self.f_min = p.min_normal.copy() if f_min is None else np.full(p.n_contacts, float(f_min))
        self.f_max, self.k, self.tol = f_max, float(k), float(tol)
        self.cos_mu = 1.0 / np.sqrt(1.0 + p.mu**2)
        self.N = p.null_space if internal_basis is None else _internal(p, internal_basis)
        self.rows, self.rhs = self._torque_rows()
        self._blocks()

    def _torque_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """Normalised rows a_j lambda <= c_j (both sides of every finite limit) of the
        problem's limit rows: torque limits, and an actuation's actuator limits."""
        p = self.problem
        lim = p.limit_rows
        rows, rhs = [], []
        for j in range(lim.n_rows):
            col = lim.matrix[:, j]
            nrm = float(np.linalg.norm(col))
            if nrm == 0.0:
                continue
            if np.isfinite(lim.upper[j]):
                rows.append(col / nrm)
                rhs.append(lim.upper[j] / nrm)
            if np.isfinite(lim.lower[j]):
                rows.append(-col / nrm)
                rhs.append(-lim.lower[j] / nrm)
        return np.array(rows).reshape(-1, p.n_vars), np.array(rhs)

    # ----------------------------------------------------------------- the cost
    def _blocks(self) -> None:
        """Index map lambda -> (n_c, 4) padded blocks (hard contacts: a zero 4th entry) and the
        scaling S of the friction-angle term: (1, 1, 1, mu/mu_t) soft, (1, 1, 1, 0) hard."""
        p = self.problem
        pos = np.full((p.n_contacts, 4), p.n_vars)  # n_vars: the padding slot
        scale = np.ones((p.n_contacts, 4))
        for i, md in enumerate(p.models):
            size = 4 if md == "soft" else 3
            pos[i, :size] = np.arange(p.offsets[i], p.offsets[i] + size)
            scale[i, 3] = p.mu[i] / p.torsion[i] if md == "soft" else 0.0
        self._pos, self._scale = pos, scale
        self._real = pos < p.n_vars

    def cost(self, lam: np.ndarray, f_max: float, k: float) -> tuple[float, np.ndarray, np.ndarray]:
        """(V, dV/dlambda (m,), d2V/dlambda2 (m, m)) at stacked forces lambda.

        Per contact, with f = (l_n, l_t, l_o) and u = S lambda_i (module docstring), unit
        vectors f^ and u^, e_n the normal axis: d sigma_1 = -e_n, d sigma_2 = (f^, 0),
        d sigma_3 = cos(atan mu) S u^ - e_n; d2 ||f|| = (I - f^ f^T) / ||f|| on the force
        part, d2 ||u|| = S (I - u^ u^T) S / ||u||; torque rows are linear.
        """
        m = self.problem.n_vars
        L = np.append(np.asarray(lam, dtype=float), 0.0)[self._pos]  # (n_c, 4)
        nc = len(L)
        U = self._scale * L
        nf = np.linalg.norm(L[:, :3], axis=1)
        nu = np.linalg.norm(U, axis=1)
        ln = L[:, 0]
        sig = np.concatenate(
            [self.f_min - ln, nf - f_max, nu * self.cos_mu - ln, self.rows @ lam - self.rhs]
        )
        v, dv, d2v = barrier_terms(sig, k)
        fhat = np.zeros_like(L)
        fhat[:, :3] = L[:, :3] / np.where(nf > 0, nf, 1.0)[:, None]
        uhat = U / np.where(nu > 0, nu, 1.0)[:, None]
        e_n = np.zeros_like(L)
        e_n[:, 0] = 1.0
        ds = (-e_n, fhat, self.cos_mu[:, None] * self._scale * uhat - e_n)
        g4 = sum(dv[j * nc : (j + 1) * nc, None] * ds[j] for j in range(3))
        grad = np.zeros(m + 1)
        np.add.at(grad, self._pos, g4)
        H = np.zeros((m + 1, m + 1))
        cf = dv[nc : 2 * nc] / np.where(nf > 0, nf, 1.0)
        cu = self.cos_mu * dv[2 * nc : 3 * nc] / np.where(nu > 0, nu, 1.0)
        for i in range(nc):
            blk = np.zeros((4, 4))
            blk[:3, :3] = cf[i] * (np.eye(3) - np.outer(fhat[i, :3], fhat[i, :3]))
            S = self._scale[i]
            blk += cu[i] * (np.diag(S * S) - np.outer(S * uhat[i], S * uhat[i]))
            for j in range(3):
                blk += d2v[j * nc + i] * np.outer(ds[j][i], ds[j][i])
            idx = self._pos[i][self._real[i]]
            H[np.ix_(idx, idx)] += blk[np.ix_(self._real[i], self._real[i])]
        grad, H = grad[:m], H[:m, :m]
        if len(self.rhs):
            grad = grad + self.rows.T @ dv[3 * nc :]
            H += (self.rows.T * d2v[3 * nc :]) @ self.rows
        self._gscale = float(np.abs(dv).sum())  # sum of the terms' |v'|: see _solve
        return float(v.sum()), grad, H

    def _solve(self, g: np.ndarray) -> RawResult:
        p = self.problem
        scale = max(
            float(np.abs(g).max()),
            float(self.f_min.max()),
            0.0 if self.f_max is None else 0.1 * self.f_max,
        )
        scale = scale if scale > 0 else 1.0  # no load, no margins: 1 N
        f_max = 10.0 * scale if self.f_max is None else float(self.f_max)
        k = self.k * scale
        base = -p.pinv @ g
        N = self.N
        if N.shape[1] == 0:  # no internal forces: the pseudoinverse answer is the only one
            V = self.cost(base, f_max, k)[0]
            return base, "optimal", 0, {"barrier_cost": V, "stationarity": 0.0}

        def fun(y: np.ndarray) -> tuple[float, np.ndarray]:
            V, gl, _ = self.cost(base + N @ y, f_max, k)
            return V, N.T @ gl

        def hess(y: np.ndarray) -> np.ndarray:
            return N.T @ self.cost(base + N @ y, f_max, k)[2] @ N

        # V is convex (v convex increasing, each sigma convex): an exact-Hessian trust region
        # converges quadratically near the minimum; gtol tiny, stationarity tested below
        opts = {"gtol": 1e-300, "maxiter": 500}
        res = minimize(
            fun, np.zeros(N.shape[1]), jac=True, hess=hess, method="trust-exact", options=opts
        )
        V, grad = fun(res.x)
        # stationarity relative to the terms' own gradients (each ||d sigma|| <= 2): the sum
        # cancels to zero at the optimum, to round-off of that size at best
        stat = float(np.abs(grad).max() / max(self._gscale, 1e-300))
        lam = base + N @ res.x
        info: dict[str, Any] = {
            "barrier_cost": V,
            "stationarity": stat,
            "f_max": f_max,
            "k": k,
            "optimizer": str(res.message),
        }
        if stat > self.tol:
            info["reason"] = f"barrier not stationary: {stat:.1e} > tol {self.tol:.0e}"
            return lam, "max_iterations", int(res.nit), info
        return lam, "optimal", int(res.nit), info

    def solve(self, wrench: object) -> Solution:
        """As every method; the objective reported is the barrier cost V."""
        sol = super().solve(wrench)
        if sol.status == "numerical_error" and sol.info.get("stationarity", np.inf) <= self.tol:
            sol.info["reason"] = (
                "the barrier's stationary point breaks a constraint: the load is probably "
                "infeasible (a barrier cannot prove it)"
            )
        if "barrier_cost" in sol.info:
            sol.objective = sol.info["barrier_cost"]
        return sol
