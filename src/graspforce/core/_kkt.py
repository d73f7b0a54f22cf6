"""The KKT arithmetic behind :class:`graspforce.core.solution.Certificate` (internal helpers).

Scale, primal violations of the exact constraints, dual cones, the Lagrangian's multipliers
and complementarity gap, the binding/released/sliding sets (the recovery of multipliers from
a primal answer's active set is :mod:`graspforce.core._multipliers`).  Conventions (the
Lagrangian, the scale s, the tolerances) are in :mod:`graspforce.core.solution`'s docstring; this
module only computes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .checks import check_vector

if TYPE_CHECKING:  # only for annotations: the core's data modules are not imported
    from .problem import ForceProblem

__all__ = [
    "QUADRATIC",
    "SUM",
    "dual_cone_violation",
    "primal_violations",
    "relative",
    "tolerance_scale",
]  # fmt: skip

QUADRATIC, SUM = "quadratic", "sum"


def relative(value: float, scale: float) -> float:
    """value / scale, with 0 / 0 = 0 (a zero problem has exact zero residuals)."""
    if scale > 0:
        return float(value) / scale
    return 0.0 if value == 0 else float("inf")


def tolerance_scale(problem: ForceProblem, wrench: np.ndarray, lam: np.ndarray) -> float:
    """The tolerance scale s = max(|g|_inf, max f_min, |lambda|_inf) [N]: the force every
    relative tolerance is measured against (``Solution.scale``, ``Certificate.scale``)."""
    parts = [np.abs(wrench).max(), np.max(problem.min_normal, initial=0.0)]
    if np.all(np.isfinite(lam)):
        parts.append(np.abs(lam).max(initial=0.0))
    return float(max(parts))


def limit_tolerance_scale(problem: ForceProblem) -> float:
    """max_j |b_j| / ||R_:,j||_1 over the finite bounds b of the limit rows [N]: the contact
    force a row's right-hand side asks for (the scale of a zero load that the limits alone
    make infeasible, e.g. a spring no actuator can hold; 0 without such rows)."""
    rows = problem.limit_rows
    if not rows.n_rows:
        return 0.0
    b = np.concatenate([rows.lower, rows.upper])
    col = np.concatenate([rows.scale, rows.scale])
    ok = np.isfinite(b) & (col > 0)
    return float(np.max(np.abs(b[ok]) / col[ok], initial=0.0))


def _torque_scale(problem: ForceProblem, s: float) -> np.ndarray:
    """(n,) s ||R_:,j||_1: the scale of limit row j (a joint's torque [N m], an actuator's
    force in its unit, an equality row's torque) (R: ``problem.limit_rows``)."""
    return s * problem.limit_rows.scale


def _max_normal(problem: ForceProblem) -> np.ndarray | None:
    return getattr(problem, "max_normal", None)


# ------------------------------------------------------------------------------- primal side
def primal_violations(problem: ForceProblem, wrench: np.ndarray, lam: np.ndarray) -> dict:
    """Absolute violations of the exact constraints: equilibrium [N, N m], cone [N] (worst
    negative margin), normal [N] (f_min shortfall or f_max excess), torque (n,): the excess
    of every limit row (``problem.limit_rows``: joints [N m], actuators, equality rows)."""
    p = problem
    ln = lam[p.normal_index]
    normal = np.max(p.min_normal - ln, initial=0.0)
    fmax = _max_normal(p)
    if fmax is not None:
        normal = max(normal, float(np.max(ln - fmax, initial=0.0)))
    torque = p.limit_rows.excess(lam)
    return {
        "equilibrium": float(np.abs(p.G @ lam + wrench).max()),
        "cone": float(max(0.0, -p.cone_margins(lam).min())),
        "normal": float(max(0.0, normal)),
        "torque": torque,
    }


def _relative_torque(problem: ForceProblem, excess: np.ndarray, s: float) -> float:
    """Worst limit row's excess over its scale s ||R_:,j||_1 (0 / 0 = 0)."""
    if not excess.size:
        return 0.0
    ts = _torque_scale(problem, s)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(ts > 0, excess / np.where(ts > 0, ts, 1.0), np.where(excess > 0, np.inf, 0))
    return float(rel.max())


def _primal_relative(problem: ForceProblem, v: dict, s: float) -> float:
    worst = relative(max(v["equilibrium"], v["cone"], v["normal"]), s)
    return max(worst, _relative_torque(problem, v["torque"], s))


# --------------------------------------------------------------------------------- dual side
def dual_cone_violation(problem: ForceProblem, z: np.ndarray) -> np.ndarray:
    """(n_c,) how far each z_i is outside the dual cone K_i* (0 inside), in units of z.

    K_i = {x : D_i x in SOC} (D = ``problem.cone_scaling``), so K_i* = D_i SOC and
    z_i in K_i* iff u = D_i^-1 z_i has u_0 >= ||u_1:||.  The violation is
    max(0, ||u_1:|| - u_0) scaled back to z's units by D_i's normal entry.
    """
    p = problem
    d = p.cone_scaling
    u = z / d
    ni = p.normal_index
    return np.maximum(p.tangential_norms(u) - u[ni], 0.0) * d[ni]


def _objective(problem: ForceProblem, lam: np.ndarray, kind: str) -> tuple[float, np.ndarray]:
    """(f(lambda), grad f(lambda))."""
    if kind == QUADRATIC:
        w2 = problem.weights**2
        return float(lam @ (w2 * lam)), 2.0 * w2 * lam
    if kind == SUM:
        grad = np.zeros(problem.n_vars)
        grad[problem.normal_index] = 1.0
        return float(lam[problem.normal_index].sum()), grad
    raise InputError(f"objective kind must be {QUADRATIC!r} or {SUM!r}, got {kind!r}")


def _checked(problem: ForceProblem, wrench: Any, forces: Any, objective: str):
    """(g (6,), lambda (m,)) as float arrays; InputError/DimensionError on bad values."""
    if objective not in (QUADRATIC, SUM):
        raise InputError(f"objective must be {QUADRATIC!r} or {SUM!r}, got {objective!r}")
    g = _vector("wrench", wrench, 6)
    lam = _vector("forces (stacked lambda)", forces, problem.n_vars)
    return g, lam


def _vector(name: str, x: Any, n: int) -> np.ndarray:
    """check_vector, skipped for a finite float64 array of the right shape (the solvers')."""
    if isinstance(x, np.ndarray) and x.shape == (n,) and x.dtype == np.float64:
        if np.isfinite(x).all():
            return x
    return check_vector(name, x, n)


def _finite_part(nu: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """nu where the limit is finite, 0 where it is absent (no constraint, no multiplier)."""
    return np.where(np.isfinite(limit), nu, 0.0)


def _complementarity(values: np.ndarray, nu: np.ndarray) -> float:
    """sum nu_j values_j over the rows that exist (finite values)."""
    ok = np.isfinite(values)
    return float(nu[ok] @ values[ok])


@dataclass(frozen=True)
class _Multipliers:
    y: np.ndarray
    nu_lower: np.ndarray
    nu_upper: np.ndarray
    nu_min: np.ndarray
    nu_max: np.ndarray

    @classmethod
    def of(cls, problem: ForceProblem, y, nu_lower, nu_upper, nu_min, nu_max) -> _Multipliers:
        """nu_lower / nu_upper over the stacked limit rows (``problem.limit_rows``, n,: the
        joints' (k,) alone without an actuation)."""
        p, k, nc = problem, problem.limit_rows.n_rows, problem.n_contacts

        def vec(name: str, x: Any, n: int) -> np.ndarray:
            if x is None:
                return np.zeros(n)
            if isinstance(x, np.ndarray) and x.shape == (n,) and x.dtype == np.float64:
                return x  # the solvers' own arrays: already checked
            return check_vector(name, x, n)

        lo, up = vec("nu_lower", nu_lower, k), vec("nu_upper", nu_upper, k)
        if k:
            rows = p.limit_rows
            lo, up = _finite_part(lo, rows.lower), _finite_part(up, rows.upper)
        fmin = np.where(p.min_normal > 0, vec("nu_min", nu_min, nc), 0.0)
        fmax = vec("nu_max", nu_max, nc)
        if _max_normal(p) is not None:
            fmax = _finite_part(fmax, _max_normal(p))
        else:
            fmax = np.zeros(nc)
        return cls(vec("y (equilibrium multipliers)", y, 6), lo, up, fmin, fmax)

    def cone_dual(self, problem: ForceProblem, grad: np.ndarray) -> np.ndarray:
        """z from stationarity (module docstring)."""
        p = problem
        z = grad + p.G.T @ self.y
        if self.nu_upper.size:
            z = z + p.limit_rows.matrix @ (self.nu_upper - self.nu_lower)
        z[p.normal_index] += self.nu_max - self.nu_min
        return z

    def negative_part(self, problem: ForceProblem) -> float:
        """Worst negative multiplier, in units of grad f (limit rows' times ||R_:,j||_1)."""
        worst = max(0.0, -np.min(self.nu_min, initial=0.0), -np.min(self.nu_max, initial=0.0))
        if self.nu_upper.size:
            col = problem.limit_rows.scale
            worst = max(
                worst, float(np.max(-np.minimum(self.nu_lower, self.nu_upper) * col, initial=0.0))
            )
        return float(worst)


def _gap(problem: ForceProblem, wrench, lam, m: _Multipliers, z: np.ndarray) -> float:
    """f(lambda) - L(lambda) = -y^T(G lambda + g) + complementarity products + z^T lambda."""
    p = problem
    gap = -float(m.y @ (p.G @ lam + wrench)) + float(z @ lam)
    ln = lam[p.normal_index]
    gap += _complementarity(ln - p.min_normal, m.nu_min)
    if _max_normal(p) is not None:
        gap += _complementarity(_max_normal(p) - ln, m.nu_max)
    rows = p.limit_rows
    if rows.n_rows:
        tau = rows.values(lam)
        gap += _complementarity(rows.upper - tau, m.nu_upper)
        gap += _complementarity(tau - rows.lower, m.nu_lower)
    return gap


def _index(mask: np.ndarray) -> np.ndarray:
    return np.nonzero(mask)[0].astype(np.intp)


def _sets(problem, lam, s, margins, tol) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(binding limit rows, released, sliding) index arrays (module docstring); the binding
    rows index ``problem.limit_rows`` (joints first, then actuators; equality rows never
    count as binding: they hold for every answer)."""
    p = problem
    rows = p.limit_rows
    binding = np.zeros(rows.n_rows, dtype=bool)
    if rows.n_rows:
        tau, band = rows.values(lam), tol * _torque_scale(p, s)
        with np.errstate(invalid="ignore"):
            binding = (np.abs(tau - rows.upper) <= band) | (np.abs(tau - rows.lower) <= band)
        binding &= ~rows.is_equality
    released = lam[p.normal_index] <= p.min_normal + tol * s
    sliding = (np.asarray(margins) <= tol * s) & ~released
    return _index(binding), _index(released), _index(sliding)


def _ray_constant(p: ForceProblem, m: _Multipliers) -> float:
    """nu_U^T tau_U - nu_L^T tau_L - nu_f^T f_min + nu_x^T f_max over the existing rows."""
    c = -_complementarity(p.min_normal, m.nu_min)
    if _max_normal(p) is not None:
        c += _complementarity(_max_normal(p), m.nu_max)
    rows = p.limit_rows
    if rows.n_rows:
        c += _complementarity(rows.upper, m.nu_upper)
        c -= _complementarity(rows.lower, m.nu_lower)
    return c
