"""RealtimeSolver: one grasp, a stream of loads, the exact optimum of ``socp`` per load.

Set-up (once per grasp) flattens the problem's conic form (:mod:`graspforce.core.conic_form`: G,
the torque rows with their masks and scaling, f_min, the cones' mu and 1/mu_t; the one place a
constraint is written) into the kernel's buffers (see :mod:`graspforce.realtime.kernel` for the
algorithm) and runs the compiled kernel once so the first real solve is fast.  A solve is
then: check the wrench, one kernel call (the whole Newton loop, no heap allocation), wrap the
answer.  When the fast path does not converge or
its answer fails the exact-constraint check, the solver falls back to ``socp`` and records it
(``info["fallback"] = True``, ``stats["fallback"]``).  Every answer's ``certificate`` (kernel
duals; the Farkas ray when infeasible) is built on first access (:mod:`.certificate`).

First use: when numba's cache does not hold the kernel yet, the solver does not wait for
numba to compile it (a minute or more after an install): :data:`COMPILED` starts one
background compile (:mod:`graspforce.compiling`) and the solves answer with ``socp``, the
same problem's same certified optimum, flagged ``info["kernel"]`` and counted in
``stats["compiling"]``; once the cache holds the kernel the next solve loads it (about a
second) and runs it.  ``GRASPFORCE_COMPILE=sync`` compiles in-process instead.
"""

from __future__ import annotations

import math
import operator
import time
from dataclasses import dataclass
from functools import partial
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..compiling import Target, forced
from ..core.checks import check_int, check_matrix, check_vector
from ..core.conic_form import ConicForm, unit_rows
from ..core.problem import ForceProblem
from ..core.solution import TOLERANCES, Solution
from ..core.status import KERNEL_STATUS, STATUS_CODE, Status
from ..core.tolerances import RANK_RTOL
from ..errors import DimensionError, InputError
from . import kernel as K
from .certificate import KernelDuals, lazy_solution, optimal_solution, pick_ray
from .notice import compile_notice
from .result import BatchResult, actuator_rows

__all__ = ["COMPILED", "KernelStats", "RealtimeSolver"]

#: the compiled functions RealtimeSolver calls (see graspforce.compiling: first use)
COMPILED = Target(
    "realtime",
    "real-time kernel",
    lambda: (K.solve_one, pick_ray),
    "graspforce.realtime.warmup:warm_solver",
)
_COMPILING_REASON = "; socp answered (the same optimum)"
#: the methods a solver answers through socp while its kernel compiles (instance attributes
#: then, so the compiled path's methods carry no test for it)
_PENDING = ("solve", "solve_into", "solve_batch")
_OUT_ERROR = "out must be a contiguous float64 array of shape ({},)"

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
    method (solution.TOLERANCES), the Newton stopping tolerance and the certify bound."""
    tols = np.zeros(K.N_TOLS)
    tols[K.TOL_EQ] = TOLERANCES["equilibrium"]
    tols[K.TOL_CONE] = TOLERANCES["cone"]
    tols[K.TOL_TORQUE] = TOLERANCES["torque"]
    tols[K.TOL_NEWTON] = NEWTON_TOL
    tols[K.TOL_BOUND] = CERTIFY_BOUND
    return tols


class KernelRows(NamedTuple):
    """The kernel's torque rows, made from the conic form's torque blocks (see _torque_rows).

    rows (q, m) unit rows a in x = W lambda; bconst (q,) = -c; position (q,) each row's index
    in the conic form's stacked limit rows; norm (q,) |W^-1 A_row| of that stored row (a =
    W^-1 A_row / norm); sign (q,) +1, or -1 for the lower side of an equality row (whose
    form row is A_row lambda = b: the kernel's row is -A_row lambda <= -b); never: (stacked
    position, sign) of rows 0 <= b < 0 (no force satisfies).
    """

    rows: np.ndarray
    bconst: np.ndarray
    position: np.ndarray
    norm: np.ndarray
    never: np.ndarray
    sign: np.ndarray | None = None
    never_sign: np.ndarray | None = None


#: the conic form's blocks the kernel takes as its rows a^T x <= c, in order (kind rank)
_KERNEL_BLOCKS = ("torque_upper", "torque_lower", "actuator_upper", "actuator_lower",
                  "equality_upper", "equality_lower")  # fmt: skip


def _torque_rows(form: ConicForm, winv: np.ndarray) -> KernelRows:
    """The conic form's limit rows A lambda <= b on J^T lambda, as the kernel's rows
    a^T x <= c in x = W lambda: a = W^-1 A_row / n, c = b / n, n = |W^-1 A_row|
    (:func:`graspforce.core.conic_form.unit_rows`; unit rows keep the dual Hessian well
    scaled).  The joints' rows ("torque_upper"/"torque_lower")
    come first, by joint, upper row first; then an actuation's actuator rows, by actuator;
    then each equality row A_row lambda = b as the pair A_row lambda <= b, -A_row lambda <=
    -b (its free multiplier is the pair's difference; the dual stays bound-constrained).

    A row with A_row = 0 (a joint no contact moves) reads 0 <= b: always true (dropped) or,
    when b < 0, never (listed in ``never``: the problem is infeasible for every load).
    """
    m = winv.size
    parts = []  # (kind rank, index, side 0 upper / 1 lower, stacked position, row, b, sign)
    for name in _KERNEL_BLOCKS:
        lim = form.block(name)
        if lim is None:
            continue
        rank, side = divmod(_KERNEL_BLOCKS.index(name), 2)
        A, b, _ = lim.dense()
        start = form.limit_offset(name)
        for a in range(lim.n_rows):
            parts.append((rank, int(lim.index[a]), side, start + a, A[a], float(b[a]), 1.0))
    eq = form.block("equality")
    if eq is not None:
        A, b, _ = eq.dense()
        start = form.limit_offset("equality")
        for a in range(eq.n_rows):
            for side, sgn in ((0, 1.0), (1, -1.0)):
                parts.append((2, int(eq.index[a]), side, start + a, sgn * A[a], sgn * b[a], sgn))
    parts.sort(key=lambda t: (t[0], t[1], t[2]))
    if not parts:
        z, zi = np.zeros(0), np.zeros(0, dtype=np.intp)
        return KernelRows(np.zeros((0, m)), z, zi, z, zi, z, z)
    _, _, _, pos, row, b, sgn = (np.array(col) for col in zip(*parts))
    a, c, n, live = unit_rows(row.reshape(-1, m), b.astype(float), winv)
    never = ~live & (b < 0.0)
    return KernelRows(
        a, -c, pos[live].astype(np.intp), n, pos[never].astype(np.intp),
        sgn[live].astype(float), sgn[never].astype(float),
    )  # fmt: skip


def _cone_parameters(form: ConicForm, kinds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mu (n_c,), 1/mu_t (n_c,), 0 for hard contacts) from the conic form's friction rows
    -D lambda in SOC: D_i = (mu, 1, 1) per hard contact, (1, 1/mu, 1/mu, 1/mu_t) per soft
    one (the kernel projects onto the cones in these parameters)."""
    D, offs = form.cone_scaling, form.offsets[:-1]
    hard = kinds == 0
    soft_o = offs[~hard]
    expected = np.ones(D.size)
    expected[offs[hard]] = D[offs[hard]]
    expected[soft_o + 1] = expected[soft_o + 2] = D[soft_o + 1]
    expected[soft_o + 3] = D[soft_o + 3]
    if not np.array_equal(D, expected):  # pragma: no cover - a change of the cone form
        raise RuntimeError("the real-time kernel needs the cone scaling (mu, 1, 1) / (1, 1/mu, "
                           "1/mu, 1/mu_t) of graspforce.core.conic_form")  # fmt: skip
    mu = np.where(hard, D[offs], 1.0 / D[np.where(hard, offs, offs + 1)])
    tinv = np.where(hard, 0.0, D[np.where(hard, offs, offs + 3)])
    return mu, tinv


def _min_normal(form: ConicForm) -> np.ndarray:
    """f_min (n_c,) [N] from the conic form's "min_normal" rows -l_n,i <= -f_min,i (the
    kernel applies them inside its cone projections, so it needs them as bounds on l_n)."""
    p = form.problem
    f = np.zeros(p.n_contacts)
    lim = form.block("min_normal")
    if lim is None:
        return f
    A, b, scale = lim.dense()
    expected = np.zeros_like(A)
    expected[np.arange(lim.n_rows), p.normal_index[lim.index]] = -scale
    if not np.array_equal(A * scale[:, None], expected):  # pragma: no cover - a form change
        raise RuntimeError("the real-time kernel needs min_normal rows of the form -l_n <= b")
    f[lim.index] = -b * scale
    return f


@dataclass(frozen=True)
class KernelStats:
    """What the compiled kernel did on the last load it solved (:attr:`RealtimeSolver.last_stats`).

    All zero before the first load and after :meth:`RealtimeSolver.reset`.  A load the
    kernel handed to ``socp`` (a fallback) keeps the kernel's own counts.

    Attributes
    ----------
    iterations : Newton iterations (0: the warm start or the table's start already solved it,
        or the load was decided before the loop: outside range(G), a kept certificate).
        The same count as the answer's ``Solution.iterations`` when the kernel answered.
    line_search_trials : trial points the line searches evaluated, over all iterations (one
        per accepted full step; more when steps were shortened).
    speculative_polishes : certificate polishes tried below the Farkas-bound gate, because a
        candidate ray's bound exceeded the forces of every load solved before (at most 2
        per load; see :mod:`graspforce.realtime.kernel`).
    """

    iterations: int
    line_search_trials: int
    speculative_polishes: int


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
    warm-started from the previous load's multipliers.  With an actuation
    (:class:`graspforce.Actuation`) the kernel's rows are ``problem.limit_rows``: the
    actuator limits, and each equality row as a pair with lower == upper (its free
    multiplier the pair's difference).

    Parameters
    ----------
    problem : the grasp's :class:`ForceProblem`.  Soft contacts need torsion_weight > 0
        (with weight 0 the optimum is not unique; use ``method="socp"``).
    max_iter : Newton iteration limit per load before falling back to ``socp``.
    fallback : fall back to ``socp`` when the fast path fails (else report its status).

    Notes
    -----
    Infeasible loads are reported only with an exact Farkas certificate (see
    :mod:`graspforce.realtime.kernel`); when the kernel's dual bound shows that every
    feasible answer would need ||W lambda|| > CERTIFY_BOUND times the force scale but no exact
    certificate is found (e.g. a feasible load at very low friction), the load goes to the
    exact ``socp`` fallback, counted in ``stats["fallback"]``, so the status is always the
    one ``socp`` gives.  Loads outside range(G) are infeasible, as for every method.

    Attributes
    ----------
    stats : dict with counters "solves", "fallback" (answered by ``socp``), "infeasible",
        "compiling" (answered by ``socp`` while the kernel compiled in the background; also
        counted in "fallback").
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
        form = ConicForm(p)  # every constraint row the kernel needs comes from the one assembly
        if form.block("max_normal") is not None:
            raise InputError(
                "the realtime solver does not handle max_normal (a normal force limit) yet; "
                "use method='socp' for this problem"
            )
        self.problem = p
        self.max_iter = int(max_iter)
        self.fallback = bool(fallback)
        self.stats = {"solves": 0, "fallback": 0, "infeasible": 0, "compiling": 0}
        self._refs = {name: getattr(p, name) for name in _WATCHED}
        self._snap = {n: None if a is None else a.copy() for n, a in self._refs.items()}
        self._scalars = (p.torsion_weight, p.friction_safety, p.models)
        # the per-call change test: same objects, still read-only (see _check_unchanged)
        self._ref_tuple = tuple(self._refs[n] for n in _WATCHED)
        self._ref_arrays = tuple(a for a in self._ref_tuple if a is not None)
        self._build(form)
        self._g = np.zeros(6)
        self._info = np.zeros(4)
        self._out_shape = (p.n_vars,)
        self._kargs = (self._cf, self._ci, self._wf, self._wi)
        # True while numba compiles the kernel elsewhere (socp answers; see _kernel_now)
        self._pending = not COMPILED.ready()
        if self._pending:  # the solves answer with socp; the compiled path pays no test
            self.__dict__.update(zip(_PENDING, (self._pending_solve, self._pending_solve_into,
                                                self._pending_solve_batch)))  # fmt: skip
        else:
            self._warm_up()

    # ---------------------------------------------------------------------- set-up
    def _build(self, form: ConicForm) -> None:
        p = self.problem
        nc, m = p.n_contacts, p.n_vars
        G = form.equilibrium.toarray()
        winv = 1.0 / p.weights
        Gs = G * winv  # G W^-1: the grasp matrix in scaled variables x = W lambda
        u, s, vt = np.linalg.svd(Gs)
        r = int(np.sum(s > RANK_RTOL * max(s[0], 1e-300)))
        S = (u[:, :r] / s[:r]).T  # beta = -S g
        Up = u[:, r:].T
        T = _torque_rows(form, winv)
        lim = p.limit_rows  # the compiled check's rows: joints, actuators, equality rows
        k = lim.n_rows
        JT = np.ascontiguousarray(lim.matrix.T) if k else np.zeros((0, m))
        tl = lim.lower if k else np.zeros(0)
        tu = lim.upper if k else np.zeros(0)
        A = np.vstack([vt[:r], T.rows])
        bconst = np.concatenate([np.zeros(r), T.bconst])
        always_infeasible = T.never.size > 0
        q = A.shape[0] - r
        kinds = np.array([md.kind for md in p.models], dtype=np.int64)
        offs = p.offsets[:-1].astype(np.int64)
        mu, tinv = _cone_parameters(form, kinds)
        d3 = tinv / max(p.torsion_weight, 1e-300) * (kinds == 1)
        tols = kernel_tolerances()
        pinv = p.pinv.copy()  # thin SVD (linear memory); the kernel gets its own array
        data = {
            K.CF.A: A,
            K.CF.AT: A.T,
            K.CF.BCONST: bconst,
            K.CF.S: S,
            K.CF.UP: Up,
            K.CF.MU: mu,
            K.CF.D3: d3,
            K.CF.FMIN: _min_normal(form),
            K.CF.TINV: tinv,
            K.CF.WINV: winv,
            K.CF.G: G,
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
        self._spec = isec[K.WI.SPEC]  # speculative polishes left (set per load by the kernel)
        self._spec[:] = K._SPEC_TRIES  # none used yet
        # warm-start table, previous b, the largest force seen (the speculative gate)
        self._table = (isec[K.WI.TAB], wsec[K.WF.PREVB], wsec[K.WF.KMAX])
        self._winv = winv
        self._weights = p.weights.copy()
        self.rank, self.n_torque_rows = r, q
        self._certs = wsec[K.WF.CERT].reshape((K.N_CERTS, r + q))  # the kernel's exact rays
        self._ray_data = (S, bconst, self._certs, self._has_cert)
        self._duals = KernelDuals(
            form, S, T.position, T.norm, Up, T.never, sign=T.sign, never_sign=T.never_sign
        )  # -> Certificate

    def _warm_up(self) -> None:
        """Run the kernel once (compiles on first use, then loads from numba's cache)."""
        p = self.problem
        lam = np.zeros(p.n_vars)
        g = -p.G @ np.where(np.isin(np.arange(p.n_vars), p.normal_index), 1.0, 0.0)
        with compile_notice():  # one line on stderr if numba is compiling (first use)
            self._run_once(g, lam)
        self.reset()

    def _kernel_now(self) -> bool:
        """While pending: whether the kernel can run now (then it is loaded: ~1 s once)."""
        if not COMPILED.ready():
            return False
        self._warm_up()
        self._pending = False
        for name in _PENDING:
            self.__dict__.pop(name, None)  # the class's compiled-path methods again
        return True

    def load_kernel(self) -> None:
        """Load the compiled kernel now, compiling it in this process if numba's cache does
        not hold it (waits; for uses that need the kernel itself, e.g. its multipliers)."""
        if self._pending:
            with forced("sync"):
                self._kernel_now()

    @property
    def kernel_ready(self) -> bool:
        """Whether solves run the compiled kernel (False: ``socp`` answers while it compiles)."""
        return not self._pending or self._kernel_now()

    def _while_compiling(self, g: np.ndarray) -> Solution:
        """``socp``'s answer for g, flagged, while the kernel compiles in the background."""
        if not np.all(np.isfinite(g)):
            raise InputError(f"wrench must contain only finite numbers, got {g.tolist()!r}")
        from ..solvers.registry import solve  # cached socp solver (the registry's bounded map)

        start = time.perf_counter()
        sol = solve(self.problem, g, "socp")
        sol.method = "realtime"
        sol.solve_time = time.perf_counter() - start
        sol.info["fallback"] = True
        sol.info["kernel"] = COMPILED.note() + _COMPILING_REASON
        for key in ("solves", "fallback", "compiling"):
            self.stats[key] += 1
        if sol.status == Status.INFEASIBLE:
            self.stats["infeasible"] += 1
        return sol

    def _pending_solve(self, wrench: object) -> Solution:
        """:meth:`solve` while the kernel compiles in the background."""
        self._check_unchanged()
        if self._kernel_now():
            return self.solve(wrench)
        return self._while_compiling(np.array(self._wrench(wrench), dtype=float))

    def _pending_solve_into(self, wrench: np.ndarray, out: np.ndarray) -> int:
        """:meth:`solve_into` while the kernel compiles in the background."""
        self._check_unchanged()
        if self._kernel_now():
            return self.solve_into(wrench, out)
        g = self._wrench(wrench)
        if not (
            isinstance(out, np.ndarray)
            and out.dtype == np.float64
            and out.shape == self._out_shape
            and out.flags.c_contiguous
        ):
            raise DimensionError(_OUT_ERROR.format(self.problem.n_vars))
        sol = self._while_compiling(np.array(g, dtype=float))
        out[:] = sol.lam
        return int(STATUS_CODE[sol.status])

    def _pending_solve_batch(self, wrenches: object) -> list[Solution]:
        """:meth:`solve_batch` while the kernel compiles in the background."""
        self._check_unchanged()
        if self._kernel_now():
            return self.solve_batch(wrenches)
        gs = np.ascontiguousarray(check_matrix(_LOADS, wrenches, (None, 6)))
        return [self._while_compiling(g.copy()) for g in gs]

    def _run_once(self, g: np.ndarray, lam: np.ndarray) -> None:
        K.solve_one(g, self._cf, self._ci, self._wf, self._wi, lam, self.max_iter, self._info)
        ray = np.empty(self._w.size)
        S, bconst, certs, _ = self._ray_data
        pick_ray(g, S, bconst, certs, 0, ray)  # compile (or load) the ray pick too

    def _solve_members(self, gs: np.ndarray, lams: np.ndarray):
        """Solve the loads gs (n, 6) in order into lams (n, m), each warm-started from the
        previous answer, keeping what each member's certificate needs before the next load
        overwrites the kernel's scratch: the multipliers w of an optimal member, the exact
        Farkas ray of an infeasible one (has_ray 1; 0 when none is stored, e.g. outside
        range(G)).  Returns (codes, iterations, duals (n, rank + q), has_ray).

        A Python loop over the compiled per-load call rather than one compiled loop: a
        compiled caller in this file would keep a stale copy of the kernel in numba's cache
        when only kernel.py changes (numba does not track other files).
        """
        n = gs.shape[0]
        codes = np.zeros(n, dtype=np.int64)
        iters = np.zeros(n, dtype=np.int64)
        duals = np.zeros((n, self._w.size))
        has_ray = np.zeros(n, dtype=np.int64)
        cf, ci, wf, wi = self._kargs
        S, bconst, certs, has_cert = self._ray_data
        w, info, maxit = self._w, self._info, self.max_iter
        for t in range(n):
            code = _solve_one(gs[t], cf, ci, wf, wi, lams[t], maxit, info)
            codes[t] = code
            iters[t] = int(info[0])
            if code == K.OPTIMAL:
                duals[t] = w
            elif code == K.INFEASIBLE:
                has_ray[t] = pick_ray(gs[t], S, bconst, certs, int(has_cert[0]), duals[t])
        return codes, iters, duals, has_ray

    def reset(self) -> None:
        """Forget the warm start (the next solve starts from y = 0, nu = 0)."""
        self._w[:] = 0.0
        self._has_cert[:] = 0  # no certificate
        self._theta[:] = 0.0  # no root guesses
        self._state[:] = 0  # no saved state
        for arr in self._table:  # an empty table; w = 0 is the start for b = 0
            arr[:] = 0
        self._info[:] = 0.0  # last_stats: no load solved since
        self._spec[:] = K._SPEC_TRIES

    @property
    def last_stats(self) -> KernelStats:
        """What the compiled kernel did on the last load (:class:`KernelStats`: iterations,
        line-search trials, speculative polishes); read-only, a new object per access."""
        return KernelStats(
            iterations=int(self._info[0]),
            line_search_trials=int(self._info[3]),
            speculative_polishes=K._SPEC_TRIES - int(self._spec[0]),
        )

    @property
    def multipliers(self) -> np.ndarray:
        """Copy of the dual state w = (y, nu) (rank + n_torque_rows,) of the last solve: the
        equilibrium multipliers in the kernel's orthonormal basis, then the torque rows' nu >= 0
        (the next solve's warm start).  Only the kernel has them: while it compiles in the
        background (``kernel_ready`` False) this raises; :meth:`load_kernel` waits for it."""
        if self._pending and not self._kernel_now():
            raise InputError(
                "the real-time kernel is still compiling in the background (socp answered the "
                "last solve, so there are no kernel multipliers); call load_kernel() first"
            )
        return self._w.copy()

    def warm_start(self, multipliers: ArrayLike) -> None:
        """Start the next solve from given dual multipliers (same layout as :attr:`multipliers`,
        e.g. a learned prediction); torque multipliers are clipped at 0.  Only the starting
        point changes: the answer is the same optimum, certified as always."""
        w = check_vector("multipliers (the layout of RealtimeSolver.multipliers)", multipliers,
                         self._w.size)  # fmt: skip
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

    def _wrench(self, wrench: ArrayLike) -> np.ndarray:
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
            raise DimensionError(_OUT_ERROR.format(self.problem.n_vars))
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
            code = STATUS_CODE[sol.status]
        return int(code)

    def solve(self, wrench: ArrayLike) -> Solution:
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

    def solve_batch(self, wrenches: ArrayLike) -> BatchResult:
        """Solve many loads (n, 6) in order, each warm-started from the previous answer.

        Returns a :class:`~graspforce.realtime.result.BatchResult` (arrays first).  Each
        member keeps its own kernel multipliers (or, when infeasible, its Farkas ray), so
        ``result.solution(i).certificate`` is built lazily from the kernel's duals as for
        :meth:`solve`.  Members whose fast path fails are solved by ``socp`` here (when
        ``fallback`` is on), so the arrays hold every final answer.
        """
        self._check_unchanged()
        gs = np.ascontiguousarray(check_matrix(_LOADS, wrenches, (None, 6)))
        n, p = gs.shape[0], self.problem
        lams = np.empty((n, p.n_vars))
        start = time.perf_counter()
        codes, iters, duals, has_ray = self._solve_members(gs, lams)
        per = (time.perf_counter() - start) / max(n, 1)
        bad = np.nonzero(codes == K.BAD_INPUT)[0]
        if bad.size:
            raise InputError(f"wrenches must be finite; row(s) {bad.tolist()} are not")
        self.stats["solves"] += n
        ok = codes == K.OPTIMAL
        infeasible = (codes == K.INFEASIBLE) | (codes == K.OUTSIDE_RANGE)
        self.stats["infeasible"] += int(infeasible.sum())
        lams[~ok] = np.nan  # the kernel writes lambda only for an optimal answer
        status = np.array([KERNEL_STATUS.get(int(c), Status.NUMERICAL_ERROR) for c in codes],
                          dtype=str)  # fmt: skip
        objective = np.where(ok, np.einsum("ij,ij->i", lams, lams), np.nan)
        solve_time = np.full(n, per)
        fallback = np.zeros(n, dtype=bool)
        redone: dict[int, Solution] = {}
        if self.fallback:
            for t in np.nonzero(~ok & ~infeasible)[0].tolist():
                sol = self._fallback(gs[t], int(codes[t]))
                sol.solve_time += per
                redone[t] = sol
                lams[t] = sol.lam
                status[t] = sol.status
                objective[t] = sol.objective if sol.found else np.nan
                iters[t] = sol.iterations
                solve_time[t] = sol.solve_time
                fallback[t] = True
        member = partial(self._member_solution, gs, lams, codes, iters, objective, duals,
                         has_ray, per, redone)  # fmt: skip
        torques = None if p.jacobian is None else lams @ p.jacobian
        return BatchResult(
            status, objective, lams, np.full(n, p.n_vars), torques,
            actuator_rows(p.actuation, torques), solve_time, iters, fallback, gs,
            _make_solution=member,
        )  # fmt: skip

    def _member_solution(
        self, gs, lams, codes, iters, objective, duals, has_ray, per, redone, t: int
    ) -> Solution:
        """Member t of a :meth:`solve_batch` result as a Solution (no counters change: the
        batch counted its members when it solved them)."""
        if t in redone:
            return redone[t]
        g, lam, code = gs[t].copy(), lams[t].copy(), int(codes[t])
        if code == K.OPTIMAL:
            w = duals[t]
            make = lambda: self._duals.certificate(g, lam, w)  # noqa: E731
            return optimal_solution(self.problem, g, lam, float(objective[t]), per,
                                    int(iters[t]), make)  # fmt: skip
        if code in (K.INFEASIBLE, K.OUTSIDE_RANGE):
            return self._infeasible(g, lam, code, int(iters[t]), per,
                                    duals[t] if has_ray[t] else None)  # fmt: skip
        return self._no_answer(g, code, int(iters[t]), per)

    # -------------------------------------------------------------------- helpers
    def _solution(
        self,
        g: np.ndarray,
        lam: np.ndarray,
        code: int,
        info: np.ndarray,
        elapsed: float,
        w: np.ndarray | None = None,
        ray: np.ndarray | None = None,
    ) -> Solution:
        """The Solution of one kernel answer.  ``w``: this answer's kernel multipliers (None:
        the solver's current ones, i.e. the last load's); ``ray``: its exact Farkas ray (None:
        pick it from the kernel's stored certificates now, before the next load)."""
        p = self.problem
        if code == K.BAD_INPUT:
            raise InputError(f"wrench must contain only finite numbers, got {g.tolist()!r}")
        if code == K.OPTIMAL:
            w = self._w.copy() if w is None else w
            make = lambda: self._duals.certificate(g, lam, w)  # noqa: E731
            # |lambda|^2 summed by the kernel's check
            return optimal_solution(p, g, lam, float(info[2]), elapsed, int(info[0]), make)
        if code in (K.INFEASIBLE, K.OUTSIDE_RANGE):
            self.stats["infeasible"] += 1
            return self._infeasible(g, lam, code, int(info[0]), elapsed, ray)
        if not self.fallback:
            return self._no_answer(g, code, int(info[0]), elapsed)
        sol = self._fallback(g, code)
        sol.solve_time += elapsed
        return sol

    def _infeasible(
        self,
        g: np.ndarray,
        lam: np.ndarray,
        code: int,
        iterations: int,
        elapsed: float,
        ray: np.ndarray | None,
    ) -> Solution:
        """The infeasible answer of kernel code INFEASIBLE / OUTSIDE_RANGE (lam is NaN)."""
        p = self.problem
        extra: dict[str, Any] = {"fallback": False, "reason": _REASON[code]}
        if code == K.OUTSIDE_RANGE:
            extra["range_residual"] = p.range_residual(g)
        make = self._ray_maker(g, code, ray)
        return lazy_solution(p, g, lam, Status.INFEASIBLE, math.nan, elapsed, iterations, extra,
                             make)  # fmt: skip

    def _no_answer(self, g: np.ndarray, code: int, iterations: int, elapsed: float) -> Solution:
        """The answer of a failed fast path without the socp fallback (``fallback=False``)."""
        p = self.problem
        return Solution(
            p,
            g,
            np.full(p.n_vars, np.nan),
            KERNEL_STATUS[code],
            "realtime",
            solve_time=elapsed,
            iterations=iterations,
            info={"fallback": False, **_NO_ANSWER.get(code, {})},
        )

    def _ray_maker(self, g: np.ndarray, code: int, ray: np.ndarray | None):
        """A function building the infeasible answer's Farkas certificate (see
        :mod:`.certificate`): the range-space ray, the kernel's exact ray, or the ray of a
        torque row no force can meet."""
        duals = self._duals
        if code == K.OUTSIDE_RANGE:
            return lambda: duals.outside_range_ray(g)
        if ray is None:
            S, bconst, certs, has_cert = self._ray_data
            ray = np.empty(self._w.size)
            if not pick_ray(g, S, bconst, certs, int(has_cert[0]), ray):
                ray = None
        if ray is not None:
            return lambda: duals.ray(g, ray)
        if duals.never.size:
            return lambda: duals.impossible_row_ray(g)
        return None  # pragma: no cover - the kernel says INFEASIBLE only with a ray

    def _fallback(self, g: np.ndarray, code: int) -> Solution:
        """Solve with ``socp`` (exact interior point) when the fast path fails."""
        from ..solvers.registry import solve  # cached socp solver (the registry's bounded map)

        self.stats["fallback"] += 1
        sol = solve(self.problem, g, "socp")
        sol.method = "realtime"
        sol.info["fallback"] = True
        sol.info["fast_path_status"] = (
            "undecided" if code == K.UNDECIDED else KERNEL_STATUS.get(code, str(code))
        )
        if sol.status == Status.INFEASIBLE:
            self.stats["infeasible"] += 1
        return sol
