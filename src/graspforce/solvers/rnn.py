"""``method="rnn"``: the recurrent (dual projection) neural network of the GFO literature.

Xia, Wang & Fok, "Grasping-force optimization for multifingered robotic hands using a
recurrent neural network", IEEE Trans. Robotics and Automation 20(3):549-554, 2004, solve the
quadratic GFO with its exact (quadratic) friction cones by a recurrent network whose state
converges globally to the optimum.  graspforce implements the network in its dual
(projection) form on graspforce's own problem.  In scaled variables x = W lambda:

    minimise ||x||^2  s.t.  E x = beta,  a_j^T x <= c_j  (torque rows),  x_i in C_i

with E (r x m) the orthonormal rows of G W^-1 = U S V^T (E = V_r^T, beta = -S_r^-1 U_r^T g:
the same equilibrium, whitened so every neuron has the same time constant), a_j the
normalised columns of +/- W^-1 J for each finite torque limit, C_i contact i's exact cone
(HF circular, SF elliptic) intersected with {x_n >= f_min}.  The neurons are the multipliers
w = (y, nu), y in R^r, nu >= 0; the output layer is the per-contact projection

    x(w) = P_C(-A^T w / 2),     A = [E; a_j^T],  c = [beta; c_j]

(graspforce's compiled cone projections, :mod:`graspforce.realtime.cones`), and the state
follows the projection dynamics

    dw/dt = kappa ( P_W(w + A x(w) - c) - w ),      P_W: clip nu at 0,

i.e. the projected gradient flow of the concave dual D(w) (grad D = A x(w) - c).  Its
equilibria are exactly the KKT points; D is concave with a Lipschitz gradient, so the flow
converges to the dual optimum for every feasible load.  Torque limits are handled as the
network allows: each finite limit is one more neuron, kept >= 0 by the projection.

Integration: scipy's ``solve_ivp`` in dimensionless time (kappa = 1), by default LSODA.  The
flow is stiff: its rates are the eigenvalues of A dP A^T / 2, 1/2 along directions where every
contact is strictly inside its cone but down to 1e-5 and below along weakly curved directions
(soft fingers' torsion, released contacts), so the last digits take 1e4-1e6 time constants.
An explicit scheme (RK45) is stability-limited to steps ~ 1/kappa there and its step-size
chatter keeps the state at the error tolerance (it stalls at residual ~ rtol, measured); LSODA
switches to BDF with a finite-difference Jacobian of the (r + q)-neuron field and follows the
slow modes with large steps.  The run ends with a terminal event on the network's convergence
criterion

    || P_W(w + A x(w) - c) - w ||_inf <= tol * max(|beta|_inf, |x|_inf)

(the distance from equilibrium, relative to the problem's own force scale).  The answer is
``optimal`` only when that criterion was met AND the forces pass the exact-constraint check
and their :class:`~graspforce.Certificate` (multipliers recovered from the primal) holds;
the time horizon (``t_max``) or the evaluation budget (``max_evals``)
running out gives ``max_iterations``.  An infeasible load has no equilibrium (D is unbounded)
and ends as ``max_iterations`` too: the network cannot prove infeasibility.
"""

from __future__ import annotations

import warnings
from functools import cache
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..core.problem import ForceProblem
from ..core.solution import Certificate
from ..core.status import Status
from ..core.tolerances import RANK_RTOL
from ..errors import InputError
from .base import MethodSolver, RawResult
from .registry import register

__all__ = ["RnnSolver", "dual_rows"]


_INTEGRATORS = ("LSODA", "BDF", "Radau", "RK45", "DOP853")


#: solve_ivp status -> graspforce status: 1 the convergence event fired, 0 the horizon ended,
#: -1 the integrator failed (the network never reached equilibrium either way)
_IVP_STATUS = {1: Status.OPTIMAL, 0: Status.MAX_ITERATIONS, -1: Status.MAX_ITERATIONS}


class _Budget(Exception):
    """Raised inside the vector field when the evaluation budget is spent."""


def dual_rows(problem: ForceProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(A, S, c_torque, r): the network's constraint rows in scaled variables x = W lambda.

    A (r + q, m): r orthonormal equilibrium rows then q normalised torque rows; S (r, 6) maps
    the load to beta = -S g; c_torque (q,) the torque rows' right-hand sides.
    """
    p = problem
    winv = 1.0 / p.weights
    u, s, vt = np.linalg.svd(p.G * winv)
    r = int(np.sum(s > RANK_RTOL * max(s[0], 1e-300)))
    rows, rhs = [vt[:r]], []
    lim = p.limit_rows  # torque rows, and an actuation's actuator and equality rows
    if lim.n_rows:
        Js = lim.matrix * winv[:, None]
        for j in range(Js.shape[1]):
            nrm = float(np.linalg.norm(Js[:, j]))
            if nrm == 0.0:
                continue  # tau_j = 0 always; handled by the feasibility pre-check
            # an equality row (lower == upper) gives both rows: its multiplier is their
            # difference, and the network's dual stays bound-constrained
            if np.isfinite(lim.upper[j]):
                rows.append(Js[:, j][None, :] / nrm)
                rhs.append(lim.upper[j] / nrm)
            if np.isfinite(lim.lower[j]):
                rows.append(-Js[:, j][None, :] / nrm)
                rhs.append(-lim.lower[j] / nrm)
    S = (u[:, :r] / s[:r]).T
    return np.vstack(rows), S, np.array(rhs, dtype=float), r


@cache
def _output_layer():  # compiled once per process, on first use (numba import is lazy)
    from numba import njit

    from ..realtime.cones import project_contact

    @njit
    def output(w, A, kinds, offs, mu, d3, f, z, x, J, th):
        """x = P_C(-A^T w / 2), contact by contact (writes z, x)."""
        m = z.shape[0]
        for j in range(m):
            z[j] = 0.0
        for i in range(w.shape[0]):
            c = -0.5 * w[i]
            if c != 0.0:
                for j in range(m):
                    z[j] += c * A[i, j]
        for c in range(kinds.shape[0]):
            o = offs[c]
            s = 3 if kinds[c] == 0 else 4
            zc, xc = z[o : o + s], x[o : o + s]
            project_contact(kinds[c], zc, mu[c], d3[c], f[c], xc, J, False, th, c)

    return output


@register("rnn")
class RnnSolver(MethodSolver):
    """The dual projection network; options ``tol`` (1e-11), ``t_max`` (horizon in units of
    the network's time constant, 1e9), ``max_evals`` (vector-field evaluations, 50000),
    ``rtol`` / ``atol`` (integrator error control, atol relative to the force scale, 1e-8 /
    1e-12) and ``integrator`` (a ``solve_ivp`` method, "LSODA")."""

    supports_actuation = True  # its rows are problem.limit_rows (dual_rows)

    def __init__(
        self,
        problem: ForceProblem,
        tol: float = 1e-11,
        t_max: float = 1e9,
        max_evals: int = 50_000,
        rtol: float = 1e-8,
        atol: float = 1e-12,
        integrator: str = "LSODA",
    ) -> None:
        super().__init__(problem)
        for name, v in (("tol", tol), ("t_max", t_max), ("rtol", rtol), ("atol", atol)):
            if not isinstance(v, int | float) or not np.isfinite(v) or v <= 0:
                raise InputError(f"rnn option {name} must be a finite number > 0, got {v!r}")
        if isinstance(max_evals, bool) or not isinstance(max_evals, int) or max_evals < 1:
            raise InputError(f"rnn option max_evals must be a positive integer, got {max_evals!r}")
        if integrator not in _INTEGRATORS:
            raise InputError(
                f"rnn option integrator must be one of {', '.join(_INTEGRATORS)}, "
                f"got {integrator!r}"
            )
        self.integrator = integrator
        p = problem
        if "soft" in p.models and p.torsion_weight <= 0.0:
            raise InputError("method 'rnn' needs torsion_weight > 0 for soft contacts")
        self.tol, self.t_max, self.max_evals = float(tol), float(t_max), max_evals
        self.rtol, self.atol = float(rtol), float(atol)
        self.A, self.S, self.c_torque, self.r = dual_rows(p)
        self.kinds = np.array([md.kind for md in p.models], dtype=np.int64)
        self.offs = p.offsets[:-1].astype(np.int64)
        soft = self.kinds == 1
        tors = np.where(soft, p.torsion, 1.0)
        self.d3 = np.where(soft, 1.0 / (tors * max(p.torsion_weight, 1e-300)), 0.0)
        self.mu = np.ascontiguousarray(p.mu, dtype=float)
        self.f = np.ascontiguousarray(p.min_normal, dtype=float)
        self.winv = 1.0 / p.weights
        self._output = _output_layer()
        self.output(np.zeros(self.A.shape[0]))  # compile now, not inside the first solve

    # ------------------------------------------------------------------ network
    def output(self, w: np.ndarray) -> np.ndarray:
        """The output layer x(w) = P_C(-A^T w / 2) (m,), scaled forces."""
        m = self.problem.n_vars
        z, x = np.zeros(m), np.zeros(m)
        J = np.zeros((4, 4))
        th = np.zeros(len(self.kinds))
        self._output(w, self.A, self.kinds, self.offs, self.mu, self.d3, self.f, z, x, J, th)
        return x

    def field(self, w: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(dw/dt with kappa = 1, x(w)): P_W(w + A x(w) - c) - w."""
        x = self.output(w)
        step = w + self.A @ x - c
        step[self.r :] = np.maximum(step[self.r :], 0.0)
        return step - w, x

    def _integrate(self, rhs: Any, event: Any, w0: np.ndarray, scale: float) -> Any:
        """solve_ivp from w0 over [0, t_max] with the terminal convergence event."""
        with warnings.catch_warnings():
            # LSODA warns on repeated corrector failures; the run's status reports them
            warnings.simplefilter("ignore", UserWarning)
            return solve_ivp(
                rhs,
                (0.0, self.t_max),
                w0,
                method=self.integrator,
                events=event,
                rtol=self.rtol,
                atol=self.atol * scale,
            )

    def _solve(self, g: np.ndarray) -> RawResult:
        c = np.concatenate([-self.S @ g, self.c_torque])
        scale0 = max(float(np.abs(c[: self.r]).max()), 1e-300)
        evals = [0]

        def rhs(_t: float, w: np.ndarray) -> np.ndarray:
            evals[0] += 1
            if evals[0] > self.max_evals:
                raise _Budget
            return self.field(w, c)[0]

        def residual(w: np.ndarray) -> float:
            dw, x = self.field(w, c)
            scale = max(scale0, float(np.abs(x).max()))
            return float(np.abs(dw).max()) / scale

        def converged(_t: float, w: np.ndarray) -> float:
            return residual(w) - self.tol

        converged.terminal = True  # type: ignore[attr-defined]
        w0 = np.zeros(self.A.shape[0])
        info: dict[str, Any] = {"integrator": self.integrator}
        try:
            res = self._integrate(rhs, converged, w0, scale0)
            w, status = res.y[:, -1], _IVP_STATUS[res.status]
            info["network_time"] = float(res.t[-1])
            if res.status == -1:
                info["integrator_message"] = str(res.message)
        except _Budget:
            w, status = None, "max_iterations"
            info["reason"] = f"vector-field evaluation budget ({self.max_evals}) spent"
        info["evaluations"] = evals[0]
        if w is None:
            return None, status, evals[0], info
        info["residual"] = residual(w)
        if status != "optimal":
            info["reason"] = (
                f"network not at equilibrium after t = {info['network_time']:.3g} time constants "
                f"(residual {info['residual']:.2e} > tol {self.tol:.1e})"
            )
        info["multipliers"] = w.copy()
        lam = self.winv * self.output(w)
        # the certificate (multipliers recovered from the primal, judged like every method's)
        cert = Certificate.from_primal(self.problem, g, lam) if status == "optimal" else None
        return lam, status, evals[0], info, cert
