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
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from itertools import pairwise

import numba
import numpy as np

from ..compiling import Target
from ..core.checks import check_matrix, check_vector
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..core.solution import Certificate, Solution
from ..core.status import FINAL_CODES, KERNEL_STATUS, KernelCode, Status
from ..errors import DimensionError, InputError
from ..solvers.farkas import FarkasRay
from . import kernel as K
from .batch_pack import check_problem, pack
from .batch_setup import solve_chunk
from .certificate import LazySolution
from .notice import compile_notice
from .solver import kernel_tolerances

__all__ = ["BatchResult", "solve_many"]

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


@dataclass
class BatchResult:
    """Answers of :func:`solve_many`, one entry per grasp (in input order).

    status : (n,) status strings as in :class:`Solution`; objective : (n,) ||lambda||^2
    [N^2] (NaN without an answer); forces : list of (m_i,) stacked contact forces in contact
    frames [N, N m] (NaN without an answer); iterations : (n,) Newton iterations;
    fallback : (n,) True where the member was solved again by ``socp``.
    kernel : None when the compiled kernel ran; else why ``socp`` answered every member
        (the kernel was compiling in the background).
    """

    status: np.ndarray
    objective: np.ndarray
    forces: list[np.ndarray]
    iterations: np.ndarray
    fallback: np.ndarray
    problems: list = field(repr=False)
    wrenches: np.ndarray = field(repr=False)
    kernel: str | None = None

    @property
    def found(self) -> np.ndarray:
        return self.status == Status.OPTIMAL

    def solutions(self) -> list[Solution]:
        """One :class:`Solution` per member (ForceProblems built here for Grasp members).

        Every member's ``certificate`` is built on first access: an optimal member's from the
        primal answer (:meth:`Certificate.from_primal`: the batch keeps no kernel
        multipliers), an infeasible member's Farkas ray from the conic form's feasibility
        problem (:class:`graspforce.solvers.farkas.FarkasRay`: the batch keeps no kernel
        rays either; None if that problem cannot decide the load).
        """
        out = []
        for i, item in enumerate(self.problems):
            p = item if isinstance(item, ForceProblem) else ForceProblem(item)
            g, lam = self.wrenches[i].copy(), self.forces[i].copy()
            sol = LazySolution(
                p,
                g,
                lam,
                str(self.status[i]),
                "realtime",
                objective=float(self.objective[i]),
                iterations=int(self.iterations[i]),
                info={"fallback": bool(self.fallback[i]), "batch": True},
            )
            if self.kernel is not None:
                sol.info["kernel"] = self.kernel
            if sol.found:
                sol.__dict__["_make_certificate"] = partial(Certificate.from_primal, p, g, lam)
            elif sol.status == Status.INFEASIBLE:
                sol.__dict__["_make_certificate"] = partial(_farkas_certificate, p, g)
            out.append(sol)
        return out


def _farkas_certificate(problem: ForceProblem, g: np.ndarray) -> Certificate | None:
    """The infeasibility certificate of an infeasible member (None when undecided)."""
    return FarkasRay(problem)(g)[1]


def _wrenches(wrenches: object, n: int) -> np.ndarray:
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
    grasps_or_problems: object, wrenches: object, method: str = "realtime", max_iter: int = MAX_ITER
) -> BatchResult:
    """Solve one load per grasp (``wrenches`` (n, 6)) or one load for all (``(6,)``).

    ``grasps_or_problems``: a sequence of :class:`Grasp` and/or :class:`ForceProblem`
    (``max_normal`` limits and soft contacts with torsion_weight 0 are refused, as by
    :class:`RealtimeSolver`).  ``method="realtime"`` (the default): compiled set-up and
    dual Newton solve of every member, parallel over the cores, ``socp`` again where the
    fast path fails (``fallback``); any other method name solves each member with it.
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
    else:
        out.one_by_one(items, range(n), gs, method, redo=False)
    return BatchResult(
        out.status.astype(str), out.objective, out.forces, out.iterations, out.fallback, items, gs,
        kernel,
    )  # fmt: skip


class _Answers:
    """The per-member answers being filled in (status "" = not answered yet)."""

    def __init__(self, n: int):
        self.status = np.full(n, "", dtype=object)
        self.objective = np.full(n, np.nan)
        self.iterations = np.zeros(n, dtype=np.int64)
        self.fallback = np.zeros(n, dtype=bool)
        self.forces: list[np.ndarray] = [None] * n  # type: ignore[list-item]

    def one_by_one(self, items, indices, gs, method: str, redo: bool) -> None:
        """Solve the listed members with ``method`` (redo: the realtime fast path failed)."""
        from ..solvers import get_solver

        for i in indices:
            p = items[i] if isinstance(items[i], ForceProblem) else ForceProblem(items[i])
            sol = get_solver(p, method).solve(gs[i])
            self.fallback[i] = redo or bool(sol.info.get("fallback", False))
            self.status[i] = sol.status
            self.objective[i] = sol.objective if sol.found else np.nan
            self.iterations[i] = sol.iterations
            self.forces[i] = sol.lam.copy() if sol.found else np.full(p.n_vars, np.nan)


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
            args = (pk.mi, pk.mf, pk.cd, pk.kind, pk.gflat, pk.jflat, pk.tlim, pk.tab, gs[lo:hi],
                    tols, int(max_iter), pk.sizes, *res)  # fmt: skip
            blocks.append((lo, hi, pk.vstart.tolist(), lams, _start_chunks(hi - lo, args, workers)))
        for lo, hi, vstart, lams, futures in blocks:
            for f in futures:
                f.result()
            out.forces[lo:hi] = [lams[a:b] for a, b in pairwise(vstart)]  # views of one array
            c = codes[lo:hi]
            final = np.isin(c, FINAL_CODES)  # the rest (SETUP_FAILED, undecided, ...): socp
            out.status[lo:hi][final] = _STATUS[c[final]]
            out.iterations[lo:hi] = its[lo:hi]
            ok = c == K.OPTIMAL
            out.objective[lo:hi][ok] = objs[lo:hi][ok]
            out.one_by_one(items, (lo + np.nonzero(~final)[0]).tolist(), gs, "socp", redo=True)
