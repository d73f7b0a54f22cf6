"""Does a linear compliance model say which forces MuJoCo settles to on Shadow's block?

docs/hands/shadow.md: under +z and +y gravity the rigid plan is optimal but MuJoCo drops the
block, because the grasp is statically indeterminate (the controls fix Jᵀλ, not λ). This
script tries the model that would decide λ: Bicchi's linear compliance
(:mod:`graspforce.analysis.compliance`) with MuJoCo's own stiffnesses, and asks whether its
predictions (and the controls it picks) agree with MuJoCo.

The model, around the fixture's settled state (palm up, gravity -z; λ_0 = MuJoCo's contact
forces there, balanced to 2e-4 N):

    λ(δc, δw) = λ_0 + P K_q⁻¹ Mᵀ diag(kp) δc − K_c Gᵀ K_G⁻¹ δw

* servos: a position servo is a joint spring, τ = Mᵀ kp (c − M q) (M: MuJoCo's actuator
  moment matrix), so K_q = Mᵀ diag(kp) M (+ joint springs, + 1e-6 on the uncontrolled
  distal joints, which the J1c tendons couple rigidly: the actuation's C) and a control
  change δc moves the joint references by K_q⁻¹ Mᵀ diag(kp) δc;
* contacts: the normal stiffness MuJoCo's soft constraint has at rest, k_n = Σ_rows K·I / R
  (``efc_KBIP``'s stiffness K and impedance I, ``efc_R``: at rest f = K I depth / R on each
  pyramid edge); MuJoCo's friction has *no* tangential stiffness (at rest its pyramid edges
  carry equal forces; friction comes from creep, or from the no-slip solver), so the
  tangential k_t = factor × k_n is the model's free parameter (``--factors``);
* δw: the change of the block's weight wrench from gravity -z to the tested direction.

For each factor and gravity direction the script solves, with Clarabel, the controls within
ctrlrange that maximise the smallest friction margin s = min_i (μ λ_n,i − ‖(λ_t, λ_o, λ_m/μ_t)‖)
[N] of the predicted forces (s < 0: the model says no controls hold), then runs MuJoCo with
those controls (the model as written, and with 20 no-slip iterations: hard friction) and
reports the block's drift after 0.4 s and 2 s. Run (a few seconds):

    PYTHONPATH=src python benchmarks/shadow_compliance.py --factors 10 100 1000 10000

Measured 2026-12-25 (MuJoCo 4.2.0): docs/hands/shadow.md, "A compliance model".
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path
from types import SimpleNamespace

import clarabel
import numpy as np
from scipy import sparse

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _shadow import gymnasium_assets, shadow_on_block, shadow_scenario
from graspforce.analysis.compliance import compliance
from graspforce.core.conic_form import solve_clarabel, status_name
from graspforce.mujoco import load_hand
from graspforce.mujoco.actuators import _moment
from graspforce.mujoco.physics import _contact_forces

GRAVITIES = [(0, 0, -9.81), (-9.81, 0, 0), (9.81, 0, 0), (0, -9.81, 0), (0, 9.81, 0), (0, 0, 9.81)]


class Scene:
    """The fixture's settled state and the model's pieces that do not depend on k_t."""

    def __init__(self):
        import mujoco

        self.mj = mujoco
        path, self.m, self.d = shadow_on_block(gymnasium_assets())
        self.hand = load_hand(path)
        self.obj = self.m.body("object").id
        self.sc0 = self.scenario(GRAVITIES[0])
        self.p = self.sc0.problem
        self.sim = SimpleNamespace(obj=self.obj, pushers=list(self.sc0.contact_bodies))
        self.lam0 = self.forces(self.m, self.d)
        self.k_n = self.normal_stiffness()
        dof = self.hand.dof_adr
        self.M = _moment(self.m, self.d)[:, dof]
        self.kp = self.m.actuator_gainprm[:, 0].copy()
        springs = self.m.jnt_stiffness[[self.m.dof_jntid[i] for i in dof]]
        self.Kq = self.M.T @ np.diag(self.kp) @ self.M + np.diag(springs) + 1e-6 * np.eye(len(dof))

    def scenario(self, gravity):
        return shadow_scenario(self.hand, self.d, gravity)

    def forces(self, m, d) -> np.ndarray:
        """MuJoCo's contact forces on the block, per planned contact in its frame, stacked."""
        f, _ = _contact_forces(m, d, self.sim, SimpleNamespace(grasp=self.sc0.grasp))
        return np.concatenate(f)

    def normal_stiffness(self) -> np.ndarray:
        """k_n [N/m] per planned contact, in MuJoCo's contact order (= the scenario's)."""
        m, d, out = self.m, self.d, []
        for c in d.contact[: d.ncon]:
            if self.obj not in (m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]):
                continue
            rows = range(c.efc_address, c.efc_address + 2 * (c.dim - 1))  # pyramidal edges
            K, _, imp, _ = d.efc_KBIP[c.efc_address]
            out.append(sum(K * imp / d.efc_R[r] for r in rows))
        assert len(out) == len(self.p.grasp.contacts)
        return np.array(out)

    def simulate(self, gravity, ctrl, seconds, noslip=0) -> float:
        """The block's drift [mm] after ``seconds`` of the model with ``ctrl``."""
        m = copy.deepcopy(self.m)
        m.opt.gravity[:] = gravity
        m.opt.noslip_iterations = noslip
        d = self.mj.MjData(m)
        d.qpos[:], d.qvel[:], d.ctrl[:] = self.d.qpos, 0.0, ctrl
        self.mj.mj_forward(m, d)
        p0 = d.xpos[self.obj].copy()
        for _ in range(round(seconds / m.opt.timestep)):
            self.mj.mj_step(m, d)
        return 1e3 * float(np.linalg.norm(d.xpos[self.obj] - p0))


def model(s: Scene, factor: float):
    """(map from control changes to λ (m, nu), map from load change to λ (m, 6))."""
    ks = []
    for kn, c in zip(s.k_n, s.p.grasp.contacts):
        kt = factor * kn
        ks += [kn, kt, kt] + ([kt * c.torsion**2] if c.model.soft else [])
    cp = compliance(s.p, np.diag(ks), s.Kq)
    per_control = cp.P @ np.linalg.solve(s.Kq, s.M.T @ np.diag(s.kp))
    per_load = -cp.contact @ s.p.G.T @ np.linalg.inv(cp.grasp)
    return per_control, per_load


def best_margin(s: Scene, per_control, base):
    """max over δc in ctrlrange of the smallest friction margin of λ = base + B δc:
    (margin [N], controls). Variables x = (δc, t); min −t + 1e-3 ‖δc‖²."""
    nu = per_control.shape[1]
    ctrl0 = s.d.ctrl.copy()
    lo, hi = s.m.actuator_ctrlrange.T
    rows, rhs, cones = (
        [np.hstack([np.eye(nu), np.zeros((nu, 1))]), np.hstack([-np.eye(nu), np.zeros((nu, 1))])],
        [hi - ctrl0, ctrl0 - lo],
        [],
    )
    cones.append(clarabel.NonnegativeConeT(2 * nu))
    o = 0
    for c in s.p.grasp.contacts:  # (μ λ_n − t, λ_t, λ_o[, λ_m / μ_t]) in the second-order cone
        k = c.size
        scale = np.ones(k)
        scale[0] = c.mu
        if c.model.soft:
            scale[3] = 1.0 / c.torsion
        B = scale[:, None] * per_control[o : o + k]
        A = -np.hstack([B, np.zeros((k, 1))])
        A[0, -1] = 1.0
        rows.append(A)
        rhs.append(scale * base[o : o + k])
        cones.append(clarabel.SecondOrderConeT(k))
        o += k
    P = sparse.diags(np.r_[2e-3 * np.ones(nu), 0.0]).tocsc()
    q = np.r_[np.zeros(nu), -1.0]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    sol = solve_clarabel(clarabel.DefaultSolver(P, q, sparse.csc_matrix(np.vstack(rows)),
                                                np.concatenate(rhs), cones, settings))  # fmt: skip
    if status_name(sol.status) != "Solved":
        raise RuntimeError(f"Clarabel: {sol.status}")
    x = np.asarray(sol.x)
    return float(x[-1]), ctrl0 + x[:nu]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factors", type=float, nargs="+", default=[10, 100, 1000, 10000],
                    help="k_t / k_n values to try")  # fmt: skip
    args = ap.parse_args(argv)
    s = Scene()
    print(f"fixture: {len(s.k_n)} contacts, k_n = {np.round(s.k_n)} N/m, "
          f"|G λ_0 + w_0| = {np.linalg.norm(s.p.G @ s.lam0 + s.sc0.weight):.1e}")  # fmt: skip
    print(
        "| k_t / k_n | gravity | model's best margin [N] | drift 0.4 s / 2 s [mm] | "
        "no-slip: 0.4 s / 2 s [mm] |"
    )
    print("|---|---|---:|---:|---:|")
    for factor in args.factors:
        per_control, per_load = model(s, factor)
        for g in GRAVITIES:
            base = s.lam0 + per_load @ (s.scenario(g).weight - s.sc0.weight)
            margin, ctrl = best_margin(s, per_control, base)
            runs = [s.simulate(g, ctrl, t, noslip) for noslip in (0, 20) for t in (0.4, 2.0)]
            print(f"| {factor:g} | {tuple(g)} | {margin:+.3f} | {runs[0]:.1f} / {runs[1]:.0f} | "
                  f"{runs[2]:.1f} / {runs[3]:.0f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
