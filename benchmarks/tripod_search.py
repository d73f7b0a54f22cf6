"""Search for a tripod layout that reproduces Table 9's n and o columns (docs/fidelity.md).

The model: three hard contacts on a cylinder (r = 21 mm) in one plane across its axis
(z), at angles theta_1..3 about the axis, n radially inward, t = +z (so Table 9's t column is
met for any angles: null(G) has no t component), o = n x t; mu free or the scenario's 2;
no hand, no torque limits. The statistic is either

- ``median``: the paper's per-component ratio 100 |lambda_LP - lambda_nl| / |lambda_nl|,
  median over the 18 Table 2 directions x ``--magnitudes`` magnitudes of the tripod sweep
  (weight 9.81 N along +z plus 0..50 N), or
- ``single``: the same ratio at one load, the weight plus a free applied force (3 more
  parameters).

Score: the largest |log2(ours / paper)| over the 18 n and o cells (3 contacts x 2 x LP
4/10/20): 1 means every cell within a factor 2 (the issue's target). Fitted: all 18 cells
(nothing is held out: this is a search for existence, not a prediction).

Run (a few minutes on a quiet core):

    PYTHONPATH=src python benchmarks/tripod_search.py --grid 30 --starts 4
"""

from __future__ import annotations

import argparse
import itertools
import os

import numpy as np
from scipy.optimize import minimize

import graspforce as gf
from graspforce.report.paper import PAPER_DIFFS
from graspforce.scenarios import directions

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

R = 0.021  # [m] cylinder radius
WEIGHT = np.array([0.0, 0.0, 9.81])  # [N] 1 kg along the axis (gravity +z, as the scenario)
LP = (4, 10, 20)
_ROWS = PAPER_DIFFS[9]["rows"]
#: (contact 0-based, component index in (n, t, o), LP j) -> the paper's cell [%]
TARGET = {(c - 1, "nto".index(q), j): _ROWS[(c, q)][1 + j]
          for c in (1, 2, 3) for q in "no" for j in range(3)}  # fmt: skip


def problem(theta_deg, mu: float) -> gf.ForceProblem:
    cs = []
    for th in np.radians(theta_deg):
        p = R * np.array([np.cos(th), np.sin(th), 0.0])
        cs.append(gf.Contact(p, -p / R, mu, model="hard", tangent=[0, 0, 1]))
    return gf.ForceProblem(gf.Grasp(cs, center=(0, 0, 0)))


def ratios(pb: gf.ForceProblem, loads: np.ndarray) -> np.ndarray | None:
    """(n_loads, 3, 3 contacts, 3 components) per-component ratios [%]; None if a solve
    fails at every load."""
    out = []
    for w in loads:
        ref = gf.solve(pb, w, method="nonlinear")
        if ref.status != "optimal":
            continue
        r = np.asarray(ref.forces, float)
        one = []
        for s in LP:
            lp = gf.solve(pb, w, method="linear", segments=s)
            if lp.status != "optimal":
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                one.append(100 * np.abs(np.asarray(lp.forces, float) - r) / np.abs(r))
        if len(one) == 3:
            out.append(one)
    return np.array(out) if out else None


def score(cells: np.ndarray) -> float:
    """max |log2(ours / paper)| over TARGET; ``cells`` (3 LP, 3 contacts, 3 comps)."""
    worst = 0.0
    for (c, k, j), p in TARGET.items():
        v = cells[j, c, k]
        if not np.isfinite(v) or v <= 0:
            return 60.0
        worst = max(worst, abs(np.log2(v / p)))
    return worst


def sweep_loads(magnitudes: int) -> np.ndarray:
    mags = np.linspace(0, 50.0, magnitudes + 2)[1:-1]
    ws = []
    for d in directions():
        for m in mags:
            w = np.zeros(6)
            w[:3] = WEIGHT + m * d
            ws.append(w)
    return np.array(ws)


def median_score(theta, mu, loads) -> float:
    r = ratios(problem(theta, mu), loads)
    if r is None or len(r) < len(loads) // 2:
        return 60.0
    return score(np.nanmedian(r, axis=0))


def single_score(x, mu) -> float:
    """``x`` = (theta_1..3 [deg], applied force (3,) [N][, mu if ``mu`` is None])."""
    theta, f = x[:3], x[3:6]
    if mu is None:
        mu = x[6]
        if mu <= 0.05:
            return 60.0
    w = np.zeros(6)
    w[:3] = WEIGHT + f
    r = ratios(problem(theta, mu), w[None])
    return 60.0 if r is None else score(r[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=float, default=30.0, help="angle grid step [deg]")
    ap.add_argument("--magnitudes", type=int, default=2, help="magnitudes per direction")
    ap.add_argument("--starts", type=int, default=4, help="Nelder-Mead starts (best grid)")
    ap.add_argument("--mu", type=float, nargs="+", default=[2.0], help="friction values tried")
    ap.add_argument("--free-mu", action="store_true", help="mu free in the single-load fit")
    args = ap.parse_args()
    loads = sweep_loads(args.magnitudes)
    best = []
    angles = np.arange(-180.0, 180.0, args.grid)
    for mu in args.mu:
        # thumb on one side, the two fingers on the other, ordered: a triangle around the axis
        for a, b, c in itertools.combinations(angles, 3):
            if max(b - a, c - b, 360 - (c - a)) >= 180:  # no force closure in the plane
                continue
            s = median_score((a, b, c), mu, loads)
            best.append((s, mu, (float(a), float(b), float(c))))
    best.sort()
    print(f"median over {len(loads)} loads, grid {args.grid:g} deg: best five")
    for s, mu, th in best[:5]:
        print(f"  angles {th} mu {mu:g}: worst cell a factor {2**s:.2f} off (log2 {s:.2f})")
    print("single load (weight + free force), Nelder-Mead over angles and force:")
    for s0, mu, th in best[: args.starts]:
        x0 = np.array([*th, 5.0, 5.0, 5.0] + ([mu] if args.free_mu else []))
        res = minimize(single_score, x0, args=(None if args.free_mu else mu,),
                       method="Nelder-Mead",
                       options={"maxfev": 500, "xatol": 0.1, "fatol": 1e-3})  # fmt: skip
        m = res.x[6] if args.free_mu else mu
        print(
            f"  from {th}: angles {np.round(res.x[:3], 1)} force {np.round(res.x[3:6], 2)} N"
            f" mu {m:.3g}: a factor {2**res.fun:.2f} (start {2**s0:.2f})"
        )


if __name__ == "__main__":
    main()
