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
y = 0 (the pseudoinverse solution), in units of the load's scale s = max(|g|_inf, f_min,
f_max / 10) (lambda = s lambda^; V is homogeneous of degree -2, so V's size, the trust radius
and the iteration count are the same for a micronewton and a meganewton load, and the
answer scales exactly with it).  k continuation: when the stationary point breaks an exact
constraint it lies where v is its quadratic continuation (s > -k), which is coarser than
a narrow feasible set (mu = 1e-3, a torque window 1e-3 of the load); k is then divided by
10 and the minimisation continued from there, at most 6 times (``info["k"]`` is the k
used).  v does not depend on k below -k, so an answer whose constraints all have slack
beyond k is Bicchi's minimiser whatever k.  The status is ``optimal`` when the cost's own
stationarity holds, ||dV/dy||_inf <= tol sum_ij |v'(sigma_ij)| (the gradient cancels to
round-off relative to its terms), and the forces pass the exact-constraint check (a
stationary point outside the feasible set means the load is probably infeasible: the
barrier cannot prove it, so the status is then ``numerical_error`` with that reason).
``Solution.objective`` is V (``objective_kind`` "barrier").  Hard and soft contacts (soft:
the extension above).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize

from ..core.conic_form import unit_limit_rows
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..errors import InputError
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["BarrierSolver", "barrier_terms"]

#: k's continuation when the stationary point breaks a constraint: k x 0.1, at most 6 times
#: (down to 1e-6 of the given k; a load still unheld then is probably infeasible)
_K_SHRINK, _K_STEPS = 0.1, 7


def barrier_terms(s: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """v(s), v'(s), v''(s) elementwise (SGVcost's barrier with its quadratic continuation)."""
    a, b, c = 3.0 / (2.0 * k**4), 4.0 / k**3, 3.0 / k**2
    inner = s < -k
    safe = np.where(inner, s, -k)
    v = np.where(inner, 0.5 / safe**2, a * s * s + b * s + c)
    dv = np.where(inner, -1.0 / safe**3, 2.0 * a * s + b)
    d2v = np.where(inner, 3.0 / safe**4, 2.0 * a)
    return v, dv, d2v


def _internal(problem: ForceProblem, basis: ArrayLike | None) -> np.ndarray:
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
        internal_basis: ArrayLike | None = None,
    ) -> None:
        super().__init__(problem)
        exact = int(problem.limit_rows.is_equality.sum())
        if exact:
            # a barrier needs an interior: the equality rows (lower == upper) have none
            raise InputError(
                "method 'barrier' takes an actuation's actuator limits but not its equality "
                f"rows ({exact} here: the joint torques an underactuated mechanism cannot "
                "make); use method='socp', or give the Actuation a tolerance > 0"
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
        """Unit rows a_j lambda <= c_j (both sides of every finite limit) of the problem's
        limit rows, torque limits and an actuation's actuator limits, from the conic form
        (:func:`graspforce.core.conic_form.unit_limit_rows` with W = I: each row divided by
        its 2-norm, so sigma = a_j lambda - c_j is in [N]).  A row no force moves is left
        out (it is constant; the exact-constraint check judges it)."""
        p = self.problem
        rows, rhs, _ = unit_limit_rows(p.limit_rows, np.ones(p.n_vars))
        return rows, rhs

    # ----------------------------------------------------------------- the cost
    def _blocks(self) -> None:
        """Index map lambda -> (n_c, 4) padded blocks (hard contacts: a zero 4th entry) and the
        scaling S of the friction-angle term: (1, 1, 1, mu/mu_t) soft, (1, 1, 1, 0) hard."""
        p = self.problem
        pos = np.full((p.n_contacts, 4), p.n_vars)  # n_vars: the padding slot
        scale = np.ones((p.n_contacts, 4))
        for i, md in enumerate(p.models):
            pos[i, : md.size] = np.arange(p.offsets[i], p.offsets[i + 1])
            scale[i, 3] = p.mu[i] / p.torsion[i] if md.soft else 0.0
        self._pos, self._scale = pos, scale
        self._real = pos < p.n_vars

    def cost(
        self, lam: np.ndarray, f_max: float, k: float, unit: float = 1.0
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """(V, dV/dlambda (m,), d2V/dlambda2 (m, m)) at stacked forces lambda.

        ``unit`` [N]: lambda, f_max and k are in units of it (the problem's own f_min and
        torque limits are divided by it); 1 for SI units.  V is homogeneous of degree -2
        (v(c s; c k) = v(s; k) / c^2, for both branches), so V_SI(c lambda) = V(lambda) / c^2.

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
            [self.f_min / unit - ln, nf - f_max, nu * self.cos_mu - ln,
             self.rows @ lam - self.rhs / unit]
        )  # fmt: skip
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
        # the minimisation runs in units of the load's own scale (lambda = scale lambda^):
        # V's values, gradient and Hessian then have size 1 whatever the load, so the trust
        # region's radius, its tolerances and the iteration count do not depend on the load
        # (in SI units they scale as scale^-2, ^-3, ^-4: a 1e6 N load left the trust region
        # at radius 1 N crawling towards forces of 1e6 N until its 500 iterations ran out)
        f_hat = f_max / scale
        base = -(p.pinv @ g) / scale
        N = self.N
        if N.shape[1] == 0:  # no internal forces: the pseudoinverse answer is the only one
            V = self.cost(base, f_hat, self.k, scale)[0] / scale**2
            return scale * base, "optimal", 0, {"barrier_cost": V, "stationarity": 0.0}
        y, k_hat, nit = np.zeros(N.shape[1]), self.k, 0
        for _ in range(_K_STEPS):
            y, V, stat, res = self._minimise(base, f_hat, k_hat, scale, y)
            nit += int(res.nit)
            lam = scale * (base + N @ y)
            if stat > self.tol or Solution(p, g, lam, "optimal", self.name).check():
                break
            # a stationary point outside the feasible set: it lies where v is its quadratic
            # continuation (a constraint within k of its boundary, or past it), which is
            # coarser than this problem's feasible set (a cone 1e-3 wide, a torque window
            # 1e-3 of the load): a finer k changes v only there, so shrink it and go on
            # from this point (module docstring)
            k_hat *= _K_SHRINK
        info: dict[str, Any] = {
            "barrier_cost": V / scale**2,  # in SI units (cost's docstring)
            "stationarity": stat,
            "f_max": f_max,
            "k": k_hat * scale,
            "optimizer": str(res.message),
        }
        if stat > self.tol:
            info["reason"] = f"barrier not stationary: {stat:.1e} > tol {self.tol:.0e}"
            return lam, "max_iterations", nit, info
        return lam, "optimal", nit, info

    def _minimise(
        self, base: np.ndarray, f_hat: float, k_hat: float, scale: float, y0: np.ndarray
    ) -> tuple[np.ndarray, float, float, Any]:
        """(y, V, stationarity, scipy's result): the barrier's minimum over lambda^ = base +
        N y in units of ``scale`` (:meth:`cost`), from y0."""
        N = self.N

        def fun(y: np.ndarray) -> tuple[float, np.ndarray]:
            V, gl, _ = self.cost(base + N @ y, f_hat, k_hat, scale)
            return V, N.T @ gl

        def hess(y: np.ndarray) -> np.ndarray:
            return N.T @ self.cost(base + N @ y, f_hat, k_hat, scale)[2] @ N

        # V is convex (v convex increasing, each sigma convex): an exact-Hessian trust region
        # converges quadratically near the minimum; gtol tiny, stationarity tested below
        opts = {"gtol": 1e-300, "maxiter": 500}
        res = minimize(fun, y0, jac=True, hess=hess, method="trust-exact", options=opts)
        V, grad = fun(res.x)
        # stationarity relative to the terms' own gradients (each ||d sigma|| <= 2): the sum
        # cancels to zero at the optimum, to round-off of that size at best (a ratio: the
        # same in any units)
        stat = float(np.abs(grad).max() / max(self._gscale, 1e-300))
        return np.asarray(res.x, dtype=float), float(V), stat, res

    def solve(self, wrench: ArrayLike) -> Solution:
        """As every method; the objective reported is the barrier cost V."""
        sol = super().solve(wrench)
        if sol.status == "numerical_error" and sol.info.get("stationarity", np.inf) <= self.tol:
            sol.info["reason"] = (
                "the barrier's stationary point breaks a constraint: the load is probably "
                "infeasible (a barrier cannot prove it)"
            )
        if "barrier_cost" in sol.info:
            sol.objective = sol.info["barrier_cost"]
            sol.objective_kind = "barrier"
        return sol
