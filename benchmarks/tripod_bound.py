"""The coplanar tripod's type-B loads in closed form: can LP-4's six Table 9 cells be met?

docs/fidelity.md ("The fit at the paper's mu = 2") splits LP-4's vertex at one load of the
coplanar family into type A (some lambda_o = 0: its o cell is 100 %, the worst cell at least a
factor 3.41 off, proven) and type B (every contact on a face of its square,
mu n_i = |t_i| + |o_i|). This script writes both problems of a type-B load out exactly and
scans the whole family with them.

Model (``tripod_fit.problem``): pads at angles theta_i on the circle of radius r, n_i radially
inward, t = the axis, o_i = n_i x t; a force (F_x, F_y, F_z) through the centre. The
out-of-plane rows fix t_i = -F_z beta_i (beta: barycentric coordinates of the centre in the
pads' triangle), tau_i = |t_i|. The in-plane rows, x = (n_1, o_1, n_2, o_2, n_3, o_3):

    A x = b:   sum_i -n_i cos th_i - o_i sin th_i = -F_x
               sum_i -n_i sin th_i + o_i cos th_i = -F_y
               r sum_i o_i = 0

Reference (eq. 12, ``method="nonlinear"`` = ``"socp"``): min ||x||^2 + const subject to
A x = b and mu n_i >= sqrt(tau_i^2 + o_i^2). KKT with the active set S of cones:

    n_i = a_i(y) + mu nu_i,   o_i = b_i(y) - nu_i o_i / (mu n_i),   mu n_i = sqrt(tau_i^2 + o_i^2)
    (i in S, nu_i >= 0);      n_j = a_j(y), o_j = b_j(y)   (j not in S, cone satisfied)

with a_i(y) = -y_1 cos th_i - y_2 sin th_i, b_i(y) = -y_1 sin th_i + y_2 cos th_i + r y_3
(the columns of A^T y). Given the geometry, tau and (o_1, o_2) (o_3 = -o_1 - o_2 by the
moment row), these are 6 linear equations in (y, nu_S, n_j for j not in S): the reference of
every load is the solution for one S (the problem is strictly convex, so KKT is sufficient),
and the load is b = A x. So the parameters of the family are (the two spacings, S, and the
direction of (o_1, o_2, tau) in R^2 x [0, inf)): nothing is solved numerically.

LP-4 of type B with sign pattern s (s_i o_i > 0): n_i = (tau_i + s_i o_i)/mu and A x = b,
3 linear equations in o. It is LP-4's optimum iff its KKT multipliers are >= 0: y solves
a_i(y) + mu s_i b_i(y) = 1 (i = 1..3), nu_i = s_i b_i(y) >= 0 (the objective is sum n_i).

Run (about a minute):

    PYTHONPATH=src python benchmarks/tripod_bound.py
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tripod_fit as fit

os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

MU, R = fit.MU, fit.R
#: the active sets of the reference's three cones, and LP-4's eight o-sign patterns
ACTIVE_SETS = [s for k in range(4) for s in itertools.combinations(range(3), k)]
SIGNS = [np.array(s, float) for s in itertools.product((1.0, -1.0), repeat=3)]
#: Table 9's LP-4 cells [%] as (contact, (n, o))
PAPER_LP4 = np.array([[fit.PAPER[fit.KEYS.index((c, k, 0))] for k in (0, 2)] for c in range(3)])


def pads(spacings_deg) -> tuple[np.ndarray, np.ndarray]:
    """theta (..., 3) [rad] (thumb at 0) and |beta| (..., 3), the barycentric coordinates
    of the centre in the pads' triangle: t_i = -F_z beta_i."""
    sp = np.asarray(spacings_deg, float)
    th = np.radians(np.concatenate([np.zeros((*sp.shape[:-1], 1)), sp], -1))
    m = np.stack([np.ones_like(th), np.sin(th), np.cos(th)], -2)
    rhs = np.broadcast_to(np.array([1.0, 0.0, 0.0]), th.shape)[..., None]
    return th, np.abs(np.linalg.solve(m, rhs)[..., 0])


def reference(th, tau, o12, active) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The reference (n, o) whose cones ``active`` are on their boundary, given o_1, o_2:
    the KKT system of the module docstring. Returns n, o and whether it is the optimum
    (nu >= 0 on ``active``, the other cones satisfied)."""
    o = np.concatenate([o12, -o12.sum(-1, keepdims=True)], -1)
    c, s = np.cos(th), np.sin(th)
    on_cone = np.sqrt(tau**2 + o**2) / MU
    m = np.zeros((*th.shape[:-1], 6, 6))
    rhs = np.zeros((*th.shape[:-1], 6))
    for i in range(3):
        rn, ro, u = 2 * i, 2 * i + 1, 3 + i  # u: nu_i if active, else n_i
        m[..., rn, 0], m[..., rn, 1] = -c[..., i], -s[..., i]
        m[..., ro, 0], m[..., ro, 1], m[..., ro, 2] = -s[..., i], c[..., i], R
        rhs[..., ro] = o[..., i]
        if i in active:
            m[..., rn, u], rhs[..., rn] = MU, on_cone[..., i]
            m[..., ro, u] = -o[..., i] / (MU * on_cone[..., i])
        else:
            m[..., rn, u] = -1.0
    z = np.linalg.solve(m, rhs[..., None])[..., 0]
    act = np.isin(np.arange(3), active)
    n = np.where(act, on_cone, z[..., 3:])
    nu = np.where(act, z[..., 3:], 0.0)
    ok = (nu >= 0).all(-1) & (MU * n >= np.sqrt(tau**2 + o**2) * (1 - 1e-12)).all(-1)
    return n, o, ok


def in_plane_load(th, n, o) -> tuple[np.ndarray, np.ndarray]:
    """(F_x, F_y) that (n, o) balance (A x = b)."""
    c, s = np.cos(th), np.sin(th)
    return (n * c + o * s).sum(-1), (n * s - o * c).sum(-1)


def lp4_on_faces(th, tau, fx, fy, signs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """LP-4's type-B point with o-signs ``signs``: n, o, and whether it is LP-4's optimum
    (s_i o_i >= 0 and the KKT multipliers nu_i = s_i b_i(y) >= 0)."""
    c, s = np.cos(th), np.sin(th)
    m = np.zeros((*th.shape[:-1], 3, 3))
    m[..., 0, :] = -(signs / MU) * c - s
    m[..., 1, :] = -(signs / MU) * s + c
    m[..., 2, :] = 1.0
    rhs = np.stack([-fx + (tau / MU * c).sum(-1), -fy + (tau / MU * s).sum(-1), 0 * fx], -1)
    o = np.linalg.solve(m, rhs[..., None])[..., 0]
    n = (tau + signs * o) / MU
    d = np.zeros((*th.shape[:-1], 3, 3))  # rows: a_i + mu s_i b_i = 1
    d[..., :, 0] = -c - MU * signs * s
    d[..., :, 1] = -s + MU * signs * c
    d[..., :, 2] = MU * signs * R
    y = np.linalg.solve(d, np.ones((*th.shape[:-1], 3, 1)))[..., 0]
    b = -y[..., :1] * s + y[..., 1:2] * c + R * y[..., 2:]
    return n, o, (signs * o >= 0).all(-1) & (signs * b >= 0).all(-1)


def point(q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q = (spacing index - thumb, middle - thumb [deg], polar angle a, azimuth g [rad]) of
    (o_1, o_2, F_z) = (sin a cos g, sin a sin g, cos a): theta, tau and (o_1, o_2)."""
    q = np.atleast_2d(np.asarray(q, float))
    th, beta = pads(q[:, :2])
    tau = beta * np.cos(q[:, 2:3])
    o12 = np.sin(q[:, 2:3]) * np.stack([np.cos(q[:, 3]), np.sin(q[:, 3])], -1)
    return th, tau, o12


def lp4_cells(q, active, signs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The six LP-4 cells (..., 3, 2) [%] at parameters ``q`` on one (active set, sign
    pattern), whether the point is both optima, and the load (F_x, F_y, F_z)."""
    th, tau, o12 = point(q)
    with np.errstate(all="ignore"):
        n, o, ok = reference(th, tau, o12, active)
        fx, fy = in_plane_load(th, n, o)
        ln, lo, lp_ok = lp4_on_faces(th, tau, fx, fy, signs)
        cells = 100 * np.stack([np.abs(ln - n) / n, np.abs(lo - o) / np.abs(o)], -1)
    fz = np.cos(np.atleast_2d(q)[:, 2])
    return cells, ok & lp_ok & np.isfinite(cells).all((-1, -2)), np.stack([fx, fy, fz], -1)


def lp4_score(cells, valid) -> np.ndarray:
    """The worst |log2(ours / paper)| over the six LP-4 cells (inf where not valid)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.abs(np.log2(cells / PAPER_LP4)).max((-1, -2))
    return np.where(valid, s, np.inf)


BOX = [(0.0, 360.0), (0.0, 360.0), (0.0, np.pi / 2), (-np.pi, np.pi)]


def sample(n: int, seed: int) -> np.ndarray:
    """``n`` parameter points, uniform in the spacings and (o_1, o_2, F_z) on the half sphere."""
    rng = np.random.default_rng(seed)
    spacings = rng.uniform(0, 360, (n, 2))
    polar = np.arccos(rng.uniform(0, 1, n))
    return np.column_stack([spacings, polar, rng.uniform(-np.pi, np.pi, n)])


def scan(n: int, seed: int = 1):
    """Every (active set, sign pattern) on ``n`` sampled points: how many type-B loads, by
    the number of active cones, and the best LP-4 six-cell factor of each kind."""
    q = sample(n, seed)
    count, best = np.zeros(4, int), np.full(4, np.inf)
    top = (np.inf, None, None, None)
    for active in ACTIVE_SETS:
        for signs in SIGNS:
            cells, valid, _ = lp4_cells(q, active, signs)
            s = lp4_score(cells, valid)
            count[len(active)] += valid.sum()
            best[len(active)] = min(best[len(active)], s.min())
            if s.min() < top[0]:
                top = (s.min(), q[np.argmin(s)], active, signs)
    return count, best, top


def polish(q0, active, signs, seed: int = 1, maxiter: int = 200):
    """Differential evolution on LP-4's six-cell score on one (active set, sign pattern)."""

    def score(x):
        return lp4_score(*lp4_cells(x.T, active, signs)[:2])

    box = [(max(lo, v - w), min(hi, v + w)) for (lo, hi), v, w in zip(BOX, q0, (20, 20, 0.3, 0.6))]
    opts = dict(vectorized=True, updating="deferred", polish=False, x0=q0, tol=1e-10)
    res = differential_evolution(score, box, seed=seed, maxiter=maxiter, popsize=30, **opts)
    return res.x, float(res.fun)


def solver_cells(q, fz_sign: float = 1.0):
    """The 18 Table 9 cells (ordered as ``tripod_fit.KEYS``) at parameters ``q`` from the
    library's solvers (``method="nonlinear"`` the reference), and LP-4's forces."""
    import graspforce as gf

    th = point(q)[0]
    q = np.atleast_2d(q)
    w = np.zeros(6)
    w[:3] = _load(q)
    pb = fit.problem(np.degrees(th[0]))
    c = fit.cells_at(pb, w, ref="nonlinear")
    lam = np.asarray(gf.solve(pb, w, method="linear", segments=4).forces)
    return np.array([c[j, ci, k] for ci, k, j in fit.KEYS]), lam


def _load(q):
    """The load (F_x, F_y, F_z) of ``q`` under the active set that makes it the reference."""
    for active in ACTIVE_SETS:
        th, tau, o12 = point(q)
        with np.errstate(all="ignore"):
            n, o, ok = reference(th, tau, o12, active)
        if ok[0]:
            fx, fy = in_plane_load(th, n, o)
            return np.array([fx[0], fy[0], np.cos(np.atleast_2d(q)[0, 2])])
    raise ValueError("no active set makes this point a reference optimum")


def all_cells(q, active) -> np.ndarray | None:
    """The 18 cells (ordered as ``tripod_fit.KEYS``) at ``q`` on ``active`` if LP-4's
    optimum there is of type B (else None): the reference and LP-4 from the closed forms,
    LP-10 and LP-20 from the library's LP (HiGHS)."""
    import graspforce as gf

    for signs in SIGNS:
        c4, valid, load = lp4_cells(q, active, signs)
        if valid[0]:
            break
    else:
        return None
    th, tau, o12 = point(q)
    with np.errstate(all="ignore"):
        n, o, _ = reference(th, tau, o12, active)
    ref = np.stack([n[0], o[0]], -1)  # (3, 2)
    pb = fit.problem(np.degrees(th[0]))
    w = np.concatenate([load[0], np.zeros(3)])
    out = {0: c4[0]}
    for j, seg in ((1, 10), (2, 20)):
        sol = gf.solve(pb, w, method="linear", segments=seg)
        if sol.status != "optimal":
            return None
        lam = np.asarray(sol.forces, float)[:, [0, 2]]
        with np.errstate(divide="ignore"):
            out[j] = 100 * np.abs(lam - ref) / np.abs(ref)
    return np.array([out[j][ci, k // 2] for ci, k, j in fit.KEYS])


def search_type_b(active, seed: int = 1, maxiter: int = 30):
    """Differential evolution on the worst of the 18 cells over the type-B loads whose
    reference has the active set ``active``; returns (q, factor)."""

    def score(x):
        v = all_cells(x, active)
        if v is None:
            return fit.BAD
        with np.errstate(divide="ignore"):
            r = np.abs(np.log2(v / fit.PAPER))
        return float(np.where(np.isfinite(r), r, fit.BAD).max())

    res = differential_evolution(score, BOX, seed=seed, maxiter=maxiter, popsize=12, tol=1e-8,
                                 polish=False)  # fmt: skip
    return res.x, 2 ** float(res.fun)


def check(n: int, seed: int = 3) -> tuple[float, float, int, int]:
    """The closed forms against the library's solvers at the loads of ``n`` sampled points
    (each active set): the largest relative error of the reference against
    ``method="socp"`` and of the type-B LP-4 point against ``method="linear", segments=4``
    where HiGHS returns a type-B vertex; and how many loads were compared (all, type B)."""
    import graspforce as gf

    q = sample(n, seed)
    e_ref = e_lp = 0.0
    n_all = n_b = 0
    for active in ACTIVE_SETS:
        th, tau, o12 = point(q)
        with np.errstate(all="ignore"):
            nr, orf, ok = reference(th, tau, o12, active)
            fx, fy = in_plane_load(th, nr, orf)
        for k in np.nonzero(ok)[0]:
            pb = fit.problem(np.degrees(th[k]))
            w = np.array([fx[k], fy[k], np.cos(q[k, 2]), 0, 0, 0])
            nl = np.asarray(gf.solve(pb, w, method="socp").forces)
            scale = np.abs(nl).max()
            e_ref = max(e_ref, np.abs(nl[:, [0, 2]] - np.stack([nr[k], orf[k]], -1)).max() / scale)
            lp = np.asarray(gf.solve(pb, w, method="linear", segments=4).forces)
            n_all += 1
            if (np.abs(lp[:, 2]) < 1e-7 * np.abs(lp).max()).any():
                continue  # type A
            n_b += 1
            sl = slice(k, k + 1)
            found = [np.inf]
            for signs in SIGNS:
                ln, lo, good = lp4_on_faces(th[sl], tau[sl], fx[sl], fy[sl], signs)
                if good[0]:
                    found.append(np.abs(lp[:, [0, 2]] - np.stack([ln[0], lo[0]], -1)).max())
            e_lp = max(e_lp, min(found) / np.abs(lp).max())
    return e_ref, e_lp, n_all, n_b


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200_000, help="scan size")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--search", action="store_true", help="also search the 18 cells on type B")
    args = ap.parse_args()
    e_ref, e_lp, n_all, n_b = check(40)
    print(f"closed forms against the solvers at {n_all} loads ({n_b} of LP-4 type B): "
          f"reference {e_ref:.1e}, LP-4 {e_lp:.1e} (largest relative error)")  # fmt: skip
    count, best, (_s, q0, active, signs) = scan(args.points, args.seed)
    print(f"scan of {args.points} points x {len(ACTIVE_SETS)} active sets x 8 sign patterns:")
    for k in range(4):
        print(f"  {k} active cones: {count[k]} type-B loads, best LP-4 six-cell factor "
              f"{2 ** best[k]:.2f}")  # fmt: skip
    q, f = polish(q0, active, signs, args.seed)
    v, lam = solver_cells(q)
    print(f"best six-cell point (active set {active}, o-signs {signs.astype(int).tolist()}): "
          f"q = {np.round(q, 4).tolist()}, load {np.round(_load(q), 4).tolist()}")  # fmt: skip
    print(f"  closed form: a factor {2**f:.3f}; the library's solvers:")
    r = 2 ** np.abs(np.log2(v / fit.PAPER))
    names = ("thumb", "index", "middle")
    for (c, k, j), p, vi, ri in zip(fit.KEYS, fit.PAPER, v, r):
        print(f"    {names[c]:6s} {'nto'[k]} LP-{fit.LP[j]:<2d} paper {p:7.3g} ours {vi:7.3g}"
              f"  factor {ri:6.2f}")  # fmt: skip
    print(f"  LP-4 (n, t, o) per contact: {np.round(lam, 4).tolist()}")
    if args.search:
        print("differential evolution on all 18 cells, type-B loads only, per active set:")
        for act in ACTIVE_SETS:
            x, fac = search_type_b(act, args.seed)
            print(f"  {act!s:9s} q = {np.round(x, 3).tolist()}: a factor {fac:.2f}")


if __name__ == "__main__":
    main()
