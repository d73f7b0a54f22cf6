"""The statuses of an answer and the compiled kernel's status codes: one owner for both.

:class:`Status` is a ``str`` enum, so ``sol.status == "optimal"`` holds, ``str()``, f-strings
and ``json.dumps`` give the plain value ("optimal"), and a status read back from JSON is the
same key in every dict.  The real-time kernel (:mod:`graspforce.realtime.kernel`) returns the
integer :class:`KernelCode`; :data:`KERNEL_STATUS` is the one map from those codes to statuses.
"""

from __future__ import annotations

from enum import IntEnum, StrEnum

__all__ = [
    "FINAL_CODES",
    "KERNEL_STATUS",
    "SOLUTION_STATUSES",
    "STATUS_CODE",
    "KernelCode",
    "Status",
]


class Status(StrEnum):
    """What a solve found.

    OPTIMAL: forces that meet every constraint (and, with a certificate, proved optimal).
    INFEASIBLE: no contact forces balance the load (with a Farkas ray when certified).
    MAX_ITERATIONS: the method stopped at its iteration or time limit without an answer.
    NUMERICAL_ERROR: the method failed, or its answer failed the exact-constraint check.
    UNBOUNDED: a capacity maximiser with no finite optimum (:mod:`graspforce.analysis.capacity`
    only; never the status of a :class:`~graspforce.Solution`).
    """

    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"
    MAX_ITERATIONS = "max_iterations"
    NUMERICAL_ERROR = "numerical_error"
    UNBOUNDED = "unbounded"


#: the statuses a :class:`~graspforce.Solution` may carry
SOLUTION_STATUSES = (
    Status.OPTIMAL,
    Status.INFEASIBLE,
    Status.MAX_ITERATIONS,
    Status.NUMERICAL_ERROR,
)


class KernelCode(IntEnum):
    """The integer status the compiled real-time kernel returns per load.

    OUTSIDE_RANGE: the load has a component outside range(G).  BAD_INPUT: a non-finite load.
    UNDECIDED: the Farkas bound says every feasible force is huge, but no exact infeasibility
    certificate was found.
    """

    OPTIMAL = 0
    INFEASIBLE = 1
    OUTSIDE_RANGE = 2
    NO_CONVERGENCE = 3
    CHECK_FAILED = 4
    BAD_INPUT = 5
    UNDECIDED = 6


#: kernel code -> status of the answer (BAD_INPUT has none: it is an input error)
KERNEL_STATUS = {
    KernelCode.OPTIMAL: Status.OPTIMAL,
    KernelCode.INFEASIBLE: Status.INFEASIBLE,
    KernelCode.OUTSIDE_RANGE: Status.INFEASIBLE,
    KernelCode.NO_CONVERGENCE: Status.MAX_ITERATIONS,
    KernelCode.CHECK_FAILED: Status.NUMERICAL_ERROR,
    KernelCode.UNDECIDED: Status.NUMERICAL_ERROR,
}

#: the codes whose status is final (the others go to the exact ``socp`` fallback when enabled)
FINAL_CODES = (KernelCode.OPTIMAL, KernelCode.INFEASIBLE, KernelCode.OUTSIDE_RANGE)

#: status -> the kernel code that stands for it (what a fallback answer reports as its code)
STATUS_CODE = {
    Status.OPTIMAL: KernelCode.OPTIMAL,
    Status.INFEASIBLE: KernelCode.INFEASIBLE,
    Status.MAX_ITERATIONS: KernelCode.NO_CONVERGENCE,
    Status.NUMERICAL_ERROR: KernelCode.CHECK_FAILED,
}
