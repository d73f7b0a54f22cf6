"""One result type for every batch of answers: :meth:`RealtimeSolver.solve_batch`,
:func:`graspforce.track` and :func:`graspforce.solve_many` all return a :class:`BatchResult`.

Arrays first: every per-member quantity is one numpy array with the member index first, so a
batch of 10^5 answers costs a few arrays, not 10^5 objects.  A member's :class:`Solution`
(with its certificate, built on first access) is made on request by
:meth:`BatchResult.solution` / :meth:`BatchResult.solutions`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..core.problem import ForceProblem
from ..core.solution import Certificate, Solution
from ..core.status import Status
from ..solvers.farkas import FarkasRay
from .certificate import LazySolution

__all__ = ["BatchResult", "actuator_rows", "padded_rows", "primal_solution"]


@dataclass(frozen=True, eq=False)
class BatchResult:
    """The answers of n solves, in input order, as arrays.

    Members of different sizes (:func:`graspforce.solve_many` over grasps with different
    contact counts, joint counts or actuations) share one NaN-padded array per quantity:
    row i of ``forces`` holds member i's m_i = ``sizes[i]`` stacked forces and NaN after
    them (:meth:`forces_of` gives the unpadded row); ``joint_torques`` and
    ``actuator_forces`` are padded the same way (NaN after a member's own k_i joints / p_i
    actuators, a whole NaN row for a member without a Jacobian / actuation).  For one
    problem (``solve_batch``, ``track``) no row is padded.

    Attributes
    ----------
    status : (n,) numpy str array of :class:`~graspforce.Status` values
        ("optimal", "infeasible", ...); ``status == gf.Status.OPTIMAL`` compares per member.
    objective : (n,) float
        The objective of each answer (NaN without one), of kind ``objective_kind``:
        ||lambda||^2 [N^2] for "quadratic", the sum of normal forces [N] for "sum"
        (see :attr:`graspforce.Solution.objective`).
    forces : (n, m) float
        Stacked contact forces lambda in contact frames [N, N m]; a NaN row where the
        member has no answer (padded, see above).
    sizes : (n,) int
        m_i, the number of force components of member i.
    joint_torques : (n, k) float or None
        tau = J^T lambda [N m]; None when no member has a Jacobian.
    actuator_forces : (n, p) float or None
        u = Q_u (J^T lambda - tau_0) in each actuator's unit; None when no member has an
        actuation (:meth:`graspforce.Actuation.actuator_forces`).
    solve_time : (n,) float
        Seconds per member.  Where members are solved together (``solve_batch``,
        ``solve_many``) the batch's compiled time shared equally, plus the member's own
        ``socp`` fallback solve; in ``track`` each step's measured latency.
    iterations : (n,) int
        Newton (or interior-point) iterations of each member's solve.
    fallback : (n,) bool
        True where the compiled fast path failed and ``socp`` answered.
    wrenches : (n, 6) float
        The loads g = (force, moment) [N, N m], one row per member.
    method : str
        The method that answered ("realtime" or the method passed to ``solve_many``).
    objective_kind : str
        "quadratic" or "sum": what ``objective`` measures.
    latency : (n,) float or None
        ``track`` only: the wall-clock time of each step, load in to forces out [s],
        measured one by one (the numbers in ``solve_time``); None elsewhere.
    smoothness : float or None
        ``track`` only: the smoothing weight s of the run; None elsewhere.
    kernel : str or None
        None when the compiled kernel ran; else why ``socp`` answered every member (first use
        after an install: the kernel was compiling in the background, :mod:`graspforce.compiling`).

    Every array is read-only: the :class:`Solution` objects made from them stay consistent.
    """

    status: np.ndarray
    objective: np.ndarray
    forces: np.ndarray
    sizes: np.ndarray
    joint_torques: np.ndarray | None
    actuator_forces: np.ndarray | None
    solve_time: np.ndarray
    iterations: np.ndarray
    fallback: np.ndarray
    wrenches: np.ndarray
    method: str = "realtime"
    objective_kind: str = "quadratic"
    latency: np.ndarray | None = None
    smoothness: float | None = None
    kernel: str | None = None
    #: i -> member i's Solution (each producer knows how to build its members' certificates)
    _make_solution: Callable[[int], Solution] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # the loads may be the caller's own array: keep a copy, not their array made read-only
        object.__setattr__(self, "wrenches", np.array(self.wrenches, dtype=float))
        for name in ("status", "objective", "forces", "sizes", "joint_torques",
                     "actuator_forces", "solve_time", "iterations", "fallback", "wrenches",
                     "latency"):  # fmt: skip
            arr = getattr(self, name)
            if arr is not None:
                arr.setflags(write=False)

    def __len__(self) -> int:
        return int(self.status.shape[0])

    @property
    def found(self) -> np.ndarray:
        """(n,) True where the member is optimal (``Solution.found`` per member)."""
        return self.status == Status.OPTIMAL

    def forces_of(self, i: int) -> np.ndarray:
        """Member i's stacked forces (m_i,) [N, N m] without the padding (a read-only view)."""
        return self.forces[i, : self.sizes[i]]

    def solution(self, i: int) -> Solution:
        """Member i's :class:`Solution`; its ``certificate`` is built on first access."""
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"member {i} out of range for a batch of {n}")
        if self._make_solution is None:  # pragma: no cover - every producer passes one
            raise RuntimeError("this BatchResult was built without its members' solutions")
        return self._make_solution(int(i) % n)

    def solutions(self) -> list[Solution]:
        """Every member's :class:`Solution`, in input order."""
        return [self.solution(i) for i in range(len(self))]


def padded_rows(rows: Sequence[np.ndarray | None], n: int) -> np.ndarray | None:
    """Stack per-member vectors (None: the member has none) into one NaN-padded (n, width)
    array; None when no member has one."""
    width = max((r.shape[0] for r in rows if r is not None), default=None)
    if width is None:
        return None
    out = np.full((n, width), np.nan)
    for i, r in enumerate(rows):
        if r is not None:
            out[i, : r.shape[0]] = r
    return out


def actuator_rows(actuation, torques: np.ndarray | None) -> np.ndarray | None:
    """(n, p) actuator forces u of joint torques (n, k) [N m] under one
    :class:`~graspforce.Actuation` (None without an actuation or torques)."""
    if actuation is None or torques is None:
        return None
    out = np.empty((torques.shape[0], actuation.n_actuators))
    for i, tau in enumerate(torques):
        out[i] = actuation.actuator_forces(tau)
    return out


def primal_solution(
    problem: ForceProblem,
    wrench: np.ndarray,
    lam: np.ndarray,
    status: str,
    *,
    objective: float,
    solve_time: float,
    iterations: int,
    info: dict,
    certify: bool = True,
) -> Solution:
    """A member's Solution from its arrays alone (no kernel multipliers kept).

    Its ``certificate`` is built on first access: an optimal member's from the primal answer
    (:meth:`Certificate.from_primal`), an infeasible member's Farkas ray from the conic
    form's feasibility problem (:class:`graspforce.solvers.farkas.FarkasRay`; None if that
    problem cannot decide the load).  ``certify=False``: no certificate (answers that are not
    the optimum of ``problem``, e.g. smoothed ``track`` steps).
    """
    sol = LazySolution(problem, wrench, lam, status, "realtime", objective=objective,
                       solve_time=solve_time, iterations=iterations, info=info)  # fmt: skip
    if certify and sol.found:
        sol.__dict__["_make_certificate"] = partial(Certificate.from_primal, problem, wrench, lam)
    elif certify and sol.status == Status.INFEASIBLE:
        sol.__dict__["_make_certificate"] = partial(_farkas_certificate, problem, wrench)
    return sol


def _farkas_certificate(problem: ForceProblem, g: np.ndarray) -> Certificate | None:
    """The infeasibility certificate of an infeasible member (None when undecided)."""
    return FarkasRay(problem)(g)[1]
