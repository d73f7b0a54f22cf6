"""``method="socp"``: the exact convex problem, solved by Clarabel's interior-point method.

    minimise  ||W lambda||^2  s.t.  G lambda = -g,  lambda_i in K_i,  torque and normal rows

Friction rows per contact (Clarabel second-order cone, s = b - A x; from
:meth:`graspforce.core.conic_form.ConicForm.friction_soc`):

    HF:  (mu l_n, l_t, l_o)              in SOC(3)
    SF:  (l_n, l_t/mu, l_o/mu, l_m/mu_t) in SOC(4)      (the elliptic cone)

The matrices are built once; a new load only rewrites b (see :mod:`.conic`).  The answer is
moved onto the equilibrium plane exactly, lambda <- lambda - G^+ (G lambda + g) (a correction
of the order of the solver's tolerance), and certified (:class:`graspforce.Certificate`).
"""

from __future__ import annotations

from .conic import ClarabelMethod
from .registry import register

__all__ = ["SocpSolver"]


@register("socp")
class SocpSolver(ClarabelMethod):
    """Exact SOCP with Clarabel; options are Clarabel settings (e.g. ``max_iter=50``)."""

    # the exact SOC rows are ClarabelMethod's default friction rows
