"""``gf.solve_many``: many different grasps, one load each (or one for all), in compiled code.

The members (:class:`~graspforce.Grasp` objects, or :class:`~graspforce.ForceProblem` with
torque limits, f_min, friction safety, torsion weights) are packed into flat arrays in one
vectorised pass (:mod:`.batch_pack`); then one numba call, parallel over the cores
(``prange`` over chunks of members, each chunk with its own kernel buffers), builds each
member's grasp matrix G, its equilibrium basis (Cholesky-QR, the SVD only for rank-deficient
or ill-conditioned G), the torque rows and cones (:mod:`.batch_setup`), and runs the
cold-started dual Newton solve of :mod:`graspforce.realtime.kernel` with its exact Farkas
certificates and its compiled exact-constraint check: the answer ``socp`` gives for the
member (objective ||lambda||^2).  A member whose fast path fails (no convergence, check
failed, undecided) is solved again by ``socp`` (counted in ``fallback``).

First use: when numba's cache does not hold the batch kernel yet (its compile takes minutes
of CPU after an install), :data:`COMPILED` starts one background compile
(:mod:`graspforce.compiling`) and every member is answered by ``socp`` meanwhile (the same
optimum; ``fallback`` True, ``BatchResult.kernel`` says why); a later call, once the cache
holds the kernel, runs it.  ``GRASPFORCE_COMPILE=sync`` compiles in-process instead.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from functools import partial

import numba
import numpy as np
from numpy.typing import ArrayLike

from ..compiling import Target
from ..core.checks import check_matrix, check_vector
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..core.status import FINAL_CODES, KERNEL_STATUS, KernelCode
from ..errors import DimensionError, InputError
from . import kernel as K
from .batch_pack import check_problem, pack
from .batch_setup import solve_chunk
from .notice import compile_notice
from .result import BatchResult, padded_rows, primal_solution
from .solver import kernel_tolerances

__all__ = ["solve_many"]

#: kernel status code -> status of the final codes ("" for the codes the socp fallback decides)
_STATUS = np.full(max(KernelCode) + 1, "", dtype=object)
_STATUS[list(FINAL_CODES)] = [KERNEL_STATUS[c] for c in FINAL_CODES]
MAX_ITER = 60
#: fewest members per chunk handed to a thread (smaller batches run in the calling thread)
_MIN_CHUNK = 32
#: members packed at once (the next block is packed while this one solves)
_BLOCK = 2048
_POOL: tuple[tuple[int, int], ThreadPoolExecutor] | None = None
#: the compiled function solve_many calls (see graspforce.compiling: first use)
COMPILED = Target(
    "batch", "batch kernel of gf.solve_many", lambda: (solve_chunk,),
    "graspforce.realtime.warmup:warm_batch",
)  # fmt: skip


def _wrenches(wrenches: ArrayLike, n: int) -> np.ndarray:
    """(n, 6) loads from one 6-vector (for every grasp) or an (n, 6) array."""
    try:
        one = np.ndim(wrenches) == 1
    except ValueError:  # ragged nesting
        one = False
    if one:
        g = check_vector("wrench (6 numbers [N, N m])", wrenches, 6)
        return np.ascontiguousarray(np.broadcast_to(g, (n, 6)))
    gs = check_matrix("wrenches (one 6-vector, or n x 6 [N, N m])", wrenches, (None, 6))
    if gs.shape[0] != n:
        raise DimensionError(f"wrenches has {gs.shape[0]} rows for {n} grasps")
    return np.ascontiguousarray(gs)


def solve_many(
    grasps_or_problems: Sequence[Grasp | ForceProblem],
    wrenches: ArrayLike,
    method: str = "realtime",
    max_iter: int = MAX_ITER,
) -> BatchResult:
    """Solve one load per grasp (``wrenches`` (n, 6)) or one load for all (``(6,)``).

    ``grasps_or_problems``: a sequence of :class:`Grasp` and/or :class:`ForceProblem`
    (``max_normal`` limits and soft contacts with torsion_weight 0 are refused, as by
    :class:`RealtimeSolver`).  ``method="realtime"`` (the default): compiled set-up and
    dual Newton solve of every member, parallel over the cores, ``socp`` again where the
    fast path fails (``fallback``); any other method name solves each member with it.

    Returns a :class:`~graspforce.realtime.result.BatchResult`.  Members of different sizes
    share NaN-padded arrays: ``forces`` is (n, max m_i) with member i's m_i = ``sizes[i]``
    components first (``result.forces_of(i)`` without the padding), ``joint_torques`` and
    ``actuator_forces`` likewise (None when no member has a Jacobian / actuation).
    ``solve_time`` shares the compiled batch's wall time equally among the members (plus a
    member's own fallback solve).  ``result.solution(i)`` builds member i's Solution (its
    certificate on first access: from the primal answer, or a Farkas ray when infeasible;
    members solved by another method, or by the fallback, keep that method's own Solution).
    """
    from ..solvers import methods

    try:
        items = None if isinstance(grasps_or_problems, Grasp) else list(grasps_or_problems)
    except TypeError:
        items = None
    if not items:
        raise InputError("grasps_or_problems must be a non-empty sequence of Grasp/ForceProblem")
    for i, it in enumerate(items):
        if not isinstance(it, Grasp | ForceProblem):
            raise InputError(
                f"member {i} must be a graspforce.Grasp or ForceProblem, got {type(it).__name__}"
            )
    if method not in methods():
        raise InputError(f"unknown method {method!r}; available: {', '.join(methods())}")
    n = len(items)
    gs = _wrenches(wrenches, n)
    out = _Answers(n)
    start = time.perf_counter()
    kernel = None
    if method == "realtime":
        for i, it in enumerate(items):
            if isinstance(it, ForceProblem):
                check_problem(i, it)
        if COMPILED.ready():
            _fast_path(items, gs, max_iter, out)
        else:  # the kernel compiles in the background: socp, the same optimum, answers now
            kernel = COMPILED.note() + "; socp answered every member (the same optimum)"
            out.one_by_one(items, range(n), gs, "socp", redo=True)
            for sol in out.solved.values():
                sol.info["kernel"] = kernel
    else:
        out.one_by_one(items, range(n), gs, method, redo=False)
    return out.result(items, gs, method, time.perf_counter() - start, kernel)


class _Answers:
    """The per-member answers being filled in (status "" = not answered yet).

    The compiled blocks leave their forces in flat arrays (``blocks``: first member, member
    starts in the flat array, the array); members solved one by one keep their Solution
    (``solved``), which their rows and :meth:`BatchResult.solution` then take from.
    """

    def __init__(self, n: int):
        self.status = np.full(n, "", dtype=object)
        self.objective = np.full(n, np.nan)
        self.iterations = np.zeros(n, dtype=np.int64)
        self.fallback = np.zeros(n, dtype=bool)
        self.sizes = np.zeros(n, dtype=np.int64)
        self.own_time = np.zeros(n)  # a one-by-one solve's own time [s]
        self.blocks: list[tuple[int, np.ndarray, np.ndarray]] = []
        self.solved: dict[int, Solution] = {}

    def one_by_one(self, items, indices, gs, method: str, redo: bool) -> None:
        """Solve the listed members with ``method`` (redo: the realtime fast path failed)."""
        from ..solvers import get_solver

        for i in indices:
            p = items[i] if isinstance(items[i], ForceProblem) else ForceProblem(items[i])
            sol = get_solver(p, method).solve(gs[i])
            if redo:  # answered for realtime, as RealtimeSolver's fallback reports it
                sol.method = "realtime"
                sol.info["fallback"] = True
            self.fallback[i] = redo or bool(sol.info.get("fallback", False))
            self.status[i] = sol.status
            self.objective[i] = sol.objective if sol.found else np.nan
            self.iterations[i] = sol.iterations
            self.sizes[i] = p.n_vars
            self.own_time[i] = sol.solve_time
            self.solved[i] = sol

    def padded_forces(self) -> np.ndarray:
        """(n, max m_i) forces, NaN after each member's m_i and where it has no answer."""
        n = self.sizes.shape[0]
        forces = np.full((n, int(self.sizes.max(initial=0))), np.nan)
        for lo, vstart, lams in self.blocks:
            sizes = np.diff(vstart)
            rows = lo + np.repeat(np.arange(sizes.shape[0]), sizes)
            cols = np.arange(lams.shape[0]) - np.repeat(vstart[:-1], sizes)
            forces[rows, cols] = lams
        for i, sol in self.solved.items():
            forces[i] = np.nan
            if sol.found:
                forces[i, : sol.lam.shape[0]] = sol.lam
        return forces

    def result(
        self, items, gs, method: str, elapsed: float, kernel: str | None = None
    ) -> BatchResult:
        """The BatchResult of the filled-in answers (``elapsed`` [s]: the whole call;
        ``kernel``: why socp answered every member, None when the kernel ran)."""
        n = len(items)
        forces = self.padded_forces()
        jac = [i for i, it in enumerate(items)
               if isinstance(it, ForceProblem) and it.jacobian is not None]  # fmt: skip
        torques = actuators = None
        if jac:
            tau: list[np.ndarray | None] = [None] * n
            u: list[np.ndarray | None] = [None] * n
            for i in jac:
                p = items[i]
                tau[i] = p.jacobian.T @ forces[i, : self.sizes[i]]
                if p.actuation is not None:
                    u[i] = p.actuation.actuator_forces(tau[i])
            torques, actuators = padded_rows(tau, n), padded_rows(u, n)
        own = self.own_time.sum()
        shared = max(elapsed - own, 0.0) / n if method == "realtime" else 0.0
        kind = "quadratic"
        if method != "realtime":
            kind = self.solved[0].objective_kind
        member = partial(_member_solution, items, gs, forces, self, shared)
        return BatchResult(
            self.status.astype(str), self.objective, forces, self.sizes, torques, actuators,
            self.own_time + shared, self.iterations, self.fallback, gs, method=method,
            objective_kind=kind, kernel=kernel, _make_solution=member,
        )  # fmt: skip


def _member_solution(items, gs, forces, answers: _Answers, shared: float, i: int) -> Solution:
    """Member i of a :func:`solve_many` result as a Solution (ForceProblem built here for a
    Grasp member)."""
    if i in answers.solved:
        return answers.solved[i]
    item = items[i]
    p = item if isinstance(item, ForceProblem) else ForceProblem(item)
    return primal_solution(
        p, gs[i].copy(), forces[i, : answers.sizes[i]].copy(), str(answers.status[i]),
        objective=float(answers.objective[i]), solve_time=shared,
        iterations=int(answers.iterations[i]), info={"fallback": False, "batch": True},
    )  # fmt: skip


def _start_chunks(n: int, args: tuple, workers: int) -> list[Future]:
    """solve_chunk over chunks of n members on the thread pool (futures to wait for).

    solve_chunk releases the GIL, so the pool keeps every core busy while the calling thread
    packs the next block; chunks of about n / (4 threads) members are handed out as threads
    become free, which balances members of different cost (and cores shared with other
    work) better than a static split.  Small batches, or one thread, run right here.
    """
    if workers == 1 or n < 2 * _MIN_CHUNK:
        solve_chunk(0, n, *args)
        return []
    size = max(_MIN_CHUNK, -(-n // (4 * workers)))
    pool = _pool(workers)
    return [pool.submit(solve_chunk, lo, min(lo + size, n), *args) for lo in range(0, n, size)]


def _pool(workers: int) -> ThreadPoolExecutor:
    """The module's thread pool, made again for another thread count or after a fork (a
    forked child inherits the pool object but not its threads)."""
    global _POOL
    key = (workers, os.getpid())
    if _POOL is None or _POOL[0] != key:
        _POOL = (key, ThreadPoolExecutor(workers, thread_name_prefix="graspforce-batch"))
    return _POOL[1]


def _fast_path(items, gs, max_iter, out: _Answers) -> None:
    """The compiled set-up and solve of every member; socp for those it leaves open.

    Blocks of _BLOCK members: block b + 1 is packed (Python) while block b solves (compiled,
    on the pool), and the socp fallbacks of a finished block run while later blocks solve.
    """
    n = len(items)
    codes = np.zeros(n, dtype=np.int64)
    its = np.zeros(n, dtype=np.int64)
    objs = np.full(n, np.nan)
    tols, workers, blocks = kernel_tolerances(), numba.get_num_threads(), []
    with compile_notice():  # one line on stderr if numba is compiling (first use)
        for lo in range(0, n, _BLOCK):
            hi = min(lo + _BLOCK, n)
            pk = pack(items[lo:hi])
            lams = np.full(pk.vstart[-1], np.nan)
            res = (lams, codes[lo:hi], its[lo:hi], objs[lo:hi])
            args = (pk.mi, pk.mf, pk.cd, pk.kind, pk.gflat, pk.jflat, pk.tlim, pk.rflat, pk.rb,
                    pk.tab, gs[lo:hi], tols, int(max_iter), pk.sizes, *res)  # fmt: skip
            blocks.append((lo, hi, pk.vstart, lams, _start_chunks(hi - lo, args, workers)))
        for lo, hi, vstart, lams, futures in blocks:
            for f in futures:
                f.result()
            out.blocks.append((lo, np.asarray(vstart, dtype=np.int64), lams))
            out.sizes[lo:hi] = np.diff(vstart)
            c = codes[lo:hi]
            final = np.isin(c, FINAL_CODES)  # the rest (SETUP_FAILED, undecided, ...): socp
            out.status[lo:hi][final] = _STATUS[c[final]]
            out.iterations[lo:hi] = its[lo:hi]
            ok = c == K.OPTIMAL
            out.objective[lo:hi][ok] = objs[lo:hi][ok]
            out.one_by_one(items, (lo + np.nonzero(~final)[0]).tolist(), gs, "socp", redo=True)
