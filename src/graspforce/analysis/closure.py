"""Force closure: can the contacts squeeze the object with every contact strictly inside
its cone?

A grasp is force closure when rank(G) = 6 and some internal force (G lambda = 0) lies in the
interior of every friction cone (Murray, Li & Sastry 1994, Prop. 5.2).  The margin computed
here is

    max  s   s.t.  G lambda = 0,  sum_i l_n,i = n_c,  D_i lambda_i - s e_1 in SOC  for all i

(D the cone scaling of :mod:`graspforce.core.conic_form`, so the SOC's first entry is mu l_n - s
for a hard and l_n - s for a soft contact: the cone margins of
:func:`graspforce.core.contact.cone_margin` in [N] per unit mean normal force), solved as an SOCP
with Clarabel on the conic form's equilibrium and friction rows.  s > 0 with rank 6 means
force closure.  (It lives in the analysis layer because it solves a conic program; the core
``Grasp`` knows nothing of solvers.)
"""

from __future__ import annotations

from dataclasses import dataclass

import clarabel
import numpy as np
from scipy import sparse

from ..core.conic_form import ConicForm, map_status, settings, solve_clarabel
from ..core.grasp import Grasp
from ..core.problem import ForceProblem

__all__ = ["Diagnostics", "diagnostics", "force_closure_margin"]


def force_closure_margin(grasp: Grasp) -> float:
    """The largest uniform cone margin of a unit internal force (see module docstring)."""
    if not isinstance(grasp, Grasp):
        from ..errors import InputError

        raise InputError(f"grasp must be a graspforce.Grasp, got {type(grasp).__name__}")
    form = ConicForm(ForceProblem(grasp))
    m, nc = form.m, grasp.n_contacts
    F, soc = form.friction_soc()  # -D lambda + s_cone = 0
    s_col = np.zeros((m, 1))
    s_col[form.offsets[:-1], 0] = 1.0  # ... + s on each contact's first cone row
    total = sparse.csr_matrix((np.ones(nc), (np.zeros(nc), form.offsets[:-1])), shape=(1, m))
    cap = sparse.csr_matrix(([1.0], ([0], [m])), shape=(1, m + 1))
    A = sparse.vstack(
        [
            sparse.hstack([form.equilibrium, sparse.csr_matrix((6, 1))]),  # G lambda = 0
            sparse.hstack([total, sparse.csr_matrix((1, 1))]),  # sum l_n = n_c
            cap,  # s <= 10 n_c: bounded even if margins could grow (they cannot beyond mu l_n)
            sparse.hstack([F, sparse.csr_matrix(s_col)]),
        ],
        format="csc",
    )
    b = np.concatenate([np.zeros(6), [float(nc)], [10.0 * nc], np.zeros(m)])
    cones = [clarabel.ZeroConeT(7), clarabel.NonnegativeConeT(1), *soc]
    q = np.zeros(m + 1)
    q[m] = -1.0  # maximise s
    P = sparse.csc_matrix((m + 1, m + 1))
    result = solve_clarabel(clarabel.DefaultSolver(P, q, A, b, cones, settings()))
    if map_status(result.status) != "optimal":
        return float("-inf")
    return float(result.x[m])


@dataclass(frozen=True)
class Diagnostics:
    """Rank, internal forces and force closure of a grasp (:func:`diagnostics`).

    Attributes
    ----------
    n_contacts : int
        Number of contacts n_c.
    rank : int
        rank(G) (6 when the contacts can resist every load direction).
    internal_dimension : int
        dim null(G) = m - rank(G), the number of independent internal (squeezing) forces.
    force_closure : bool
        rank 6 and ``closure_margin`` > 1e-9: some internal force lies strictly inside
        every cone.
    closure_margin : float
        :func:`force_closure_margin` [N per unit mean normal force] (-inf when none).
    """

    n_contacts: int
    rank: int
    internal_dimension: int
    force_closure: bool
    closure_margin: float


def diagnostics(grasp: Grasp) -> Diagnostics:
    """Rank, null-space dimension and force closure of a grasp (:class:`Diagnostics`)."""
    margin = force_closure_margin(grasp)
    return Diagnostics(
        n_contacts=grasp.n_contacts,
        rank=int(grasp.rank),
        internal_dimension=int(grasp.grasp_matrix().shape[1] - grasp.rank),
        force_closure=bool(grasp.rank == 6 and margin > 1e-9),
        closure_margin=float(margin),
    )
