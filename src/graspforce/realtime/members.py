"""RealtimeSolver.solve_batch's compiled loop: the loads in order, each member's duals kept.

Like :func:`graspforce.realtime.kernel.solve_many` (each load warm-started from the previous
answer), but after every load it copies what that member's certificate needs out of the
kernel's scratch before the next load overwrites it: the multipliers w (rank + q,) of an
optimal answer, or the exact Farkas ray of an infeasible one
(:func:`graspforce.realtime.certificate.pick_ray`).  No heap allocation inside the loop.
"""

from __future__ import annotations

from numba import njit

from . import kernel as K
from .certificate import pick_ray

__all__ = ["solve_members"]


@njit(cache=True, _nrt=False)
def solve_members(gs, cf, ci, wf, wi, lams, maxit, codes, iters, duals, has_ray, w, ray_data,
                  info):  # fmt: skip
    """Solve gs (n, 6) in order into lams (n, m); codes, iters (n,); duals (n, rank + q): w of
    optimal members, the ray of infeasible ones with has_ray[t] = 1 (0: no stored ray, e.g. a
    load outside range(G)).  ``w`` is the kernel's multiplier section (a view of wf) and
    ray_data = (S, bconst, certs, has_cert) as in :func:`pick_ray`."""
    S, bconst, certs, has_cert = ray_data
    nrow = w.size
    for t in range(gs.shape[0]):
        code = K.solve_one(gs[t], cf, ci, wf, wi, lams[t], maxit, info)
        codes[t] = code
        iters[t] = int(info[0])
        has_ray[t] = 0
        if code == K.OPTIMAL:
            for i in range(nrow):
                duals[t, i] = w[i]
        elif code == K.INFEASIBLE:
            has_ray[t] = pick_ray(gs[t], S, bconst, certs, has_cert[0], duals[t])
    return 0
