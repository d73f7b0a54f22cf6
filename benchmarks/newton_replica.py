"""A Python replica of the real-time kernel's Newton loop, for studying its slow loads.

Run:  python benchmarks/newton_replica.py [--grasp cylinder] [--model soft] [--order random]
                                          [--trace N]

The compiled kernel (``graspforce.realtime.kernel``) takes ~1 minute to recompile after each
change and shows nothing of its iterations.  This module repeats its Newton loop step for step in
numpy, on the very arrays of a ``RealtimeSolver`` (its A, b, cones, warm-start table), calling the
kernel's own compiled projections (``cones.project_contact``): the free rows, the damped
Cholesky direction with its drops, the line search with its interior-band trial, the
Levenberg-Marquardt retry after ``kernel._FIRST_TRIALS`` failed trials, the chord step that
reuses the last factor of H (``kernel._chord``) and the damping rule.  Ray tests (infeasibility
certificates) are left out, so only loads the kernel solves are replayed.  For every load of a
stream it takes the kernel's warm start (the table pick, with the entry's cone roots), runs
both, and reports how often the iteration and line-evaluation counts differ (0 when the replica
is faithful; ``tests/realtime/test_newton_replica.py`` checks it).
``--trace N`` prints the N slowest loads iteration by iteration: projected gradient, accepted step
(``band`` for a band trial), trials, free rows, each contact's case (B boundary, I interior, R
released) and cone roots.  This is how the band trial was found: a figure, not a test.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspforce.realtime import RealtimeSolver
from graspforce.realtime import kernel as K
from graspforce.realtime import solver as S
from graspforce.realtime.cones import BOUNDARY, INTERIOR, RELEASED, project_contact

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import add_stream_arguments, paper_stream

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")

_CASE = {BOUNDARY: "B", INTERIOR: "I", RELEASED: "R"}


class KernelView:
    """The arrays of one RealtimeSolver's kernel buffers, by section."""

    def __init__(self, rt: RealtimeSolver) -> None:
        ci = rt._ci
        nc, m, r, q, k = (int(v) for v in ci[:5])
        self.nc, self.m, self.r, self.nrow = nc, m, r, r + q
        cfs, wfs, wis = K.layout(nc, m, r, q, k)
        self._bc, self._bw, self._bi = K.bounds(cfs), K.bounds(wfs), K.bounds(wis)
        self._rt = rt
        self.A = self.cf(K.CF.A).reshape(self.nrow, m).copy()
        self.bconst = self.cf(K.CF.BCONST).copy()
        self.S = self.cf(K.CF.S).reshape(r, 6).copy()
        self.mu, self.d3, self.f = (self.cf(s).copy() for s in (K.CF.MU, K.CF.D3, K.CF.FMIN))
        self.kinds = ci[K._H : K._H + nc].copy()
        self.offs = ci[K._H + nc : K._H + 2 * nc].copy()
        self.tol = S.NEWTON_TOL

    def cf(self, sec):
        return self._rt._cf[self._bc[sec] : self._bc[sec + 1]]

    def wf(self, sec):
        return self._rt._wf[self._bw[sec] : self._bw[sec + 1]]

    def wi(self, sec):
        return self._rt._wi[self._bi[sec] : self._bi[sec + 1]]

    def b(self, g: np.ndarray) -> np.ndarray:
        b = self.bconst.copy()
        b[: self.r] = self.S @ g
        return b

    def size(self, c: int) -> int:
        return 3 if self.kinds[c] == 0 else 4


@dataclass
class Point:
    """The dual at w: z, x = P(z), the Jacobians and cases, D and grad D."""

    w: np.ndarray
    z: np.ndarray
    x: np.ndarray
    J: np.ndarray
    cases: np.ndarray
    D: float
    grad: np.ndarray


def evaluate(kv: KernelView, b: np.ndarray, w: np.ndarray, th: np.ndarray) -> Point:
    """kernel._evaluate (x0 = 0) and _combine; th, the roots, is updated in place."""
    z = -0.5 * (kv.A.T @ w)
    x = np.zeros(kv.m)
    J = np.zeros((kv.nc, 4, 4))
    cases = np.zeros(kv.nc, dtype=np.int64)
    for c in range(kv.nc):
        o, s = kv.offs[c], kv.size(c)
        cases[c] = project_contact(
            kv.kinds[c], z[o : o + s], kv.mu[c], kv.d3[c], kv.f[c], x[o : o + s], J[c], True, th, c
        )
    Dc = float(np.sum((x - z) ** 2 - z**2))
    return Point(w, z, x, J, cases, float(b @ w) + Dc, b + kv.A @ x)


def projected_gradient(kv: KernelView, p: Point) -> float:
    free = (np.arange(kv.nrow) < kv.r) | (p.w > 0.0)
    return float(np.max(np.where(free, np.abs(p.grad), np.maximum(p.grad, 0.0))))


def hessian(kv: KernelView, F: list[int], p: Point) -> np.ndarray:
    """A_F dP A_F^T / 2 (kernel._hessian_arrays, densely)."""
    B = np.zeros((len(F), kv.m))
    AF = kv.A[F]
    for c in range(kv.nc):
        o, s = kv.offs[c], kv.size(c)
        if p.cases[c] == INTERIOR:
            B[:, o : o + s] = AF[:, o : o + s]
        elif p.cases[c] == BOUNDARY:
            B[:, o : o + s] = AF[:, o : o + s] @ p.J[c][:s, :s]
    return 0.5 * B @ AF.T


def free_rows(kv: KernelView, p: Point) -> list[int]:
    """kernel._is_free over the rows: equality rows, torque rows with nu > 0 or violated."""
    return [i for i in range(kv.nrow) if i < kv.r or p.w[i] > 0.0 or p.grad[i] > 0.0]


def direction(kv: KernelView, p: Point, delta: float) -> tuple[list[int], np.ndarray, np.ndarray]:
    """kernel._direction: free rows, (H + delta I) d = grad_F, dropping rows at nu = 0 that the
    step would push negative; also returns the matrix H_FF + delta I solved with (the chord's)."""
    F = free_rows(kv, p)
    H = hessian(kv, F, p)
    while True:
        d = delta
        for _ in range(8):
            try:
                np.linalg.cholesky(H + d * np.eye(len(F)))
                break
            except np.linalg.LinAlgError:
                d *= 100.0
        Hd = H + d * np.eye(len(F))
        dl = np.linalg.solve(Hd, p.grad[F])
        drop = [a for a, i in enumerate(F) if i >= kv.r and p.w[i] <= 0.0 and dl[a] < 0.0]
        if not drop:
            return F, dl, Hd
        F.pop(drop[0])
        H = np.delete(np.delete(H, drop[0], 0), drop[0], 1)


def chord(kv: KernelView, p: Point, F: list[int], Hd: np.ndarray) -> np.ndarray | None:
    """kernel._chord: the step from the earlier factor Hd of H_FF + delta I, or None when the
    free rows are no longer F or the step would push a multiplier at 0 below."""
    if free_rows(kv, p) != F:
        return None
    dl = np.linalg.solve(Hd, p.grad[F])
    if any(i >= kv.r and p.w[i] <= 0.0 and dl[a] < 0.0 for a, i in enumerate(F)):
        return None
    return dl


def interior_band(kv: KernelView, p: Point, zt: np.ndarray) -> float:
    """kernel._interior_band: the middle of the first interior band of a soft boundary contact
    along z + t (zt - z), t in (0, 1); 0 if none."""
    best = 0.0
    for c in range(kv.nc):
        if kv.kinds[c] != 1 or p.cases[c] != BOUNDARY:
            continue
        o = kv.offs[c]
        z, dz = p.z[o : o + 4], zt[o : o + 4] - p.z[o : o + 4]
        weight = np.array([1.0, -1.0 / kv.mu[c] ** 2, -1.0 / kv.mu[c] ** 2, -kv.d3[c] ** 2])
        lo, hi = 0.0, 1.0
        f = max(kv.f[c], 0.0)
        if dz[0] > 0.0:
            lo = max(lo, (f - z[0]) / dz[0])
        elif dz[0] < 0.0:
            hi = min(hi, (f - z[0]) / dz[0])
        elif z[0] < f:
            continue
        c0, c1, c2 = weight @ z**2, 2.0 * weight @ (z * dz), weight @ dz**2
        lo, hi = K._band_root(c0, c1, c2, lo, hi)
        if lo < hi < 1.0:
            mid = 0.5 * (lo + hi)
            best = mid if best == 0.0 else min(best, mid)
    return best


@dataclass
class Step:
    pg: float
    alpha: float = 0.0  # the accepted step (nan: a band trial)
    trials: int = 0
    free: int = 0
    cases: str = ""
    chord: bool = False  # the step reused the last factor of H (kernel._chord)
    roots: np.ndarray = field(default_factory=lambda: np.zeros(0))


def line_search(kv, b, p, F, dl, th, pg, near, limit):
    """kernel._line_search: (accepted Point or None, step for the damping, trials, alpha)."""
    alpha, banded = 1.0, False
    for ls in range(limit):
        wt = p.w.copy()
        for a, i in enumerate(F):
            v = p.w[i] + alpha * dl[a]
            wt[i] = v if (i < kv.r or v > 0.0) else 0.0
        t = evaluate(kv, b, wt, th)
        if t.D >= p.D + 1e-4 * float(p.grad @ (wt - p.w)) or (
            near and projected_gradient(kv, t) <= 0.5 * pg
        ):
            return t, 1.0 if banded else alpha, ls + 1, math.nan if banded else alpha
        if ls == 0:
            band = interior_band(kv, p, t.z)
            if band > 0.0:
                alpha, banded = band, True
                continue
        if banded:
            alpha, banded = 1.0, False
        alpha *= 0.5
    return None, alpha, limit, alpha


def newton(kv, g, w0, th, maxit=60) -> tuple[int, int, list[Step]]:
    """kernel._newton without ray tests: (iterations or -1 on failure, trials, trace)."""
    b = kv.b(g)
    bmax = float(np.abs(b).max())
    p = evaluate(kv, b, w0.copy(), th)
    kappa, it, trials, trace = 1e-4, 0, 0, []
    fpg, F, Hd = math.inf, [], None  # the factor's relative gradient (kernel._newton's fpg)
    while it < maxit:
        sc = max(bmax, float(np.abs(p.x).max()), 1e-300)
        pg = projected_gradient(kv, p)
        cases = "".join(_CASE[int(c)] for c in p.cases)
        trace.append(Step(pg / sc, cases=cases, roots=th.copy()))
        if pg <= kv.tol * sc:
            return it, trials, trace
        it += 1
        dl = None
        if K._CHORD * fpg * (pg / sc) <= kv.tol:
            dl = chord(kv, p, F, Hd)
        if dl is None:
            F, dl, Hd = direction(kv, p, K._damping(kappa, pg, sc))
            fpg = pg / sc
        else:
            trace[-1].chord = True
        near = pg <= 1e-5 * sc
        t, step, ls, alpha = line_search(kv, b, p, F, dl, th, pg, near, K._FIRST_TRIALS)
        if t is None:  # the Levenberg-Marquardt retry
            kappa = min(kappa * 1e3, 1e2)
            F, dl, Hd = direction(kv, p, K._damping(kappa, pg, sc))
            fpg = pg / sc
            t, step, ls2, alpha = line_search(kv, b, p, F, dl, th, pg, near, 60)
            ls += ls2
        trials += ls
        trace[-1].alpha, trace[-1].trials, trace[-1].free = alpha, ls, len(F)
        if t is None:
            return -1, trials, trace
        if step == 1.0:
            kappa = max(kappa * 0.1, 1e-8)
        elif step < 0.25:
            kappa = min(kappa * 10.0, 1e2)
        if not np.array_equal(t.cases, p.cases):
            fpg = math.inf
        p = t
    return -1, trials, trace


def kernel_start(kv: KernelView, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """kernel._pick_start on the solver's current table: the warm start w and the roots."""
    r = kv.r
    b = kv.b(g)[:r]
    w, th = kv.wf(K.WF.W).copy(), kv.wf(K.WF.THETA).copy()
    prevb = kv.wf(K.WF.PREVB)[:r]
    tabb = kv.wf(K.WF.TABB).reshape(K.N_TABLE, 6)
    tabw = kv.wf(K.WF.TABW).reshape(K.N_TABLE, kv.nrow)
    tabt = kv.wf(K.WF.TABT).reshape(K.N_TABLE, kv.nc)
    tabn = kv.wf(K.WF.TABN)
    bb = b @ b
    best = bb - 2.0 * (b @ prevb) + prevb @ prevb
    if best > K._NEAR * bb:
        pick, sbest = -1, 1.0
        for e in range(int(kv.wi(K.WI.TAB)[0])):
            d, s = K._scaled_match(bb, float(b @ tabb[e, :r]), float(tabn[e]))
            if d < 0.5 * best:
                best, sbest, pick = d, s, e
        if pick >= 0:
            w, th = sbest * tabw[pick], tabt[pick].copy()
    return w, th


def replay(problem, loads) -> list[dict]:
    """Each load in order: the kernel's solve and the replica's from the same warm start."""
    rt = RealtimeSolver(problem)
    kv = KernelView(rt)
    out = np.empty(problem.n_vars)
    rows = []
    for g in np.ascontiguousarray(loads):
        w0, th0 = kernel_start(kv, g)
        fallbacks = rt.stats["fallback"]
        code = rt.solve_into(g, out)
        row = dict(g=g.copy(), w0=w0, th0=th0, code=code)
        row.update(kernel_it=int(rt._info[0]), kernel_trials=int(rt._info[3]))
        if code == K.OPTIMAL and rt.stats["fallback"] == fallbacks:
            it, trials, trace = newton(kv, g, w0, th0.copy())
            row.update(it=it, trials=trials, trace=trace)
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_stream_arguments(ap)
    ap.add_argument("--trace", type=int, default=0, help="print the N slowest loads' steps")
    args = ap.parse_args()
    if args.trace < 0:
        ap.error(f"--trace must be a number of loads >= 0, got {args.trace}")
    problem, loads = paper_stream(args.grasp, args.model, args.order)
    rows = [r for r in replay(problem, loads) if "it" in r]
    its = np.array([r["it"] for r in rows])
    trials = np.array([r["trials"] for r in rows])
    bad = sum(r["it"] != r["kernel_it"] or r["trials"] != r["kernel_trials"] for r in rows)
    print(
        f"{args.grasp} {args.model.upper()[0]}F {args.order}: {len(rows)} optimal loads replayed; "
        f"iterations med/p99/max {np.median(its):.0f}/{np.percentile(its, 99):.0f}/{its.max()}, "
        f"line trials {np.median(trials):.0f}/{np.percentile(trials, 99):.0f}/{trials.max()}; "
        f"loads where the replica's counts differ from the kernel's: {bad}"
    )
    for r in sorted(rows, key=lambda r: -(r["it"] * 4.5 + r["trials"]))[: args.trace]:
        print(f"load {np.round(r['g'], 2)}: {r['it']} iterations, {r['trials']} trials")
        for k, st in enumerate(r["trace"]):
            a = "band" if math.isnan(st.alpha) else f"{st.alpha:.3g}"
            a = "chord" if st.chord else a
            roots = " ".join(f"{v:.0e}" for v in st.roots)
            print(f"  {k:2d} pg {st.pg:.1e} step {a:>6} trials {st.trials} free {st.free:2d} "
                  f"{st.cases}  roots {roots}")  # fmt: skip


if __name__ == "__main__":
    main()
