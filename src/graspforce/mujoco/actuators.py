"""A MuJoCo hand's actuators, couplings and passive torques at a posture, as gf.Actuation.

Statics at a posture q (velocities zero) on the hand's k joints, with λ the contact forces
the fingers apply to the object (so the object pushes the hand with -λ):

    Jᵀ λ = A u + C η + τ_0,

* **u** (p,): one entry per *channel*. A channel is one MuJoCo actuator, whose u is its
  scalar force (MuJoCo's ``actuator_force``: N for a tendon or slide, N·m for a hinge), and
  whose column of A is its row of MuJoCo's actuator moment matrix (``actuator_moment``
  after ``mj_fwdPosition``: gear and tendon moment arms included). Several actuators on one
  joint (joint transmissions only) make one channel whose u is their summed joint torque.
  A model without actuators has one implicit channel per joint with a ``actuatorfrcrange``
  (the joint torque itself, A = I), or none (torques unlimited).
* **Bounds on u at the posture.** MuJoCo's static actuator force is
  ``f = g(L) c + b(L)`` with L the actuator length at q, c its control (its activation for
  filter dynamics, which settles at c), ``g = gainprm[0] (+ gainprm[1] L for an affine
  gain)`` and ``b = biasprm[0] + biasprm[1] L`` for an affine bias (0 without bias). So a
  motor gives f ∈ gain·ctrlrange and a position servo (g = kp, b = -kp L) gives
  f ∈ [kp (ctrl_min - L), kp (ctrl_max - L)]; both are intersected with ``forcerange``
  (``forcelimited``), and a single joint actuator also with the joint's
  ``actuatorfrcrange`` (divided by its gear). Muscles and user dynamics are refused;
  integrator dynamics take their bounds from ``actrange`` (and have no controls).
* **C η: rigid couplings**, η free: every fixed tendon that is limited with a range at
  most ``coupling_rtol`` (default 0.1) of the length its joints can sweep (Shadow's
  ``T_FFJ1c``: 2 mm of 24 mm) and is no actuator's transmission, every active joint
  equality (``q1 = poly(q2)``: column e_1 - poly'(q2) e_2) and every active tendon equality
  between fixed tendons. A coupling whose column adds nothing to [A, C] (Adroit couples
  FFJ0 to FFJ1 and also actuates both) is left out: the actuators alone must then make the
  torques, which is conservative; :attr:`HandActuation.redundant` names them.
* **τ_0: passive torques**: ``qfrc_passive`` at zero velocity (joint and tendon springs,
  gravity compensation) and, with ``hand_weight`` (default), the hand's own weight
  ``-qfrc_bias`` at zero velocity, both read from MuJoCo at the posture.

Controls (``data.ctrl``): c = (u - b) / g per actuator (a motor: u / gain; a position
servo: L + u / kp); a shared joint channel splits its torque so that every actuator sits at
the same fraction of its own force range. Actuators the hand does not use (an arm above
``base``) get the control that makes no force at the posture (a servo holds its place).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from graspforce.core.actuation import Actuation
from graspforce.errors import InputError

from ._require import mujoco

__all__ = ["HandActuation", "read_actuation"]

#: (source, names) already warned about: warn once per model and list
_WARNED: set = set()


@dataclass(frozen=True)
class HandActuation:
    """The actuation of a hand at a posture (module docstring).

    Attributes:
        actuation: the :class:`graspforce.Actuation`, or None (torques unlimited).
        channels: a name per column of A.
        members: MuJoCo actuator ids per channel (() for an implicit joint torque).
        gains, biases: per MuJoCo actuator, the static force f = gain c + bias at the posture.
        ctrl_lower, ctrl_upper: per MuJoCo actuator, its control range (±inf if unlimited).
        couplings, redundant: names of the couplings kept in C and of those left out.
        spring, weight: (k,) the two parts of τ_0 [N·m or N] (weight zero unless asked).
        unbounded, passive: channels with an infinite bound; joints nothing moves.
    """

    actuation: Actuation | None
    channels: list[str]
    members: list[tuple[int, ...]]
    gains: np.ndarray
    biases: np.ndarray
    ctrl_lower: np.ndarray
    ctrl_upper: np.ndarray
    couplings: list[str]
    redundant: list[str]
    spring: np.ndarray
    weight: np.ndarray
    unbounded: list[str]
    passive: list[str]
    integrator: frozenset = field(default_factory=frozenset)
    joint_torque: np.ndarray | None = field(default=None, repr=False)  # (k, p) A

    def describe(self) -> str:
        act = self.actuation
        if act is None:
            return "actuation: none (joint torques unlimited)"
        lines = [
            f"actuation: {act.n_actuators} channels, {act.n_couplings} couplings, "
            f"{act.n_unreachable} joint-torque directions the mechanism cannot make"
        ]
        for n, lo, hi in zip(self.channels, act.lower, act.upper):
            lines.append(f"  {n:24s} u in [{lo:.4g}, {hi:.4g}]")
        if self.couplings:
            lines.append("  couplings: " + ", ".join(self.couplings))
        if self.redundant:
            lines.append("  couplings left out (already actuated): " + ", ".join(self.redundant))
        return "\n".join(lines)

    def controls(self, u, *, clip: bool = False) -> np.ndarray:
        """``data.ctrl`` (nu,) making the channel forces ``u`` at the posture (module
        docstring); InputError naming the actuator when a control leaves its ctrlrange
        (``clip``: clipped to it instead)."""
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.shape != (len(self.channels),):
            raise InputError(f"controls need {len(self.channels)} actuator forces, got {u.size}")
        ctrl = self._hold()
        for c, members in enumerate(self.members):
            if not members:
                continue
            for a, f in zip(members, self._split(c, members, u[c])):
                ctrl[a] = self._control(a, f, clip)
        return ctrl

    def _hold(self) -> np.ndarray:
        """Per actuator the control that makes no force at the posture (clipped)."""
        g = np.where(self.gains != 0, self.gains, 1.0)
        zero = np.where(self.gains != 0, -self.biases / g, 0.0)
        return np.clip(zero, self.ctrl_lower, self.ctrl_upper)

    def _split(self, c: int, members, u: float):
        if len(members) == 1:
            return [u]
        # one joint torque u shared: every actuator at the same fraction t of its range
        lo, hi = self._member_torques(members)
        span = hi.sum() - lo.sum()
        t = 0.0 if span == 0 or not np.isfinite(span) else (u - lo.sum()) / span
        if not np.isfinite(span):  # the first unbounded member takes it all
            torque = np.zeros(len(members))
            torque[int(np.nonzero(~np.isfinite(hi - lo))[0][0])] = u
        else:
            torque = lo + t * (hi - lo)
        return [tq / self._gear[a] for a, tq in zip(members, torque)]

    def _member_torques(self, members):
        lo, hi = [], []
        for a in members:
            f = np.array(self._force_range[a]) * self._gear[a]
            lo.append(f.min())
            hi.append(f.max())
        return np.array(lo), np.array(hi)

    def _control(self, a: int, f: float, clip: bool) -> float:
        name = self._names[a]
        if a in self.integrator:
            raise InputError(
                f"actuator {name!r} has integrator dynamics: no control sets its force"
            )
        g, b = self.gains[a], self.biases[a]
        if g == 0:
            raise InputError(
                f"actuator {name!r} has zero gain at this posture: no control sets its force"
            )
        c = (f - b) / g
        lo, hi = self.ctrl_lower[a], self.ctrl_upper[a]
        slack = 1e-9 * (1.0 + abs(c))
        if clip:
            return float(np.clip(c, lo, hi))
        if not (lo - slack <= c <= hi + slack):
            raise InputError(
                f"actuator {name!r} needs control {c:.6g} for force {f:.6g}, outside its "
                f"ctrlrange [{lo:.6g}, {hi:.6g}]"
            )
        return float(np.clip(c, lo, hi))

    # set by read_actuation (not part of the public fields)
    _gear: dict = field(default_factory=dict, repr=False)
    _force_range: dict = field(default_factory=dict, repr=False)
    _names: list = field(default_factory=list, repr=False)


def _moment(m, d) -> np.ndarray:
    """MuJoCo's actuator moment matrix (nu, nv) at ``d`` (MuJoCo 4 stores it sparse:
    ``moment_rownnz/rowadr/colind``)."""
    mj = mujoco()
    dense = np.zeros((m.nu, m.nv))
    if m.nu:
        mj.mju_sparse2dense(dense, d.actuator_moment, d.moment_rownnz, d.moment_rowadr,
                            d.moment_colind)  # fmt: skip
    return dense


def _static_force_model(m, d, a: int):
    """(gain, bias, input range, integrator?) of actuator a at the posture (docstring)."""
    mj = mujoco()
    name = m.actuator(a).name or f"actuator{a}"
    length = float(d.actuator_length[a])
    gt, bt, dt = (
        int(m.actuator_gaintype[a]),
        int(m.actuator_biastype[a]),
        int(m.actuator_dyntype[a]),
    )
    if mj.mjtGain.mjGAIN_MUSCLE in (gt,) or bt == int(mj.mjtBias.mjBIAS_MUSCLE):
        raise InputError(f"actuator {name!r} is a muscle: muscle actuators are not supported")
    if gt not in (int(mj.mjtGain.mjGAIN_FIXED), int(mj.mjtGain.mjGAIN_AFFINE)):
        raise InputError(f"actuator {name!r} has a user gain: not supported")
    if bt not in (int(mj.mjtBias.mjBIAS_NONE), int(mj.mjtBias.mjBIAS_AFFINE)):
        raise InputError(f"actuator {name!r} has a user bias: not supported")
    gp, bp = m.actuator_gainprm[a], m.actuator_biasprm[a]
    gain = float(gp[0] + (gp[1] * length if gt == int(mj.mjtGain.mjGAIN_AFFINE) else 0.0))
    bias = float(bp[0] + bp[1] * length) if bt == int(mj.mjtBias.mjBIAS_AFFINE) else 0.0
    integrator = dt == int(mj.mjtDyn.mjDYN_INTEGRATOR)
    if dt not in (int(mj.mjtDyn.mjDYN_NONE), int(mj.mjtDyn.mjDYN_FILTER),
                  int(mj.mjtDyn.mjDYN_FILTEREXACT)) and not integrator:  # fmt: skip
        raise InputError(f"actuator {name!r} has {mj.mjtDyn(dt).name} dynamics: not supported")
    if integrator:
        rng = m.actuator_actrange[a] if m.actuator_actlimited[a] else (-np.inf, np.inf)
    else:
        rng = m.actuator_ctrlrange[a] if m.actuator_ctrllimited[a] else (-np.inf, np.inf)
    return gain, bias, (float(rng[0]), float(rng[1])), integrator


def _force_range(m, a: int, gain: float, bias: float, rng) -> tuple[float, float]:
    """Static force bounds of actuator a: g·range + b ∩ forcerange (module docstring)."""
    with np.errstate(invalid="ignore"):
        ends = [gain * rng[0], gain * rng[1]] if gain != 0 else [0.0, 0.0]
    lo, hi = min(ends) + bias, max(ends) + bias
    if m.actuator_forcelimited[a]:
        lo = max(lo, float(m.actuator_forcerange[a, 0]))
        hi = min(hi, float(m.actuator_forcerange[a, 1]))
    if lo > hi:  # the servo's reach and its force range do not meet: it saturates
        lo = hi = float(np.clip(bias, m.actuator_forcerange[a, 0], m.actuator_forcerange[a, 1]))
    return lo, hi


def _fixed_tendon_column(m, t: int, dof_col: dict):
    """(column on the hand dofs, swept length) of fixed tendon t, or None (spatial)."""
    mj = mujoco()
    col = np.zeros(len(dof_col))
    span = 0.0
    adr, num = int(m.tendon_adr[t]), int(m.tendon_num[t])
    for w in range(adr, adr + num):
        if int(m.wrap_type[w]) != int(mj.mjtWrap.mjWRAP_JOINT):
            return None
        j = int(m.wrap_objid[w])
        coef = float(m.wrap_prm[w])
        width = m.jnt_range[j, 1] - m.jnt_range[j, 0] if m.jnt_limited[j] else np.inf
        span += abs(coef) * width
        k = dof_col.get(int(m.jnt_dofadr[j]))
        if k is not None:
            col[k] += coef
    return col, span


def _couplings(m, d, dof_col: dict, coupling_rtol: float):
    """[(name, column)]: tight fixed tendons, joint and tendon equalities (docstring)."""
    mj = mujoco()
    driven = {int(m.actuator_trnid[a, 0]) for a in range(m.nu)
              if m.actuator_trntype[a] == mj.mjtTrn.mjTRN_TENDON}  # fmt: skip
    out = []
    for t in range(m.ntendon):
        if not m.tendon_limited[t] or t in driven:
            continue
        got = _fixed_tendon_column(m, t, dof_col)
        if got is None:
            continue
        col, span = got
        width = float(m.tendon_range[t, 1] - m.tendon_range[t, 0])
        if width <= coupling_rtol * span:
            out.append((m.tendon(t).name or f"tendon{t}", col))
    for e in range(m.neq):
        if not m.eq_active0[e]:
            continue
        kind = int(m.eq_type[e])
        poly = m.eq_data[e, :5]
        name = m.equality(e).name or f"equality{e}"
        if kind == int(mj.mjtEq.mjEQ_JOINT):
            j1, j2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            col = np.zeros(len(dof_col))
            k1 = dof_col.get(int(m.jnt_dofadr[j1]))
            if k1 is not None:
                col[k1] += 1.0
            if j2 >= 0:
                x = float(d.qpos[m.jnt_qposadr[j2]] - m.qpos0[m.jnt_qposadr[j2]])
                slope = poly[1] + 2 * poly[2] * x + 3 * poly[3] * x**2 + 4 * poly[4] * x**3
                k2 = dof_col.get(int(m.jnt_dofadr[j2]))
                if k2 is not None:
                    col[k2] -= slope
            out.append((name, col))
        elif kind == int(mj.mjtEq.mjEQ_TENDON):
            t1, t2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
            g1 = _fixed_tendon_column(m, t1, dof_col)
            if g1 is None:
                continue
            col = g1[0].copy()
            if t2 >= 0:
                g2 = _fixed_tendon_column(m, t2, dof_col)
                if g2 is None:
                    continue
                x = float(d.ten_length[t2] - m.tendon_length0[t2])
                slope = poly[1] + 2 * poly[2] * x + 3 * poly[3] * x**2 + 4 * poly[4] * x**3
                col -= slope * g2[0]
            out.append((name, col))
    return [(n, c) for n, c in out if np.any(c != 0)]


def _independent(A: np.ndarray, cols):
    """Split coupling columns into those that add a direction to [A, kept] and the rest."""
    kept, dropped = [], []
    basis = A.copy()
    for name, col in cols:
        trial = np.column_stack([basis, col])
        s = np.linalg.svd(trial, compute_uv=False)
        if s.size and s[-1] > 1e-9 * max(s[0], 1e-300) and trial.shape[1] <= trial.shape[0]:
            basis = trial
            kept.append((name, col))
        else:
            dropped.append(name)
    return kept, dropped


def _channels(m, hand, d, mom):
    """Channels (name, member actuators, column, lo, hi) and per-actuator statics."""
    mj = mujoco()
    dofs = np.asarray(hand.dof_adr)
    k = len(dofs)
    gains, biases = np.zeros(m.nu), np.zeros(m.nu)
    clo, chi = np.full(m.nu, -np.inf), np.full(m.nu, np.inf)
    franges, gears, integ = {}, {}, set()
    by_joint: dict[int, list[int]] = {}
    others = []
    for a in range(m.nu):
        col = mom[a, dofs]
        g, b, rng, is_int = _static_force_model(m, d, a)
        gains[a], biases[a] = g, b
        if is_int:
            integ.add(a)
        elif m.actuator_ctrllimited[a]:
            clo[a], chi[a] = rng
        franges[a] = _force_range(m, a, g, b, rng)
        gears[a] = float(m.actuator_gear[a, 0])
        if not np.any(col != 0):
            continue  # not the hand's (an arm above base, or the object)
        if m.actuator_trntype[a] == mj.mjtTrn.mjTRN_JOINT:
            by_joint.setdefault(int(m.actuator_trnid[a, 0]), []).append(a)
        else:
            others.append(a)
    chans = []
    name = lambda a: m.actuator(a).name or f"actuator{a}"  # noqa: E731
    for j, members in sorted(by_joint.items(), key=lambda it: it[1][0]):
        if len(members) == 1:
            a = members[0]
            lo, hi = franges[a]
            if m.jnt_actfrclimited[j] and gears[a] != 0:
                r = np.sort(m.jnt_actfrcrange[j] / gears[a])
                lo, hi = max(lo, r[0]), min(hi, r[1])
            chans.append((name(a), (a,), mom[a, dofs], lo, hi))
            continue
        col = np.zeros(k)
        col[list(dofs).index(int(m.jnt_dofadr[j]))] = 1.0
        lo = hi = 0.0
        for a in members:
            t = np.array(franges[a]) * gears[a]
            lo, hi = lo + t.min(), hi + t.max()
        if m.jnt_actfrclimited[j]:
            lo = max(lo, float(m.jnt_actfrcrange[j, 0]))
            hi = min(hi, float(m.jnt_actfrcrange[j, 1]))
        chans.append(("+".join(name(a) for a in members), tuple(members), col, lo, hi))
    for a in others:
        lo, hi = franges[a]
        chans.append((name(a), (a,), mom[a, dofs], lo, hi))
    chans.sort(key=lambda c: c[1][0])  # MuJoCo's actuator order
    statics = (gains, biases, clo, chi, franges, gears, frozenset(integ))
    return chans, statics


def _implicit_channels(m, hand):
    """A model without actuators: joint torques limited by ``actuatorfrcrange``."""
    jids = np.asarray(hand.joint_ids)
    if not np.any(m.jnt_actfrclimited[jids]):
        return []
    out = []
    for i, j in enumerate(jids):
        col = np.zeros(len(jids))
        col[i] = 1.0
        lo, hi = m.jnt_actfrcrange[j] if m.jnt_actfrclimited[j] else (-np.inf, np.inf)
        out.append((hand.joint_names[i], (), col, float(lo), float(hi)))
    return out


def read_actuation(hand, d, *, hand_weight: bool = True, coupling_rtol: float = 0.1,
                   warn: bool = True, tolerance: float = 0.0) -> HandActuation:  # fmt: skip
    """The hand's actuation at the posture of ``d`` (forwarded) (module docstring);
    ``tolerance`` [N m]: :class:`graspforce.Actuation`'s, on the torques the mechanism
    cannot make."""
    mj = mujoco()
    m = hand.model
    dofs = np.asarray(hand.dof_adr)
    k = len(dofs)
    mom = _moment(m, d)
    if m.nu:
        chans, statics = _channels(m, hand, d, mom)
    else:
        chans = _implicit_channels(m, hand)
        statics = (np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0), {}, {}, frozenset())
    gains, biases, clo, chi, franges, gears, integ = statics
    # passive torques at zero velocity: springs (and gravity compensation), the hand's weight
    d0 = mj.MjData(m)
    d0.qpos[:] = d.qpos
    mj.mj_forward(m, d0)
    spring = np.array(d0.qfrc_passive[dofs])
    weight = -np.array(d0.qfrc_bias[dofs]) if hand_weight else np.zeros(k)
    dof_col = {int(v): i for i, v in enumerate(dofs)}
    couplings = _couplings(m, d, dof_col, coupling_rtol)
    if not chans:
        act, A = None, np.zeros((k, 0))
        kept, redundant = [], [n for n, _ in couplings]
    else:
        A = np.column_stack([c[2] for c in chans])
        kept, redundant = _independent(A, couplings)
        C = np.column_stack([c for _, c in kept]) if kept else None
        act = Actuation(A, [c[3] for c in chans], [c[4] for c in chans], couplings=C,
                        offset=spring + weight, tolerance=tolerance)  # fmt: skip
    names = [c[0] for c in chans]
    unbounded = [c[0] for c in chans if not (np.isfinite(c[3]) and np.isfinite(c[4]))]
    MC = np.column_stack([A] + [c for _, c in kept]) if kept else A
    passive = [hand.joint_names[i] for i in range(k) if MC.shape[1] and not np.any(MC[i] != 0)]
    if warn and act is not None:
        _warn_once(hand.source, unbounded, passive)
    return HandActuation(
        actuation=act,
        channels=names,
        members=[c[1] for c in chans],
        gains=gains,
        biases=biases,
        ctrl_lower=clo,
        ctrl_upper=chi,
        couplings=[n for n, _ in kept],
        redundant=redundant,
        spring=spring,
        weight=weight,
        unbounded=unbounded,
        passive=passive,
        integrator=integ,
        joint_torque=A,
        _gear=gears,
        _force_range=franges,
        _names=[m.actuator(a).name or f"actuator{a}" for a in range(m.nu)],
    )


def _warn_once(source: str, unbounded, passive) -> None:
    key = (source, tuple(unbounded), tuple(passive))
    if key in _WARNED or not (unbounded or passive):
        return
    _WARNED.add(key)
    parts = []
    if unbounded:
        parts.append(f"actuators without a force bound at this posture: {', '.join(unbounded)}")
    if passive:
        parts.append(f"joints no actuator or coupling moves (passive): {', '.join(passive)}")
    warnings.warn(f"{source}: " + "; ".join(parts), stacklevel=3)
