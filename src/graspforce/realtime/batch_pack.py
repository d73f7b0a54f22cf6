"""Pack a batch of Grasp / ForceProblem members into the flat arrays of :mod:`.batch_setup`.

Grasp members are read in one vectorised pass over all their contacts (one np.concatenate
of the positions, one of the frames, one np.fromiter per scalar), about 1 us per contact;
ForceProblem members bring their G, weights, f_min and Jacobian one by one (numpy arrays
they already hold).  The kernel's section bounds come from :func:`kernel.layout`, evaluated
once per distinct (n_contacts, m, torque rows, joints) and rank, never in compiled code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.conic_form import unit_limit_rows_many
from ..core.grasp import Grasp
from ..core.problem import ForceProblem
from ..errors import InputError
from . import batch_setup as B
from . import kernel as K

__all__ = ["Packed", "check_problem", "pack"]


@dataclass
class Packed:
    """The flat member data (see batch_setup's column constants) and the layout table."""

    mi: np.ndarray
    mf: np.ndarray
    cd: np.ndarray
    kind: np.ndarray
    gflat: np.ndarray
    jflat: np.ndarray
    tlim: np.ndarray
    rflat: np.ndarray  # the members' torque rows a (q, m), flat (conic_form.unit_limit_rows)
    rb: np.ndarray  # their right-hand sides c (a^T x <= c)
    tab: np.ndarray
    sizes: np.ndarray
    vstart: np.ndarray  # (n + 1,) first variable of each member in the stacked lambdas


def check_problem(i: int, p: ForceProblem) -> None:
    """Refuse what the realtime kernel does not solve, as RealtimeSolver does."""
    if "soft" in p.models and p.torsion_weight <= 0.0:
        raise InputError(
            f"member {i}: the realtime method needs torsion_weight > 0 for soft contacts "
            "(weight 0 leaves the optimum non-unique); use method='socp'"
        )
    fmax = p.max_normal
    if fmax is not None and np.any(np.isfinite(fmax)):
        raise InputError(
            f"member {i}: the realtime method does not handle max_normal (a normal force "
            "limit) yet; use method='socp' for this batch"
        )


def _stacked(arrays: list[np.ndarray], size: int) -> np.ndarray:
    """(len, size) rows from small float64 arrays of ``size`` entries each.

    bytes.join reads each array's buffer directly, about twice as fast as np.concatenate
    for arrays this small; Contact's arrays are C-contiguous float64 by construction, and
    a byte count that does not add up falls back to np.concatenate.
    """
    try:
        raw = b"".join(arrays)
    except (TypeError, ValueError, BufferError):
        raw = b""
    if len(raw) == 8 * size * len(arrays):
        return np.frombuffer(raw).reshape(-1, size)
    return np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays]).reshape(-1, size)


def _grasp_contacts(grasps: list[Grasp]):
    """(cd rows, soft flags, contacts per grasp, centres) of all grasps' contacts at once."""
    cs = [c for g in grasps for c in g.contacts]
    nct = len(cs)
    cd = np.zeros((nct, B.CD))
    cd[:, B.CD_POS : B.CD_POS + 3] = _stacked([c.position for c in cs], 3)
    cd[:, B.CD_R : B.CD_R + 9] = _stacked([c.frame for c in cs], 9)
    cd[:, B.CD_MU] = np.fromiter([c.mu for c in cs], float, nct)
    soft = np.fromiter([c.model.soft for c in cs], bool, nct)
    tors = np.fromiter([c.torsion if c.model.soft else 1.0 for c in cs], float, nct)
    cd[:, B.CD_TINV] = np.where(soft, 1.0 / tors, 0.0)
    ncs = np.fromiter([len(g.contacts) for g in grasps], np.int64, len(grasps))
    centers = np.concatenate([g.center for g in grasps]).reshape(-1, 3)
    return cd, soft, ncs, centers


def _problem_parts(problems: list[ForceProblem]):
    """Per-contact rows, soft flags, G, J, limits and torque rows of the ForceProblem members.

    The torque rows are the conic form's (:func:`graspforce.core.conic_form.unit_limit_rows_many`
    on each ``p.limit_rows``: the joints, and an actuation's actuator and equality rows, an
    equality row as its pair), in x = W lambda, as RealtimeSolver takes them."""
    cds, softs, gs, js, tls, lims, winvs, info = [], [], [], [], [], [], [], []
    for p in problems:
        soft = np.array([md.soft for md in p.models])
        cd = np.zeros((p.n_contacts, B.CD))
        cd[:, B.CD_MU] = p.mu
        cd[:, B.CD_TINV] = np.where(soft, 1.0 / np.where(soft, p.torsion, 1.0), 0.0)
        cd[:, B.CD_FMIN] = p.min_normal
        cds.append(cd)
        softs.append(soft)
        gs.append(p.G.ravel())
        rows = p.limit_rows  # the kernel's "torque rows": joints, actuators, equalities
        k = rows.n_rows
        if k:
            js.append(rows.matrix.ravel())
            tls.append(np.column_stack([rows.lower, rows.upper]))
            lims.append(rows)
            winvs.append(1.0 / p.weights)
        info.append((p.n_contacts, p.G.size, k, p.torsion_weight))
    rflat, rb, q, never = unit_limit_rows_many(lims, winvs)
    with_rows = np.array([k > 0 for _, _, k, _ in info], dtype=bool)
    q_all, never_all = np.zeros(len(problems), dtype=np.intp), np.zeros(len(problems), bool)
    q_all[with_rows], never_all[with_rows] = q, never
    return cds, softs, gs, js, tls, (rflat, rb, q_all, never_all), info


def _templates(keys: np.ndarray):
    """(template base row per member, the table): kernel.layout bounds for ranks 1..6.

    keys (n, 4) int: (n_contacts, m, q, k) per member, folded into one int64 for np.unique
    (a 1-D sort; np.unique(axis=0) is ten times slower).
    """
    top = keys.max(axis=0) + 1
    code = ((keys[:, 0] * top[1] + keys[:, 1]) * top[2] + keys[:, 2]) * top[3] + keys[:, 3]
    _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
    rows = []
    for nc, m, q, k in keys[first].tolist():
        for r in range(1, 7):
            cf, wf, wi = K.layout(nc, m, r, q, k)
            rows.append(np.concatenate([K.bounds(cf), K.bounds(wf), K.bounds(wi)]))
    return 6 * inverse.ravel().astype(np.int64), np.array(rows, dtype=np.int64)


def pack(items: list) -> Packed:
    """The flat arrays of the members (Grasp or ForceProblem, checked by the caller)."""
    n = len(items)
    gi = [i for i, it in enumerate(items) if isinstance(it, Grasp)]
    pi = [i for i, it in enumerate(items) if not isinstance(it, Grasp)]
    mi = np.zeros((n, B.MI), dtype=np.int64)
    mf = np.zeros((n, B.MF))
    mf[:, B.MF_TW] = 1.0
    cd_parts, soft_parts, nct = [], [], 0
    if gi:
        cd, soft, ncs, centers = _grasp_contacts([items[i] for i in gi])
        cstart = np.concatenate([[0], np.cumsum(ncs)])
        mi[gi, B.MI_C0], mi[gi, B.MI_C1] = cstart[:-1], cstart[1:]
        mf[gi, B.MF_CX : B.MF_CX + 3] = centers
        cd_parts.append(cd)
        soft_parts.append(soft)
        nct = int(cstart[-1])
    gflat, jflat, tlim = np.zeros(0), np.zeros(0), np.zeros((0, 2))
    rflat, rb = np.zeros(0), np.zeros(0)
    if pi:
        cds, softs, gs, js, tls, torque, info = _problem_parts([items[i] for i in pi])
        rflat, rb, q_p, never_p = torque
        nc_p, gsize, k_p, tw = (np.array(col) for col in zip(*info))
        cstart = nct + np.concatenate([[0], np.cumsum(nc_p)])
        mi[pi, B.MI_C0], mi[pi, B.MI_C1] = cstart[:-1], cstart[1:]
        mi[pi, B.MI_TYPE] = B.PROBLEM
        mi[pi, B.MI_GOFF] = np.concatenate([[0], np.cumsum(gsize)[:-1]])
        mi[pi, B.MI_JOFF] = np.concatenate([[0], np.cumsum(gsize // 6 * k_p)[:-1]])
        mi[pi, B.MI_J0] = np.concatenate([[0], np.cumsum(k_p)[:-1]])
        mi[pi, B.MI_K], mi[pi, B.MI_Q] = k_p, q_p
        mi[pi, B.MI_ROFF] = np.concatenate([[0], np.cumsum(q_p * gsize // 6)[:-1]])
        mi[pi, B.MI_R0] = np.concatenate([[0], np.cumsum(q_p)[:-1]])
        mi[pi, B.MI_NEVER] = never_p
        mf[pi, B.MF_TW] = tw
        cd_parts += cds
        soft_parts += softs
        gflat = np.concatenate(gs)
        if js:
            jflat, tlim = np.concatenate(js), np.concatenate(tls)
    cd = np.concatenate(cd_parts) if len(cd_parts) > 1 else cd_parts[0]
    kind = np.concatenate(soft_parts).astype(np.int64)
    ncs = mi[:, B.MI_C1] - mi[:, B.MI_C0]
    nsoft = np.concatenate([[0], np.cumsum(kind)])
    ms = 3 * ncs + nsoft[mi[:, B.MI_C1]] - nsoft[mi[:, B.MI_C0]]
    vstart = np.concatenate([[0], np.cumsum(ms)]).astype(np.int64)
    mi[:, B.MI_V0] = vstart[:-1]
    keys = np.column_stack([ncs, ms, mi[:, B.MI_Q], mi[:, B.MI_K]])
    mi[:, B.MI_TBASE], tab = _templates(keys)
    ncf, nwf = K._NCF + 1, K._NWF + 1
    sizes = np.array(
        [
            tab[:, ncf - 1].max(),
            tab[:, ncf + nwf - 1].max(),
            tab[:, -1].max(),
            K._H + 2 * ncs.max() + tab.shape[1],
            ms.max(),
        ],
        dtype=np.int64,
    )
    return Packed(mi, mf, cd, kind, gflat, jflat, tlim, rflat, rb, tab, sizes, vstart)
