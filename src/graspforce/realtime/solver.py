"""RealtimeSolver: one grasp, a stream of loads, the exact optimum of ``socp`` per load.

Set-up (once per grasp) flattens the problem into the kernel's buffers (see
:mod:`graspforce.realtime.kernel` for the algorithm) and runs the compiled kernel once so the
first real solve is fast.  A solve is then: check the wrench, one kernel call (the whole
Newton loop, no heap allocation), wrap the answer.  When the fast path does not converge or
its answer fails the exact-constraint check, the solver falls back to ``socp`` and records it
(``info["fallback"] = True``, ``stats["fallback"]``).
"""

from __future__ import annotations

import operator
import time
from typing import Any

import numpy as np

from ..checks import check_int, check_matrix
from ..errors import DimensionError, InputError
from ..problem import TOLERANCES, ForceProblem, Solution
from ..solution import Certificate
from . import kernel as K
from .certificate import certificate_from_kernel, optimal_solution
from .notice import compile_notice

__all__ = ["RealtimeSolver"]

#: kernel status code -> graspforce status
_STATUS = {
    K.OPTIMAL: "optimal",
    K.INFEASIBLE: "infeasible",
    K.OUTSIDE_RANGE: "infeasible",
    K.NO_CONVERGENCE: "max_iterations",
    K.CHECK_FAILED: "numerical_error",
    K.UNDECIDED: "numerical_error",
}
_STATUS_CODE = {
    "optimal": K.OPTIMAL,
    "infeasible": K.INFEASIBLE,
    "max_iterations": K.NO_CONVERGENCE,
    "numerical_error": K.CHECK_FAILED,
}
_REASON = {
    K.INFEASIBLE: "exact Farkas certificate: a dual ray v = (y, nu >= 0) with b^T v > 0 whose "
    "cone part P_K(-A^T v / 2) is zero for every contact, so no contact forces within the "
    "cones and torque limits balance this load",
    K.OUTSIDE_RANGE: "load outside range(G): no contact forces can produce it",
}
_LOADS = "wrenches (n x 6 loads g = [f; m] [N, N m])"
_NO_ANSWER = {
    K.UNDECIDED: {
        "reason": "undecided: the dual bound says every feasible answer needs forces above "
        "CERTIFY_BOUND times the load, but no exact infeasibility certificate was found "
        "(enable fallback for the exact socp status)"
    }
}
#: Newton stopping tolerance on the projected dual gradient, relative to max(1, |b|, |x|).
NEWTON_TOL = 1e-11
MAX_ITER = 60
#: When the kernel's dual bound shows that every feasible force has |W lambda| > CERTIFY_BOUND
#: times the force scale max(|g|_inf, max f_min), it looks for an exact Farkas certificate
#: (then "infeasible"); without one the load goes to the exact socp fallback (counted).
CERTIFY_BOUND = 1e3


def kernel_tolerances() -> np.ndarray:
    """The kernel's tolerance vector (sections K.TOL_*): the acceptance tolerances of every
    method (problem.TOLERANCES), the Newton stopping tolerance and the certify bound."""
    tols = np.zeros(K.N_TOLS)
    tols[K.TOL_EQ] = TOLERANCES["equilibrium"]
    tols[K.TOL_CONE] = TOLERANCES["cone"]
    tols[K.TOL_TORQUE] = TOLERANCES["torque"]
    tols[K.TOL_NEWTON] = NEWTON_TOL
    tols[K.TOL_BOUND] = CERTIFY_BOUND
    return tols

#: problem attributes the set-up depends on (checked on every solve, see _check_unchanged)
_WATCHED = ("G", "mu", "torsion", "min_normal", "jacobian", "torque_lower", "torque_upper")
_get_watched = operator.attrgetter(*_WATCHED)
_F8 = np.dtype(np.float64)
_SHAPE6 = (6,)
_solve_one = K.solve_one


class RealtimeSolver:
    """Fast exact solver for one :class:`ForceProblem` and many loads.

    Solves  min ||W lambda||^2  s.t.  G lambda = -g,  lambda_i in K_i,  l_n,i >= f_min,i,
    tau_L <= J^T lambda <= tau_U  (the ``socp`` problem) by semismooth Newton on its dual,
    warm-started from the previous load's multipliers.

    Parameters
    ----------
    problem : the grasp's :class:`ForceProblem`.  Soft contacts need torsion_weight > 0
        (with weight 0 the optimum is not unique; use ``method="socp"``).
    max_iter : Newton iteration limit per load before falling back to ``socp``.
    fallback : fall back to ``socp`` when the fast path fails (else report its status).

    Infeasible loads are reported only with an exact Farkas certificate (see
    :mod:`graspforce.realtime.kernel`); when the kernel's dual bound shows that every
    feasible answer would need ||W lambda|| > CERTIFY_BOUND times the force scale but no exact
    certificate is found (e.g. a feasible load at very low friction), the load goes to the
    exact ``socp`` fallback, counted in ``stats["fallback"]``, so the status is always the
    one ``socp`` gives.  Loads outside range(G) are infeasible, as for every method.

    Attributes
    ----------
    stats : dict with counters "solves", "fallback", "infeasible".
    """

    def __init__(self, problem: ForceProblem, max_iter: int = MAX_ITER, fallback: bool = True):
        if not isinstance(problem, ForceProblem):
            raise InputError(
                f"problem must be a graspforce.ForceProblem, got {type(problem).__name__}"
            )
        check_int("max_iter", max_iter, 1)
        p = problem
        if "soft" in p.models and p.torsion_weight <= 0.0:
            raise InputError(
                "the realtime solver needs torsion_weight > 0 for soft contacts "
                "(weight 0 leaves the optimum non-unique); use method='socp'"
            )
        fmax = getattr(p, "max_normal", None)
        if fmax is not None and np.any(np.isfinite(fmax)):
            raise InputError(
                "the realtime solver does not handle max_normal (a normal force limit) yet; "
                "use method='socp' for this problem"
            )
        self.problem = p
        self.max_iter = int(max_iter)
        self.fallback = bool(fallback)
        self.stats = {"solves": 0, "fallback": 0, "infeasible": 0}
        self._refs = {name: getattr(p, name) for name in _WATCHED}
        self._snap = {n: None if a is None else a.copy() for n, a in self._refs.items()}
        self._scalars = (p.torsion_weight, p.friction_safety, p.models)
        # the per-call change test: same objects, still read-only (see _check_unchanged)
        self._ref_tuple = tuple(self._refs[n] for n in _WATCHED)
        self._ref_arrays = tuple(a for a in self._ref_tuple if a is not None)
        self._build()
        self._g = np.zeros(6)
        self._info = np.zeros(4)
        self._out_shape = (p.n_vars,)
        self._kargs = (self._cf, self._ci, self._wf, self._wi)
        self._warm_up()

    # ---------------------------------------------------------------------- set-up
    def _build(self) -> None:
        p = self.problem
        nc, m = p.n_contacts, p.n_vars
        winv = 1.0 / p.weights
        Gs = p.G * winv  # G W^-1: the grasp matrix in scaled variables x = W lambda
        u, s, vt = np.linalg.svd(Gs)
        r = int(np.sum(s > 1e-10 * max(s[0], 1e-300)))
        eq_rows = vt[:r]
        S = (u[:, :r] / s[:r]).T  # beta = -S g
        Up = u[:, r:].T
        rows, bconst = [eq_rows], [np.zeros(r)]
        always_infeasible = False
        torque_rows: list[tuple[int, int, float]] = []  # (joint, +1 upper / -1 lower, norm)
        k = 0
        JT = np.zeros((0, m))
        tl = tu = np.zeros(0)
        if p.jacobian is not None:
            k = p.jacobian.shape[1]
            JT = np.ascontiguousarray(p.jacobian.T)
            tl, tu = p.torque_lower, p.torque_upper
            Js = p.jacobian * winv[:, None]
            for j in range(k):
                col = Js[:, j]
                nrm = float(np.linalg.norm(col))
                if nrm == 0.0:  # e.g. a joint no contact loads: tau_j = 0 always
                    if tl[j] > 0.0 or tu[j] < 0.0:
                        always_infeasible = True
                    continue
                if np.isfinite(tu[j]):
                    rows.append(col[None, :] / nrm)
                    bconst.append([-tu[j] / nrm])
                    torque_rows.append((j, 1, nrm))
                if np.isfinite(tl[j]):
                    rows.append(-col[None, :] / nrm)
                    bconst.append([tl[j] / nrm])
                    torque_rows.append((j, -1, nrm))
        A = np.vstack(rows)
        q = A.shape[0] - r
        kinds = np.array([0 if md == "hard" else 1 for md in p.models], dtype=np.int64)
        offs = p.offsets[:-1].astype(np.int64)
        tinv = np.where(kinds == 1, 1.0 / np.where(kinds == 1, p.torsion, 1.0), 0.0)
        d3 = tinv / max(p.torsion_weight, 1e-300) * (kinds == 1)
        tols = kernel_tolerances()
        pinv = p.pinv.copy()  # thin SVD (linear memory); the kernel gets its own array
        data = {
            K.CF.A: A,
            K.CF.AT: A.T,
            K.CF.BCONST: np.concatenate(bconst),
            K.CF.S: S,
            K.CF.UP: Up,
            K.CF.MU: p.mu,
            K.CF.D3: d3,
            K.CF.FMIN: p.min_normal,
            K.CF.TINV: tinv,
            K.CF.WINV: winv,
            K.CF.G: p.G,
            K.CF.PINV: pinv,
            K.CF.JT: JT,
            K.CF.TL: tl,
            K.CF.TU: tu,
            K.CF.TOLS: tols,
        }
        cf_sizes, wf_sizes, wi_sizes = K.layout(nc, m, r, q, k)
        bc = K.bounds(cf_sizes)
        cf = np.zeros(bc[-1])
        for sec in K.CF:
            arr = np.asarray(data[sec], dtype=float).ravel()
            if arr.size != cf_sizes[sec]:  # pragma: no cover - a layout bug, not user input
                raise RuntimeError(f"realtime layout mismatch for {sec.name}")
            cf[bc[sec] : bc[sec + 1]] = arr
        self._cf = cf
        self._ci = K.header(nc, m, r, q, k, kinds, offs, always_infeasible)
        bw, bi = K.bounds(wf_sizes), K.bounds(wi_sizes)
        self._wf = np.zeros(bw[-1])
        self._wi = np.zeros(bi[-1], dtype=np.int64)
        wsec = {sec: self._wf[bw[sec] : bw[sec + 1]] for sec in K.WF}  # views
        isec = {sec: self._wi[bi[sec] : bi[sec + 1]] for sec in K.WI}
        self._w = wsec[K.WF.W]  # the warm start
        self._x0 = wsec[K.WF.X0]  # the smoothing target (0)
        self._theta = wsec[K.WF.THETA]  # the cone-root guesses
        self._state = isec[K.WI.STATE]  # 1: the saved state is valid
        self._has_cert = isec[K.WI.HAS_CERT]  # 1: an exact certificate is kept
        self._table = (isec[K.WI.TAB], wsec[K.WF.PREVB])  # warm-start table, previous b
        self._winv = winv
        self._weights = p.weights.copy()
        self.rank, self.n_torque_rows = r, q
        self._dual_map = (S, torque_rows)  # kernel multipliers -> Certificate's (lazily)

    def _warm_up(self) -> None:
        """Run the kernel once (compiles on first use, then loads from numba's cache)."""
        p = self.problem
        lam = np.zeros(p.n_vars)
        g = -p.G @ np.where(np.isin(np.arange(p.n_vars), p.normal_index), 1.0, 0.0)
        with compile_notice():  # one line on stderr if numba is compiling (first use)
            self._run_once(g, lam)
        self.reset()

    def _run_once(self, g: np.ndarray, lam: np.ndarray) -> None:
        K.solve_one(g, self._cf, self._ci, self._wf, self._wi, lam, self.max_iter, self._info)
        K.solve_many(
            g[None, :],
            self._cf,
            self._ci,
            self._wf,
            self._wi,
            lam[None, :],
            self.max_iter,
            np.zeros(1, dtype=np.int64),
            np.zeros(1, dtype=np.int64),
            self._info,
        )

    def reset(self) -> None:
        """Forget the warm start (the next solve starts from y = 0, nu = 0)."""
        self._w[:] = 0.0
        self._has_cert[:] = 0  # no certificate
        self._theta[:] = 0.0  # no root guesses
        self._state[:] = 0  # no saved state
        for arr in self._table:  # an empty table; w = 0 is the start for b = 0
            arr[:] = 0

    @property
    def multipliers(self) -> np.ndarray:
        """Copy of the dual state w = (y, nu) (rank + n_torque_rows,) of the last solve: the
        equilibrium multipliers in the kernel's orthonormal basis, then the torque rows' nu >= 0
        (the next solve's warm start)."""
        return self._w.copy()

    def warm_start(self, multipliers: object) -> None:
        """Start the next solve from given dual multipliers (same layout as :attr:`multipliers`,
        e.g. a learned prediction); torque multipliers are clipped at 0.  Only the starting
        point changes: the answer is the same optimum, certified as always."""
        w = np.asarray(multipliers, dtype=float)
        if w.shape != self._w.shape or not np.all(np.isfinite(w)):
            raise DimensionError(
                f"multipliers must be {self._w.shape[0]} finite numbers, got shape {w.shape}"
            )
        self._w[:] = w
        self._w[self.rank :] = np.maximum(self._w[self.rank :], 0.0)
        self._state[:] = 0  # the saved evaluation belongs to the old w

    # --------------------------------------------------------------------- checks
    def _check_unchanged(self) -> None:
        """Raise when the problem was changed after set-up.

        Problem arrays are read-only and own their data, so their contents can only change
        after someone turns writing back on or rebinds the attribute: the cheap identity and
        flag test runs every call (well under a microsecond), the full comparison only when
        it is needed.
        """
        p = self.problem
        for cur, ref in zip(_get_watched(p), self._ref_tuple):
            if cur is not ref:
                break
        else:
            for a in self._ref_arrays:
                if a.flags.writeable:
                    break
            else:
                if (p.torsion_weight, p.friction_safety, p.models) == self._scalars:
                    return
        self._check_contents()

    def _check_contents(self) -> None:
        """The full comparison of :meth:`_check_unchanged` (raises on a real change)."""
        p = self.problem
        for name, ref in self._refs.items():
            cur = getattr(p, name)
            if cur is ref and (ref is None or not ref.flags.writeable):
                continue
            snap = self._snap[name]
            same = (cur is None and snap is None) or (
                cur is not None
                and snap is not None
                and cur.shape == snap.shape
                and np.array_equal(cur, snap)
            )
            if not same:
                raise InputError(
                    f"the problem's {name} changed after the RealtimeSolver was set up; "
                    "build a new RealtimeSolver (or ForceProblem) for the new grasp"
                )
        if (p.torsion_weight, p.friction_safety, p.models) != self._scalars:
            raise InputError(
                "the problem's options changed after the RealtimeSolver was set "
                "up; build a new RealtimeSolver for the new problem"
            )

    def _wrench(self, wrench: object) -> np.ndarray:
        if isinstance(wrench, np.ndarray) and wrench.dtype == np.float64 and wrench.shape == (6,):
            g = wrench
        else:
            g = self.problem.check_wrench(wrench)
        return g

    # ---------------------------------------------------------------------- solves
    def solve_into(self, wrench: np.ndarray, out: np.ndarray) -> int:
        """Low-level solve: write lambda (m,) into ``out``; return the kernel status code.

        0 optimal, 1 infeasible (certificate), 2 infeasible (outside range(G)); after a
        fallback to ``socp`` the code of its status.  ``wrench`` must be a float64 (6,)
        array and ``out`` a float64 (m,) array; no Solution object is built.
        """
        self._check_unchanged()
        g = wrench
        if not (g.__class__ is np.ndarray and g.dtype is _F8 and g.shape == _SHAPE6):
            g = self._wrench(wrench)
        if not (
            out.__class__ is np.ndarray
            and out.dtype is _F8
            and out.shape == self._out_shape
            and out.flags.c_contiguous
        ) and not (
            isinstance(out, np.ndarray)
            and out.dtype == np.float64
            and out.shape == self._out_shape
            and out.flags.c_contiguous
        ):
            raise DimensionError(
                f"out must be a contiguous float64 array of shape ({self.problem.n_vars},)"
            )
        cf, ci, wf, wi = self._kargs
        code = _solve_one(g, cf, ci, wf, wi, out, self.max_iter, self._info)
        self.stats["solves"] += 1
        if code == 0:
            return 0
        if code == K.BAD_INPUT:
            raise InputError(f"wrench must contain only finite numbers, got {g.tolist()!r}")
        if code in (K.INFEASIBLE, K.OUTSIDE_RANGE):
            self.stats["infeasible"] += 1
        elif code != K.OPTIMAL and self.fallback:
            sol = self._fallback(g, code)
            out[:] = sol.lam
            code = _STATUS_CODE[sol.status]
        return int(code)

    def solve(self, wrench: object) -> Solution:
        """Optimal contact forces for one load g = [f; m] (6,) [N, N m] on the object."""
        self._check_unchanged()
        if wrench.__class__ is np.ndarray and wrench.dtype is _F8 and wrench.shape == _SHAPE6:
            g = wrench.copy()  # the Solution keeps its own load
        else:
            g = np.array(self._wrench(wrench), dtype=float)
        start = time.perf_counter()
        lam = np.empty(self.problem.n_vars)
        code = K.solve_one(
            g, self._cf, self._ci, self._wf, self._wi, lam, self.max_iter, self._info
        )
        elapsed = time.perf_counter() - start
        self.stats["solves"] += 1
        return self._solution(g, lam, code, self._info, elapsed)

    def solve_batch(self, wrenches: object) -> list[Solution]:
        """Solve many loads (n, 6) in one kernel call, in order, each warm-started."""
        self._check_unchanged()
        gs = np.ascontiguousarray(check_matrix(_LOADS, wrenches, (None, 6)))
        n = gs.shape[0]
        lams = np.empty((n, self.problem.n_vars))
        codes = np.zeros(n, dtype=np.int64)
        iters = np.zeros(n, dtype=np.int64)
        start = time.perf_counter()
        K.solve_many(
            gs,
            self._cf,
            self._ci,
            self._wf,
            self._wi,
            lams,
            self.max_iter,
            codes,
            iters,
            self._info,
        )
        per = (time.perf_counter() - start) / max(n, 1)
        bad = np.nonzero(codes == K.BAD_INPUT)[0]
        if bad.size:
            raise InputError(f"wrenches must be finite; row(s) {bad.tolist()} are not")
        self.stats["solves"] += n
        info = np.zeros(4)
        out = []
        for t in range(n):
            info[0] = iters[t]
            info[2] = lams[t] @ lams[t]  # the objective (the kernel's info is the last load's)
            out.append(
                self._solution(gs[t].copy(), lams[t].copy(), int(codes[t]), info, per, batch=True)
            )
        return out

    # -------------------------------------------------------------------- helpers
    def _solution(
        self,
        g: np.ndarray,
        lam: np.ndarray,
        code: int,
        info: np.ndarray,
        elapsed: float,
        batch: bool = False,
    ) -> Solution:
        p = self.problem
        if code == K.BAD_INPUT:
            raise InputError(f"wrench must contain only finite numbers, got {g.tolist()!r}")
        if code == K.OPTIMAL:
            if batch:  # w of this member is gone: multipliers from the primal answer
                make = lambda: Certificate.from_primal(p, g, lam)  # noqa: E731
            else:
                w = self._w.copy()
                make = lambda: certificate_from_kernel(p, g, lam, w, *self._dual_map)  # noqa: E731
            # |lambda|^2 summed by the kernel's check
            return optimal_solution(p, g, lam, float(info[2]), elapsed, int(info[0]), make)
        if code in (K.INFEASIBLE, K.OUTSIDE_RANGE):
            self.stats["infeasible"] += 1
            extra: dict[str, Any] = {"fallback": False, "reason": _REASON[code]}
            if code == K.OUTSIDE_RANGE:
                extra["range_residual"] = p.range_residual(g)
            return Solution(
                p,
                g,
                np.full(p.n_vars, np.nan),
                "infeasible",
                "realtime",
                solve_time=elapsed,
                iterations=int(info[0]),
                info=extra,
            )
        if not self.fallback:
            return Solution(
                p,
                g,
                np.full(p.n_vars, np.nan),
                _STATUS[code],
                "realtime",
                solve_time=elapsed,
                iterations=int(info[0]),
                info={"fallback": False, **_NO_ANSWER.get(code, {})},
            )
        sol = self._fallback(g, code)
        sol.solve_time += elapsed
        return sol

    def _fallback(self, g: np.ndarray, code: int) -> Solution:
        """Solve with ``socp`` (exact interior point) when the fast path fails."""
        from ..solvers.registry import solve  # cached socp solver (the registry's bounded map)

        self.stats["fallback"] += 1
        sol = solve(self.problem, g, "socp")
        sol.method = "realtime"
        sol.info["fallback"] = True
        sol.info["fast_path_status"] = (
            "undecided" if code == K.UNDECIDED else _STATUS.get(code, str(code))
        )
        if sol.status == "infeasible":
            self.stats["infeasible"] += 1
        return sol
