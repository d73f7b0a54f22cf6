"""The kernel's Hessian A_F dP A_F^T / 2 (realtime/kernel._hessian_arrays) against numpy.

Torque rows are sparse, and the kernel forms their entries on the contacts they touch only
(row masks, one bit per contact, up to 62 contacts; dense above): both paths, every case.
"""

from __future__ import annotations

import numpy as np
import pytest

from _kernel_view import KernelView
from graspforce.realtime.cones import BOUNDARY, INTERIOR, RELEASED
from graspforce.realtime.kernel import _hessian_arrays

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


def _problem(rng, nc, r, q, touch, soft_share=0.5):
    kinds = (rng.random(nc) < soft_share).astype(np.int64)
    sizes = np.where(kinds == 1, 4, 3)
    offs = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    m = int(sizes.sum())
    A = np.zeros((r + q, m))
    A[:r] = rng.normal(size=(r, m))
    for i in range(r, r + q):  # a torque row touches one to three contacts, or all of them
        dense = touch == "all" or (touch == "mixed" and rng.random() < 0.5)
        n = nc if dense else min(nc, int(rng.integers(1, 4)))
        for c in rng.choice(nc, size=n, replace=False):
            A[i, offs[c] : offs[c] + sizes[c]] = rng.normal(size=sizes[c])
    return A, kinds, offs, sizes, m


def _jacobians(rng, nc, sizes):
    Jb = np.zeros((nc, 4, 4))
    cases = rng.choice([BOUNDARY, INTERIOR, RELEASED], size=nc).astype(np.int64)
    for c in range(nc):
        s = sizes[c]
        M = rng.normal(size=(s, s))
        Jb[c, :s, :s] = M @ M.T / s  # symmetric PSD, as a projection's Jacobian
    return Jb, cases


def _reference(A, F, Jb, cases, offs, sizes):
    m = A.shape[1]
    dP = np.zeros((m, m))
    for c, (o, s) in enumerate(zip(offs, sizes)):
        if cases[c] == INTERIOR:
            dP[o : o + s, o : o + s] = np.eye(s)
        elif cases[c] == BOUNDARY:
            dP[o : o + s, o : o + s] = Jb[c, :s, :s]
    AF = A[F]
    return AF @ dP @ AF.T / 2


@pytest.mark.parametrize("touch", ["few", "all", "mixed"])
@pytest.mark.parametrize("nc", [1, 5, 15, 62, 63, 80])
@pytest.mark.parametrize("seed", range(3))
def test_hessian_matches_numpy(nc, seed, touch):
    """Torque rows touching a few contacts (a hand: sparse entries), all of them (random
    Jacobians: dense dots) or a mix of the two."""
    rng = np.random.default_rng(100 * nc + seed)
    r, q = int(rng.integers(1, 7)), int(rng.integers(0, 20))
    A, kinds, offs, sizes, m = _problem(rng, nc, r, q, touch)
    Jb, cases = _jacobians(rng, nc, sizes)
    torque = np.arange(r, r + q)
    F = np.concatenate([np.arange(r), rng.permutation(torque)[: rng.integers(0, q + 1)]])
    F = np.sort(F).astype(np.int64)
    nF = F.size
    H = np.full((r + q, r + q), np.nan)
    B = np.full((r + q, m), np.nan)  # stale entries must never be read
    mask = np.zeros(r + q + 1, dtype=np.int64)
    con = np.zeros((r + q, nc + 1), dtype=np.int64)
    for _ in range(2):  # the first call makes the row masks, the second reuses them
        H[:] = np.nan
        _hessian_arrays(A, m, nc, r, r + q, kinds, offs, F, nF, Jb, cases, H, B, mask, con)
        want = _reference(A, F, Jb, cases, offs, sizes)
        np.testing.assert_allclose(H[:nF, :nF], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_row_contacts_stay_in_their_sections():
    """The kernel's row masks (nrow + 1, the last a made-flag) and lists in a solver's wi: an
    equality row touches every contact, and writing the flag must not overrun into the lists."""
    import graspforce.scenarios as scenarios
    from graspforce.realtime import RealtimeSolver
    from graspforce.realtime import kernel as K

    p = scenarios.paper_grasp("cylinder", "soft").problem
    rt = RealtimeSolver(p)
    rt.solve(scenarios.loads("cylinder")[5])
    view = KernelView(rt)  # white-box: the kernel's own buffers
    nc, r, nrow = view.nc, view.r, view.nrow
    mask = view.wi(K.WI.ROWMASK)
    con = view.wi(K.WI.ROWCON).reshape(nrow, nc + 1)
    assert mask.size == nrow + 1 and mask[-1] == 1
    assert (con[:r, 0] == nc).all()  # equality rows: every contact listed
    assert (mask[:r] == (1 << nc) - 1).all()
    A = view.A
    for i in range(r, nrow):
        touched = [c for c in range(nc) if np.any(A[i, p.offsets[c] : p.offsets[c + 1]] != 0)]
        assert list(con[i, 1 : 1 + con[i, 0]]) == touched
