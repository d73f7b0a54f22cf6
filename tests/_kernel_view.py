"""A read-only view of one RealtimeSolver's kernel buffers by section, for white-box tests of
the kernel's invariants (what the compiled code keeps in its buffers between solves).

The one place tests read RealtimeSolver's private state (``_ci``, ``_cf``, ``_wf``, ``_wi``):
a test that needs what the kernel did on a load (iterations, line-search trials, speculative
polishes) reads the public ``RealtimeSolver.last_stats`` instead; a test that comes here
checks the buffers themselves (the warm-start table, the speculative gate's kmax, the row
masks, the saved state) and says so.  A change of the kernel's layout breaks only this file."""

from __future__ import annotations

import numpy as np

from graspforce.realtime import RealtimeSolver
from graspforce.realtime import kernel as K
from graspforce.realtime import solver as S


class KernelView:
    """The arrays of one RealtimeSolver's kernel buffers, by section."""

    def __init__(self, rt: RealtimeSolver) -> None:
        ci = rt._ci
        nc, m, r, q, k = (int(v) for v in ci[:5])
        self.nc, self.m, self.r, self.nrow = nc, m, r, r + q
        cfs, wfs, wis = K.layout(nc, m, r, q, k)
        self._bc, self._bw, self._bi = K.bounds(cfs), K.bounds(wfs), K.bounds(wis)
        self._rt = rt
        self.A = self.cf(K.CF.A).reshape(self.nrow, m).copy()
        self.bconst = self.cf(K.CF.BCONST).copy()
        self.S = self.cf(K.CF.S).reshape(r, 6).copy()
        self.mu, self.d3, self.f = (self.cf(s).copy() for s in (K.CF.MU, K.CF.D3, K.CF.FMIN))
        self.kinds = ci[K._H : K._H + nc].copy()
        self.offs = ci[K._H + nc : K._H + 2 * nc].copy()
        self.tol = S.NEWTON_TOL

    def cf(self, sec):
        return self._rt._cf[self._bc[sec] : self._bc[sec + 1]]

    def wf(self, sec):
        return self._rt._wf[self._bw[sec] : self._bw[sec + 1]]

    def wi(self, sec):
        return self._rt._wi[self._bi[sec] : self._bi[sec + 1]]

    def b(self, g: np.ndarray) -> np.ndarray:
        b = self.bconst.copy()
        b[: self.r] = self.S @ g
        return b

    def size(self, c: int) -> int:
        return 3 if self.kinds[c] == 0 else 4
