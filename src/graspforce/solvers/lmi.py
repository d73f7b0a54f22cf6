"""``method="lmi"``: the paper's eq. 19, friction as linear matrix inequalities P(lambda) >= 0.

    minimise  ||W lambda||^2  s.t.  G lambda = -g,  P_i(lambda_i) PSD for every contact,
                                    torque and f_min rows

with the blocks of eqs. 13-16 (:func:`graspforce.core.contact.lmi_block`):

    HF (3x3):  [[mu l_n, 0, l_t], [0, mu l_n, l_o], [l_t, l_o, mu l_n]]
    SF (4x4):  l_n I_4 + [e_4 v^T + v e_4^T],  v = (l_t/mu, l_o/mu, l_m/mu_t, 0)

P_i >= 0 exactly when lambda_i is in its exact cone (its smallest eigenvalue is the cone
margin mu l_n - ||(l_t, l_o)|| resp. l_n - ||v||), so this is the same problem as ``socp``
posed as a semidefinite program.  The paper solves it with fmincon; here it is solved by
Clarabel's interior-point method on its PSD triangle cone, so the optimum is the global one.

Clarabel's ``PSDTriangleConeT(n)`` takes the upper triangle of the symmetric n x n slack
matrix, column by column ((0,0), (0,1), (1,1), (0,2), ...), with off-diagonal entries scaled
by sqrt(2) so that the vector inner product equals the trace inner product.  Each block's
rows are s = b - A lambda with b = 0 and A = -svec(P_i(e_j)) per force component e_j,
built from :func:`lmi_block` (linear in lambda).  Structural zeros (the (0,1) entry of the
HF block, ...) stay as zero rows.  The matrices are built once per problem; a new load only
rewrites b[:6] = -g, as for ``socp`` (:mod:`graspforce.solvers.conic`); Clarabel's chordal
decomposition is switched off because it forbids data updates (and the blocks are already
separate cones, so it has nothing to decompose).  The answer is moved
onto the equilibrium plane exactly (lambda <- lambda - G^+(G lambda + g)) and then checked
against the exact constraints by the base class.
"""

from __future__ import annotations

import math
from typing import Any

import clarabel
import numpy as np
from scipy import sparse

from ..core.conic_form import ConicForm
from ..core.contact import lmi_block
from ..core.problem import ForceProblem
from ..errors import InputError
from .conic import ClarabelMethod
from .registry import register

__all__ = ["LmiSolver", "lmi_rows", "svec"]

_SQRT2 = math.sqrt(2.0)


def svec(matrix: np.ndarray) -> np.ndarray:
    """Clarabel's vectorisation of a symmetric (n, n) matrix: upper triangle, column-major,
    off-diagonals times sqrt(2); length n (n + 1) / 2."""
    n = matrix.shape[0]
    out = []
    for j in range(n):
        for i in range(j + 1):
            out.append(matrix[i, j] * (1.0 if i == j else _SQRT2))
    return np.array(out)


def lmi_rows(problem: ForceProblem) -> tuple[sparse.csr_matrix, list[Any]]:
    """Rows A (with b = 0) and PSD triangle cones putting P_i(lambda_i) in the PSD cone."""
    p = problem
    blocks, cones = [], []
    for i, md in enumerate(p.models):
        size = int(p.sizes[i])
        mu = float(p.mu[i])
        torsion = float(p.torsion[i]) if md.soft else None
        coeff = np.column_stack(
            [svec(lmi_block(np.eye(size)[j], mu, torsion)) for j in range(size)]
        )
        blocks.append(-coeff)  # contact i's rows act on its own lambda_i only
        cones.append(clarabel.PSDTriangleConeT(size))
    return sparse.block_diag(blocks, format="csr"), cones


@register("lmi")
class LmiSolver(ClarabelMethod):
    """Eq. 19 as an SDP (Clarabel PSD cones); options are Clarabel settings (``max_iter``...).

    ``route="sdp"`` is the only route: the paper's literal one (fmincon with an eigenvalue
    constraint) is the ``nonlinear`` method's problem with a less smooth constraint, so it
    adds nothing but failure modes.
    """

    def __init__(self, problem: ForceProblem, route: str = "sdp", **options: Any) -> None:
        if route != "sdp":
            raise InputError(f"lmi route must be 'sdp' (a semidefinite program), got {route!r}")
        # chordal decomposition forbids data updates (and the blocks are separate cones)
        super().__init__(problem, **{"chordal_decomposition_enable": False, **options})
        self.options = {"route": route, **options}

    def _friction(self, form: ConicForm) -> tuple[sparse.csr_matrix, list[Any]]:
        return lmi_rows(form.problem)
