"""Fit the coplanar tripod to Table 9's n and o columns at the paper's mu = 2 (docs/fidelity.md).

The model is ``benchmarks/tripod_search.py``'s: three hard contacts on the cylinder's side
(r = 21 mm) in one plane across its axis, n radially inward, t on the axis (Table 9's t
column is then met for every layout: null(G) has no t component), o = n x t, no hand and no
torque limits. mu = 2, the paper's ("the coefficient of friction mu_i = 2 for all contacts",
Numerical Examples); the earlier search freed it. Reference: the exact optimum of eq. 12
(``method="socp"`` in the search, the same optimum as ``"nonlinear"``; the best layout is
re-checked with ``"nonlinear"``). The cells: the paper's per-component ratio
100 |lambda_LP - lambda_nl| / |lambda_nl| for LP-4/10/20.

Statistics (``--statistic``):

- ``single``: one load (the representative rows of Tables 4-7 are one load each, and Table 8
  is reproduced by one load, docs/fidelity.md). Every ratio is homogeneous of degree 0 in the
  load and the problem is invariant under a rotation about the axis, so the free parameters
  are 4: the index's and middle's angles from the thumb's and the total load's direction
  (elevation from the plane, azimuth from the thumb). Any total-load direction is
  weight + an applied force along some direction, as the paper's text allows.
- ``mean`` / ``median``: over the 18 Table 2 directions at one applied magnitude (weight
  9.81 N along +z, the axis); free: the three angles and the magnitude (4 parameters).

Fitted cells (``--fit``): ``all`` (the 18 n and o cells: an existence search, nothing held
out), ``lp1020`` (the 12 LP-10 and LP-20 cells fitted, the 6 LP-4 cells held out) or
``all-but-middle-o4`` (17 fitted, the middle's o under LP-4 held out).

LP-4's vertex at one load either sets some contact's l_o to exactly 0 (its o cell is then
100 %, so the worst cell is at least 340.6 / 100 = 3.41 off) or puts all three contacts on
their square's faces (docs/fidelity.md, "The fit at the paper's mu = 2"): ``--lp4-faces``
searches only the second kind, ``--classify N`` counts both on N random loads.
Score: the largest |log2(ours / paper)| over the fitted cells (1 = the issue's factor 2).
Search: scipy's differential evolution (seeded, deterministic), then the residual per cell.

Run (about 3-4 minutes per line on a loaded core):

    PYTHONPATH=src python benchmarks/tripod_fit.py --statistic single --fit all
    PYTHONPATH=src python benchmarks/tripod_fit.py --statistic single --fit lp1020
    PYTHONPATH=src python benchmarks/tripod_fit.py --statistic single --fit all --lp4-faces
    PYTHONPATH=src python benchmarks/tripod_fit.py --classify 1000
    PYTHONPATH=src python benchmarks/tripod_fit.py --statistic median --fit all --maxiter 25
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.optimize import differential_evolution

import graspforce as gf
from graspforce.report.paper import PAPER_DIFFS
from graspforce.scenarios import directions

os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

R = 0.021  # [m] cylinder radius (paper)
MU = 2.0  # the paper's tripod friction coefficient
WEIGHT = 9.81  # [N] 1 kg, along +z (the axis)
LP = (4, 10, 20)
_ROWS = PAPER_DIFFS[9]["rows"]
#: the 18 n and o cells as (contact 0-based, component index in (n, t, o), LP index)
KEYS = [(c, k, j) for c in range(3) for k in (0, 2) for j in range(3)]
PAPER = np.array([_ROWS[(c + 1, "nto"[k])][1 + j] for c, k, j in KEYS])
BAD = 30.0  # score of a failed solve (a factor 2^30)


def problem(theta_deg) -> gf.ForceProblem:
    """Three hard contacts at ``theta_deg`` about the axis, t = +z, mu = 2."""
    cs = []
    for th in np.radians(theta_deg):
        p = R * np.array([np.cos(th), np.sin(th), 0.0])
        cs.append(gf.Contact(p, -p / R, MU, model="hard", tangent=[0, 0, 1]))
    return gf.ForceProblem(gf.Grasp(cs, center=(0, 0, 0)))


def cells_at(pb: gf.ForceProblem, w: np.ndarray, ref: str = "socp") -> np.ndarray | None:
    """(3 LP, 3 contacts, 3 components) ratios [%] at load ``w``; None if a solve fails."""
    nl = gf.solve(pb, w, method=ref)
    if nl.status != "optimal":
        return None
    r = np.asarray(nl.forces, float)
    out = []
    for s in LP:
        lp = gf.solve(pb, w, method="linear", segments=s)
        if lp.status != "optimal":
            return None
        with np.errstate(divide="ignore", invalid="ignore"):
            out.append(100 * np.abs(np.asarray(lp.forces, float) - r) / np.abs(r))
    return np.array(out)


def single_load(x) -> tuple[tuple[float, float, float], np.ndarray]:
    """``x`` = (index angle, middle angle [deg, from the thumb's], elevation, azimuth [rad])."""
    a2, a3, el, az = x
    w = np.zeros(6)
    w[:3] = 20.0 * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    return (0.0, float(a2), float(a3)), w


def sweep(x) -> tuple[tuple[float, float, float], np.ndarray]:
    """``x`` = (three angles [deg], applied magnitude [N]): weight + m d for Table 2's d."""
    w = np.zeros((18, 6))
    w[:, 2] = WEIGHT
    w[:, :3] += x[3] * directions()
    return (float(x[0]), float(x[1]), float(x[2])), w


def cells(x, statistic: str, ref: str = "socp") -> np.ndarray | None:
    """The 18 cells (ordered as KEYS) of parameters ``x`` under ``statistic``."""
    if statistic == "single":
        th, w = single_load(x)
        c = cells_at(problem(th), w, ref)
    else:
        th, ws = sweep(x)
        pb = problem(th)
        cs = [c for c in (cells_at(pb, w, ref) for w in ws) if c is not None]
        if len(cs) < 9:
            return None
        c = (np.nanmean if statistic == "mean" else np.nanmedian)(np.array(cs), axis=0)
    if c is None:
        return None
    return np.array([c[j, ci, k] for ci, k, j in KEYS])


def log2_residuals(x, statistic: str, ref: str = "socp") -> np.ndarray:
    v = cells(x, statistic, ref)
    if v is None:
        return np.full(len(KEYS), BAD)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.log2(v / PAPER)
    return np.where(np.isfinite(r), r, BAD)


def fitted_mask(fit: str) -> np.ndarray:
    """``all``; ``lp1020`` (LP-4 held out); ``all-but-middle-o4`` (the one cell no single
    load reaches left out, to see whether the other 17 can meet the target)."""
    if fit == "all-but-middle-o4":
        return np.array([key != (2, 2, 0) for key in KEYS])
    return np.array([True if fit == "all" else j > 0 for _, _, j in KEYS])


#: [deg] ``--hand``: the spacings a thumb, index and middle pad can take around a 21 mm
#: cylinder (index - thumb, middle - index); today's IK layouts: 101 / 60 ("paper") and
#: 120 / 75 (the "opposed" targets)
HAND_SPACING = ((60.0, 140.0), (30.0, 90.0))


def bounds(statistic: str, hand: bool = False):
    ang = [(1.0, 359.0), (1.0, 359.0)] if not hand else list(HAND_SPACING)
    if statistic == "single":
        return [*ang, (-np.pi / 2, np.pi / 2), (-np.pi, np.pi)]
    if hand:
        return [(-180.0, -100.0), *HAND_SPACING, (0.0, 100.0)]
    return [(-180.0, 180.0)] * 3 + [(0.0, 100.0)]


def angles(x, statistic: str, hand: bool) -> np.ndarray:
    """The parameters with the angles absolute [deg] (``--hand`` searches spacings)."""
    x = np.array(x, float)
    if hand:
        first = 0.0 if statistic == "single" else x[0]
        off = 0 if statistic == "single" else 1
        x[off], x[off + 1] = first + x[off], first + x[off] + x[off + 1]
    return x


def lp4_zero_o(x) -> np.ndarray:
    """(3,) bool: which contacts LP-4 gives lambda_o = 0 at the single load ``x``.

    LP-4's cone is |l_t| + |l_o| <= mu l_n; at its vertex (at most 6 of the 12 edge weights
    nonzero, one on each contact's t edge) either some contact has l_o = 0 (its o cell is
    exactly 100 %) or all three sit on their square's faces (docs/fidelity.md)."""
    th, w = single_load(x)
    lam = np.asarray(gf.solve(problem(th), w, method="linear", segments=4).forces, float)
    return np.abs(lam[:, 2]) < 1e-7 * np.abs(lam).max()


def fit(statistic: str, which: str, seed=1, maxiter=40, popsize=15, hand=False, faces=False):
    """Differential evolution on the worst fitted |log2| cell; returns (x, residuals)
    with x's angles absolute. ``faces``: only loads where LP-4 keeps every l_o != 0."""
    mask = fitted_mask(which)

    def score(x):
        x = angles(x, statistic, hand)
        if faces and lp4_zero_o(x).any():
            return BAD
        return float(np.abs(log2_residuals(x, statistic)[mask]).max())

    res = differential_evolution(
        score, bounds(statistic, hand), seed=seed, maxiter=maxiter, popsize=popsize,
        polish=False, tol=1e-8,
    )  # fmt: skip
    x = angles(res.x, statistic, hand)
    return x, log2_residuals(x, statistic, ref="nonlinear")


def report(x, r, statistic: str, which: str) -> None:
    mask = fitted_mask(which)
    print(f"statistic {statistic}, fitted {which}: x = {np.round(x, 3).tolist()}")
    if statistic == "single":
        print(f"  LP-4 sets l_o = 0 at (thumb, index, middle): {lp4_zero_o(x).tolist()}")
    print(f"  worst fitted cell: a factor {2 ** np.abs(r[mask]).max():.2f}")
    if not mask.all():
        print(f"  worst held-out cell: a factor {2 ** np.abs(r[~mask]).max():.2f}")
    print(f"  worst of all 18: a factor {2 ** np.abs(r).max():.2f}")
    names = ("thumb", "index", "middle")
    for (c, k, j), p, ri, m in zip(KEYS, PAPER, r, mask):
        tag = "fitted" if m else "held out"
        print(
            f"  {names[c]:6s} {'nto'[k]} LP-{LP[j]:<2d} paper {p:7.3g} ours {p * 2**ri:7.3g}"
            f"  factor {2 ** abs(ri):5.2f}  {tag}"
        )


def classify(n: int, seed: int = 5) -> None:
    """``n`` random single loads of the family (uniform spacings and load direction): how
    many LP-4 vertices have some l_o = 0 (type A) or none (type B), and the best factor of
    each type."""
    rng = np.random.default_rng(seed)
    best = {"A": np.inf, "B": np.inf}
    count = {"A": 0, "B": 0}
    for _ in range(n):
        x = (rng.uniform(1, 359), rng.uniform(1, 359), np.arcsin(rng.uniform(-1, 1)),
             rng.uniform(-np.pi, np.pi))  # fmt: skip
        r = log2_residuals(x, "single")
        if (r >= BAD).any():
            continue
        kind = "A" if lp4_zero_o(x).any() else "B"
        count[kind] += 1
        best[kind] = min(best[kind], 2 ** float(np.abs(r).max()))
    for kind in ("A", "B"):
        print(f"  type {kind}: {count[kind]} loads, best worst cell a factor {best[kind]:.2f}")


def hand_limits(n: int = 6) -> None:
    """Where the hand's torque limits change LP-4's answer (then its vertex has more
    nonzero weights than the bare model's and the type A / B count does not hold):
    ``paper_grasp("tripod", geometry="paper")`` against the same grasp without the hand,
    over the sweep of ``n`` magnitudes 0..50 N along the 18 directions."""
    from graspforce.scenarios import loads, paper_grasp

    sc = paper_grasp("tripod", geometry="paper")
    bare = gf.ForceProblem(sc.grasp)
    changed = np.zeros(n, int)
    solved = np.zeros(n, int)
    for i, w in enumerate(loads("tripod", n, gravity=sc.gravity)):
        a = gf.solve(sc.problem, w, method="linear", segments=4)
        b = gf.solve(bare, w, method="linear", segments=4)
        if a.status != "optimal" or b.status != "optimal":
            continue
        solved[i % n] += 1
        changed[i % n] += np.abs(np.asarray(a.forces) - np.asarray(b.forces)).max() > 1e-6
    mags = np.linspace(0, 50, n)
    print("applied force [N], loads whose LP-4 answer the torque limits change / solved:")
    for m, c, t in zip(mags, changed, solved):
        print(f"  {m:5.1f}: {c} / {t}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--statistic", choices=("single", "mean", "median"), default="single")
    ap.add_argument("--fit", choices=("all", "lp1020", "all-but-middle-o4"), default="all")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--maxiter", type=int, default=40)
    ap.add_argument("--hand", action="store_true", help="pad spacings a hand can take")
    ap.add_argument(
        "--lp4-faces", action="store_true", help="single: only loads where LP-4 keeps o != 0"
    )
    ap.add_argument("--classify", type=int, metavar="N", help="N random loads by LP-4 type")
    ap.add_argument("--hand-limits", action="store_true", help="where torque limits act")
    args = ap.parse_args()
    if args.hand_limits:
        hand_limits()
        return
    if args.classify:
        classify(args.classify)
        return
    if args.lp4_faces and args.statistic != "single":
        ap.error("--lp4-faces needs --statistic single")
    t0 = time.perf_counter()
    x, r = fit(
        args.statistic, args.fit, args.seed, args.maxiter, hand=args.hand, faces=args.lp4_faces
    )
    report(x, r, args.statistic, args.fit)
    print(f"  ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
