"""Sensitivities of the optimal contact forces, by implicit differentiation of the KKT system.

At the certified optimum lambda* of  min ||W lambda||^2  s.t.  G lambda + g = 0, cones,
torque and normal-force limits (``socp``), the active set is read from the certificate:

    sliding contact i     c_i(lambda_i) = 0, multiplier nu_i > 0, with
                          HF  c = mu l_n - ||(l_t, l_o)||,
                          SF  c = l_n - ||(l_t/mu, l_o/mu, l_m/mu_t)||   (z_i = nu_i grad c_i)
    released contact      lambda_i = 0 (apex), multipliers z_i strictly inside K_i*
    linear rows           torque rows tau_j = limit, l_n = f_min or f_max (multiplier > 0)

and the KKT equations F(lambda, y, multipliers; theta) = 0

    2 W^2 lambda + G^T y + A_a^T mu_a - sum_i nu_i grad c_i - E_0^T z_0 = 0
    G lambda + g = 0,   A_a lambda = b_a,   c_i(lambda_i) = 0,   E_0 lambda = 0

are differentiated: K d(lambda, y, ...)/d theta = -dF/d theta, one (dense, least-squares)
solve for all parameters.  The Jacobian J is held fixed (torque rows do not move).
Parameters theta (``wrt``):

    "wrench"     g (6,)                                         -> (m, 6)
    "positions"  p_i (3 per contact) [m]; G's moment rows move -> (m, n_c, 3)
    "normals"    tilt of contact i's frame by a small angle [rad]: about o_i (n toward t_i)
                 and about -t_i (n toward o_i); the whole frame R_i rotates -> (m, n_c, 2)
    "mu"         the contact's given mu (planning mu / eta)    -> (m, n_c)

``result.objective[name]`` is d||W lambda*||^2 / d theta (same shape without the m axis).

Where a constraint is weakly active (zero slack AND zero multiplier, within the relative
tolerance ``tol``: a contact about to slide or to release, a joint touching its limit) the
optimum is not differentiable: ``result.differentiable`` is False, ``result.degenerate``
names the constraints, and ``result.one_sided[name] = (right, left)`` holds the one-sided
derivatives (the limits of (lambda(theta + s e) - lambda(theta)) / s for s -> 0+ and 0-),
found per parameter by deciding each degenerate constraint active or not so that the
derivative is consistent on that side (slack derivative >= 0 when inactive, multiplier
derivative >= 0 when active).  ``result[name]`` is then the common value where the two sides
agree and NaN where they do not.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..core.grasp import skew
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..errors import InputError

__all__ = ["ActiveSet", "Gradients", "gradients"]

WRT = ("wrench", "positions", "normals", "mu")


@dataclass(frozen=True)
class ActiveSet:
    """The constraints active at the optimum the derivatives hold at (0-based indices).

    Attributes
    ----------
    sliding : tuple of int
        Contacts on their cone's boundary (about to slide).
    released : tuple of int
        Contacts at the cone's apex (zero force, or at f_min).
    linear : tuple of (str, int)
        Active linear rows as (kind, index), e.g. ("torque_upper", 2).
    """

    sliding: tuple[int, ...] = ()
    released: tuple[int, ...] = ()
    linear: tuple[tuple[str, int], ...] = ()


@dataclass(frozen=True)
class Gradients:
    """d lambda* / d theta per parameter group (module docstring); ``result[name]`` is
    ``result.derivatives[name]``.

    Attributes
    ----------
    solution : Solution
        The ``socp`` optimum the derivatives are taken at.
    derivatives : dict of str to ndarray
        d lambda* / d theta for each requested group ("wrench" (m, 6), "positions"
        (m, n_c, 3), "normals" (m, n_c, 2), "mu" (m, n_c)); NaN where the two one-sided
        derivatives differ.
    objective : dict of str to ndarray
        d ||W lambda*||^2 / d theta per group (the shapes above without the m axis).
    differentiable : bool
        False when a constraint is weakly active (see ``degenerate``).
    degenerate : tuple of str
        The weakly active constraints (empty when differentiable).
    one_sided : dict of str to (ndarray, ndarray)
        (right, left) derivatives per group where not differentiable.
    active : ActiveSet
        The active constraints.
    """

    solution: Solution
    derivatives: dict[str, np.ndarray]
    objective: dict[str, np.ndarray]
    differentiable: bool
    degenerate: tuple[str, ...] = ()
    one_sided: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    active: ActiveSet = field(default_factory=ActiveSet)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.derivatives:
            raise KeyError(f"no derivative {name!r}; computed: {sorted(self.derivatives)}")
        return self.derivatives[name]


# ----------------------------------------------------------------- the cone constraints
def _cone_c(lam: np.ndarray, mu, mut) -> np.ndarray:
    """c(lambda_i) (works for complex lambda / mu: complex-step derivatives)."""
    if lam.shape[0] == 3:
        return mu * lam[0] - np.sqrt(lam[1] ** 2 + lam[2] ** 2)
    return lam[0] - np.sqrt((lam[1] ** 2 + lam[2] ** 2) / mu**2 + lam[3] ** 2 / mut**2)


def _cone_grad(lam: np.ndarray, mu, mut) -> np.ndarray:
    """grad c(lambda_i) (complex-safe)."""
    if lam.shape[0] == 3:
        r = np.sqrt(lam[1] ** 2 + lam[2] ** 2)
        return np.array([mu + 0 * r, -lam[1] / r, -lam[2] / r])
    r = np.sqrt((lam[1] ** 2 + lam[2] ** 2) / mu**2 + lam[3] ** 2 / mut**2)
    return np.array(
        [1 + 0 * r, -lam[1] / (mu**2 * r), -lam[2] / (mu**2 * r), -lam[3] / (mut**2 * r)]
    )


def _complex_step(f, x: np.ndarray, h: float = 1e-30) -> np.ndarray:
    """Jacobian of f at real x by complex steps (exact to round-off), shape f(x).shape + x.shape."""
    cols = []
    for k in range(x.size):
        xc = x.astype(complex)
        xc[k] += 1j * h
        cols.append(np.imag(f(xc)) / h)
    return np.stack(cols, axis=-1)


def _dual_margin(z: np.ndarray, mu: float, mut: float) -> float:
    """Signed margin of z in the dual cone K_i*: HF z_n - mu ||z_tan||, SF z_n -
    ||(mu z_t, mu z_o, mu_t z_m)||."""
    if z.shape[0] == 3:
        return float(z[0] - mu * np.hypot(z[1], z[2]))
    return float(z[0] - np.linalg.norm([mu * z[1], mu * z[2], mut * z[3]]))


# ------------------------------------------------------------------ grasp-matrix partials
def _frame_rotation_axes(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axes a with d n = a x n: tilt toward t (a = o) and toward o (a = -t)."""
    return R[:, 2], -R[:, 1]


def _dG_blocks(problem: ForceProblem):
    """Per contact, the (6, size) derivative of G_i for each position coordinate and tilt."""
    grasp = problem.grasp
    out = []
    for c in grasp.contacts:
        R, size = c.frame, c.size
        arm = c.position - grasp.center
        dpos = []
        for k in range(3):
            d = np.zeros((6, size))
            d[3:, :3] = skew(np.eye(3)[k]) @ R
            dpos.append(d)
        dtilt = []
        for a in _frame_rotation_axes(R):
            dR = skew(a) @ R
            d = np.zeros((6, size))
            d[:3, :3] = dR
            d[3:, :3] = skew(arm) @ dR
            if size == 4:
                d[3:, 3] = dR[:, 0]
            dtilt.append(d)
        out.append((dpos, dtilt))
    return out


# -------------------------------------------------------------------------- the KKT system
class _Active:
    """The active set at lambda* and the data to differentiate around it."""

    def __init__(self, sol: Solution, tol: float):
        p, cert, lam = sol.problem, sol.certificate, sol.lam
        self.p, self.lam = p, lam
        s = cert.scale
        z = np.asarray(cert.cone_multipliers, dtype=float)
        self.y = np.asarray(cert.equilibrium_multipliers, dtype=float)
        self.sliding, self.apex, self.nu = [], [], {}
        self.degenerate: list[tuple[str, int]] = []
        margins = p.cone_margins(lam)
        self.s = s
        for i in range(p.n_contacts):
            sl = slice(p.offsets[i], p.offsets[i + 1])
            zi, li = z[sl], lam[sl]
            mult = np.linalg.norm(zi) / (2 * s)  # multipliers are of the size of 2 lambda
            if li[0] <= tol * s:  # at the apex
                if _dual_margin(zi, p.mu[i], p.torsion[i]) > tol * 2 * s:
                    self.apex.append(i)
                else:
                    self.degenerate.append(("apex", i))
            elif margins[i] <= tol * s:  # on the cone surface
                if mult > tol:
                    self.sliding.append(i)
                    self.nu[i] = zi[0] / (p.mu[i] if li.shape[0] == 3 else 1.0)
                else:
                    self.degenerate.append(("cone", i))
        # linear rows: (kind, index, row vector, slack, multiplier)
        self.rows, self.lin = [], []
        J = p.jacobian
        for side, nus, lim, sign in (
            ("upper", cert.torque_upper_multipliers, p.torque_upper, 1.0),
            ("lower", cert.torque_lower_multipliers, p.torque_lower, -1.0),
        ):
            if J is None or lim is None:
                continue
            tau = J.T @ lam
            for j in np.flatnonzero(np.isfinite(lim)):
                band = s * max(np.abs(J[:, j]).sum(), 1e-300)
                slack = sign * (lim[j] - tau[j])
                self._linear(f"torque_{side}", int(j), sign * J[:, j], slack, nus[j], band, tol)
        e = np.eye(p.n_vars)
        for kind, nus, lim, sign in (
            ("min_normal", cert.normal_lower_multipliers, p.min_normal, -1.0),
            ("max_normal", cert.normal_upper_multipliers, p.max_normal, 1.0),
        ):
            if lim is None or len(nus) == 0:
                continue
            for i in range(p.n_contacts):
                if (kind == "min_normal" and lim[i] <= 0) or not np.isfinite(lim[i]):
                    continue
                n = p.normal_index[i]
                slack = sign * (lim[i] - lam[n])
                self._linear(kind, i, sign * e[n], slack, nus[i], s, tol)

    def _linear(self, kind, idx, row, slack, nu, band, tol) -> None:
        """Active (slack ~ 0, multiplier > tol relative), weakly active (both ~ 0) or not.
        A multiplier's size is relative to 2 s / ||row||_1 (it balances 2 lambda)."""
        if slack > tol * band:
            return
        if nu * np.abs(row).sum() / (2 * self.s) > tol:
            self.lin.append((kind, idx, row))
        else:
            self.degenerate.append((kind, idx))
            self.rows.append((kind, idx, row))

    def names(self) -> list[str]:
        return [f"{k} {i}" for k, i in self.degenerate]


def _kkt(act: _Active, extra_active: dict) -> tuple[np.ndarray, dict]:
    """KKT matrix for the active set plus the degenerate items chosen active."""
    p, lam = act.p, act.lam
    m = p.n_vars
    sliding = list(act.sliding) + [i for (k, i) in extra_active.get("cone", [])]
    apex = list(act.apex) + [i for (k, i) in extra_active.get("apex", [])]
    lin = list(act.lin) + list(extra_active.get("lin", []))
    H = np.diag(2.0 * p.weights**2)
    C, E0 = [], []
    for i in sliding:
        sl = slice(p.offsets[i], p.offsets[i + 1])
        li = lam[sl]
        nu = act.nu.get(i, 0.0)
        hess = _complex_step(lambda x, i=i: _cone_grad(x, p.mu[i], p.torsion[i]), li)
        H[sl, sl] -= nu * hess
        row = np.zeros(m)
        row[sl] = _cone_grad(li, p.mu[i], p.torsion[i])
        C.append(row)
    for i in apex:
        for k in range(p.offsets[i], p.offsets[i + 1]):
            row = np.zeros(m)
            row[k] = 1.0
            E0.append(row)
    A = np.array([r for (_, _, r) in lin]).reshape(-1, m)
    C = np.array(C).reshape(-1, m)
    E0 = np.array(E0).reshape(-1, m)
    blocks = [p.G, A, C, E0]
    B = np.vstack(blocks)
    nb = B.shape[0]
    K = np.zeros((m + nb, m + nb))
    K[:m, :m] = H
    K[:m, m:] = B.T
    K[m:, :m] = B
    layout = {
        "sliding": sliding,
        "apex": apex,
        "lin": lin,
        "n_lin": A.shape[0],
        "n_cone": C.shape[0],
    }
    return K, layout


def _rhs(act: _Active, layout: dict, wrt: tuple[str, ...]) -> dict[str, np.ndarray]:
    """-dF/dtheta for every parameter, per group: (m + rows, n_params)."""
    p, lam, y = act.p, act.lam, act.y
    m = p.n_vars
    n_rows = sum(p.sizes[i] for i in layout["apex"]) + 6 + layout["n_lin"] + layout["n_cone"]
    eq0 = m
    cone0 = m + 6 + layout["n_lin"]
    out: dict[str, np.ndarray] = {}

    def column(dG: np.ndarray | None, i: int | None) -> np.ndarray:
        r = np.zeros(m + n_rows)
        if dG is not None:
            sl = slice(p.offsets[i], p.offsets[i + 1])
            r[sl] -= dG.T @ y  # stationarity: d(G^T y)/d theta
            r[eq0 : eq0 + 6] -= dG @ lam[sl]  # equilibrium: d(G) lambda
        return r

    if "wrench" in wrt:
        R = np.zeros((m + n_rows, 6))
        R[eq0 : eq0 + 6] = -np.eye(6)
        out["wrench"] = R
    if ("positions" in wrt or "normals" in wrt) and p.grasp is None:
        raise InputError("positions/normals derivatives need a problem built from a Grasp")
    if "positions" in wrt or "normals" in wrt:
        parts = _dG_blocks(p)
        if "positions" in wrt:
            out["positions"] = np.stack(
                [column(parts[i][0][k], i) for i in range(p.n_contacts) for k in range(3)], axis=1
            )
        if "normals" in wrt:
            out["normals"] = np.stack(
                [column(parts[i][1][k], i) for i in range(p.n_contacts) for k in range(2)], axis=1
            )
    if "mu" in wrt:
        R = np.zeros((m + n_rows, p.n_contacts))
        eta = p.friction_safety
        for row_k, i in enumerate(layout["sliding"]):
            sl = slice(p.offsets[i], p.offsets[i + 1])
            li, mut = lam[sl], p.torsion[i]
            mu = np.array([p.mu[i]])
            dgrad = _complex_step(lambda u, li=li, mut=mut: _cone_grad(li, u[0], mut), mu)[:, 0]
            dc = _complex_step(lambda u, li=li, mut=mut: np.array([_cone_c(li, u[0], mut)]), mu)
            nu = act.nu.get(i, 0.0)
            R[sl, i] += nu * dgrad / eta  # stationarity: -nu d(grad c)/d mu, moved right
            R[cone0 + row_k, i] -= dc[0, 0] / eta
        out["mu"] = R
    return out


def _solve(K: np.ndarray, R: np.ndarray) -> np.ndarray:
    return np.linalg.lstsq(K, R, rcond=1e-12)[0]


def _shape(name: str, D: np.ndarray, p: ForceProblem) -> np.ndarray:
    """(.., n_params) -> (.., n_c, 3) for positions, (.., n_c, 2) for normals."""
    lead, nc = D.shape[:-1], p.n_contacts
    per = {"positions": 3, "normals": 2}.get(name)
    return D if per is None else D.reshape(*lead, nc, per)


def gradients(
    problem: ForceProblem,
    wrench: ArrayLike,
    wrt: tuple[str, ...] | list[str] = WRT,
    solution: Solution | None = None,
    tol: float = 1e-4,
) -> Gradients:
    """Derivatives of the socp optimum (module docstring).  ``solution``: a certified socp
    answer for this problem and load (solved here when None).  ``tol``: relative size below
    which a slack or a multiplier counts as zero (the interior-point answer puts both near
    sqrt(its gap) ~ 1e-5 at a weakly active constraint)."""
    from ..solvers import solve

    wrt = tuple(wrt)
    bad = [w for w in wrt if w not in WRT]
    if bad or not wrt:
        raise InputError(f"wrt must be a non-empty subset of {WRT}, got {wrt!r}")
    if not isinstance(problem, ForceProblem):
        raise InputError(f"problem must be a ForceProblem, got {type(problem).__name__}")
    if problem.actuation is not None:
        # the KKT system below has rows for the joints' torque limits only
        raise InputError(
            "gradients does not support an actuation model (gf.Actuation) yet: its KKT "
            "system has the torque-limit rows only; give the problem torque limits instead"
        )
    g = problem.check_wrench(wrench)
    sol = solve(problem, g, method="socp") if solution is None else solution
    if not sol.found or sol.certificate is None:
        raise InputError(f"no certified optimum to differentiate (status {sol.status})")
    act = _Active(sol, tol)
    K, layout = _kkt(act, {})
    R = _rhs(act, layout, wrt)
    grad_f = 2.0 * problem.weights**2 * sol.lam
    m = problem.n_vars
    deriv, obj, sides = {}, {}, {}
    if not act.degenerate:
        for name, Rn in R.items():
            D = _solve(K, Rn)[:m]
            deriv[name] = _shape(name, D, problem)
            obj[name] = _shape(name, grad_f @ D, problem)
        return Gradients(sol, deriv, obj, True, (), {}, _summary(act))
    for name in R:
        right, left = _one_sided(act, wrt_name=name)
        common = np.where(
            np.isclose(right, left, rtol=1e-6, atol=1e-9 * max(1.0, np.abs(right).max())),
            right,
            np.nan,
        )
        deriv[name] = _shape(name, common, problem)
        obj[name] = _shape(name, grad_f @ common, problem)
        sides[name] = (_shape(name, right, problem), _shape(name, left, problem))
    return Gradients(sol, deriv, obj, False, tuple(act.names()), sides, _summary(act))


def _summary(act: _Active) -> ActiveSet:
    return ActiveSet(
        sliding=tuple(int(i) for i in act.sliding),
        released=tuple(int(i) for i in act.apex),
        linear=tuple((k, int(i)) for (k, i, _) in act.lin),
    )


def _one_sided(act: _Active, wrt_name: str) -> tuple[np.ndarray, np.ndarray]:
    """(right, left) derivatives (m, n_params) for one parameter group."""
    m = act.p.n_vars
    items = act.degenerate
    lin_rows = {(k, i): r for (k, i, r) in act.rows}
    choices = list(itertools.product((False, True), repeat=len(items))) if len(items) <= 6 else None
    if choices is None:
        raise InputError(
            f"{len(items)} weakly active constraints: one-sided derivatives not computed"
        )
    results = []
    for choice in choices:
        extra: dict = {"cone": [], "apex": [], "lin": []}
        for (kind, i), on in zip(items, choice):
            if not on:
                continue
            if kind in ("cone", "apex"):
                extra[kind].append((kind, i))
            else:
                extra["lin"].append((kind, i, lin_rows[(kind, i)]))
        K, layout = _kkt(act, extra)
        R = _rhs(act, layout, (wrt_name,))[wrt_name]
        X = _solve(K, R)
        results.append((choice, layout, X))
    n = results[0][2].shape[1]
    right, left = np.full((m, n), np.nan), np.full((m, n), np.nan)
    for col in range(n):
        for sign, out in ((1.0, right), (-1.0, left)):
            for choice, layout, X in results:
                if _consistent(act, items, choice, layout, sign * X[:, col]):
                    out[:, col] = X[:m, col]
                    break
    return right, left


def _consistent(act, items, choice, layout, dx: np.ndarray) -> bool:
    """Is the directional derivative dx (primal and multipliers) valid for this choice?"""
    p, lam, m = act.p, act.lam, act.p.n_vars
    dlam = dx[:m]
    scale = max(1e-300, np.abs(dlam).max())
    eps = 1e-9 * scale
    lin_start = m + 6
    for (kind, i), on in zip(items, choice):
        if kind in ("cone", "apex"):
            sl = slice(p.offsets[i], p.offsets[i + 1])
            if kind == "cone":
                g = _cone_grad(lam[sl], p.mu[i], p.torsion[i])
                if not on and g @ dlam[sl] < -eps:
                    return False
                if on:
                    k = layout["sliding"].index(i)
                    if -dx[lin_start + layout["n_lin"] + k] < -eps:  # d nu >= 0 (sign of -C^T)
                        return False
            else:
                if not on and _cone_c_margin(dlam[sl], p.mu[i], p.torsion[i]) < -eps:
                    return False
        else:
            k = [(kk, ii) for (kk, ii, _) in layout["lin"]].index((kind, i)) if on else None
            row = dict(((kk, ii), r) for (kk, ii, r) in act.rows)[(kind, i)]
            if not on and -(row @ dlam) < -eps:  # slack = b - row lambda must not shrink
                return False
            if on and dx[lin_start + k] < -eps:
                return False
    return True


def _cone_c_margin(d: np.ndarray, mu: float, mut: float) -> float:
    """Margin of a direction d in the cone (d must point into K_i for a contact leaving 0)."""
    return float(np.real(_cone_c(d, mu, mut)))
