"""The actuation model in the force problem: J^T lambda = A u + C eta + tau_0 (issue 24, item 1).

- An underactuated tendon gripper with a distal spring (tests/_tendon_gripper.py): its grip is
  fixed by the mechanism, computed by hand; a load beyond it, or a tendon limit below what the
  spring demands, is infeasible with a Farkas ray that holds.
- Fully actuated A = I is the plain torque limits: same forces, objective, multipliers and
  binding sets, for every method that honours an actuation.
- A synergy matrix A = S with springs, against an independent cvxpy formulation in (lambda, u).
- Methods that do not pose the actuation rows refuse with a clear error.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _cvxpy_duals import cone_constraints
from _random_grasps import inside_force, random_grasp
from _tendon_gripper import tendon_gripper
from graspforce.errors import DimensionError, InputError

#: the methods that decide every load of an actuated problem (optimal or infeasible with a
#: ray); every registered method honours an actuation, barrier only without equality rows
DECIDE = ("socp", "lmi", "socp_sum", "linear", "nonlinear", "realtime")
QUADRATIC = ("socp", "lmi", "nonlinear", "realtime", "rnn")


def _load(W: float) -> np.ndarray:
    return np.array([0.0, -W, 0.0, 0.0, 0.0, 0.0])


# ------------------------------------------------------------------ the tendon gripper
#: every quadratic method at three loads; the slow network (rnn) at the middle one only
GRIP_CASES = [(m, W) for m in QUADRATIC for W in (0.0, 0.6, 1.2) if m != "rnn" or W == 0.6]


@pytest.mark.parametrize(("method", "W"), GRIP_CASES)
def test_tendon_gripper_grip_is_the_hand_computed_one(method, W):
    tg = tendon_gripper()
    sol = gf.solve(tg.problem, _load(W), method=method)
    assert sol.found, sol.info
    np.testing.assert_allclose(sol.normal_forces, [tg.grip, tg.grip], rtol=1e-7)
    np.testing.assert_allclose(sol.lam[[1, 4]], [W / 2, W / 2], atol=1e-7 * tg.grip)
    assert sol.objective == pytest.approx(2 * (tg.grip**2 + W**2 / 4), rel=1e-7)
    np.testing.assert_allclose(sol.actuator_forces, [tg.tension, tg.tension], rtol=1e-7)
    assert sol.certificate.holds
    res = sol.residuals()
    assert res["equality_residual"] <= 1e-9 * tg.grip
    assert res["actuator_violation"] == 0.0


@pytest.mark.parametrize("method", ["socp_sum", "linear"])
def test_the_grip_does_not_grow_with_the_load_of_the_sum_objective(method):
    # socp_sum and linear minimise the normal forces: the mechanism leaves them nothing to
    # choose either (linear's polygon has an edge along t, so mu is met exactly there)
    tg = tendon_gripper()
    sol = gf.solve(tg.problem, _load(1.0), method=method)
    assert sol.found, sol.info
    assert sol.objective == pytest.approx(2 * tg.grip, rel=1e-7)


@pytest.mark.parametrize("method", DECIDE)
def test_a_load_beyond_the_grip_is_infeasible_with_a_ray(method):
    tg = tendon_gripper()
    W_max = 2 * 0.5 * tg.grip  # W / 2 <= mu n*
    assert gf.solve(tg.problem, _load(0.95 * W_max), method=method).found
    sol = gf.solve(tg.problem, _load(1.05 * W_max), method=method)
    assert sol.status == "infeasible"
    cert = sol.certificate
    assert cert.holds and cert.infeasibility_ray is not None


def test_a_tendon_too_weak_for_the_spring_is_infeasible_for_every_load():
    tg = tendon_gripper(u_max=10.0)  # u* = 11.76 N > 10 N
    assert tg.tension > 10.0
    sol = gf.solve(tg.problem, _load(0.0))
    assert sol.status == "infeasible"
    cert = sol.certificate
    assert cert.holds
    assert np.all(cert.actuator_upper_multipliers >= 0)
    assert cert.actuator_upper_multipliers.max() > 0  # the tendon limit is part of the proof


def test_a_tendon_limit_at_the_spring_demand_binds():
    tg = tendon_gripper()
    tight = tendon_gripper(u_max=tg.tension * (1 + 1e-9))
    sol = gf.solve(tight.problem, _load(0.5))
    assert sol.found, sol.info
    np.testing.assert_array_equal(sol.certificate.binding_actuators, [0, 1])
    assert sol.certificate.binding_torques.size == 0
    loose = gf.solve(tg.problem, _load(0.5))
    assert loose.certificate.binding_actuators.size == 0


@pytest.mark.parametrize("method", ["socp", "realtime", "linear", "nonlinear"])
@pytest.mark.parametrize("k", [1e-6, 1e6])
def test_the_gripper_scales_with_its_spring_and_load(k, method):
    # spring, tendon limit and load times k: every force times k, the same verdicts
    tg = tendon_gripper(s=-0.05 * k, u_max=20.0 * k)
    sol = gf.solve(tg.problem, k * _load(0.6), method=method)
    assert sol.found and sol.certificate.holds
    np.testing.assert_allclose(sol.normal_forces, [tg.grip] * 2, rtol=1e-7)
    np.testing.assert_allclose(sol.actuator_forces, [tg.tension] * 2, rtol=1e-7)
    far = gf.solve(tg.problem, k * _load(1.6), method=method)
    assert far.status == "infeasible" and far.certificate.holds


def test_a_spring_that_opens_the_fingers_admits_no_grip():
    # s > 0 makes n* < 0: the fingers would have to pull, which no contact can
    tg = tendon_gripper(s=+0.05)
    assert tg.grip < 0
    sol = gf.solve(tg.problem, _load(0.0))
    assert sol.status == "infeasible" and sol.certificate.holds


# ------------------------------------------------------------------ A = I is torque limits
def _fully_actuated_twin(p: gf.ForceProblem) -> gf.ForceProblem:
    act = gf.Actuation.fully_actuated(p.torque_lower, p.torque_upper)
    return gf.ForceProblem(p.grasp, jacobian=p.jacobian, actuation=act)


@pytest.mark.parametrize("method", sorted(gf.methods()))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fully_actuated_equals_the_torque_limits(method, seed):
    rg = random_grasp(seed, 4, "hard", binding=True)
    twin = _fully_actuated_twin(rg.problem)
    a = gf.solve(rg.problem, rg.wrench, method=method)
    b = gf.solve(twin, rg.wrench, method=method)
    assert a.found and b.found
    assert b.objective == pytest.approx(a.objective, rel=1e-7)
    np.testing.assert_allclose(b.lam, a.lam, atol=1e-6 * np.abs(a.lam).max())
    np.testing.assert_allclose(b.actuator_forces, a.joint_torques, atol=1e-9)
    ca, cb = a.certificate, b.certificate
    if ca is None:  # barrier: no certificate, the forces above are the comparison
        assert cb is None
        return
    if method == "socp":
        assert ca.binding_torques.size > 0  # the case is one where limits bind
    np.testing.assert_array_equal(cb.binding_actuators, ca.binding_torques)
    scale = max(np.abs(ca.torque_upper_multipliers - ca.torque_lower_multipliers).max(), 1e-300)
    np.testing.assert_allclose(
        cb.actuator_upper_multipliers - cb.actuator_lower_multipliers,
        ca.torque_upper_multipliers - ca.torque_lower_multipliers,
        atol=1e-5 * scale,
    )
    assert cb.holds


def test_fully_actuated_infeasible_like_the_torque_limits():
    rg = random_grasp(2, 3, "hard", binding=True)
    k = rg.problem.n_joints
    tight = rg.problem.with_options(torque_lower=-0.01 * np.ones(k), torque_upper=0.01 * np.ones(k))
    sol = gf.solve(_fully_actuated_twin(tight), rg.wrench)
    assert gf.solve(tight, rg.wrench).status == "infeasible"
    assert sol.status == "infeasible" and sol.certificate.holds


# ------------------------------------------------------------------ synergies A = S
def _synergy_case(
    seed: int, n: int = 5, k: int = 6, p: int = 2, model: str = "hard", couplings: int = 0
):
    """A = S (k, p) synergies, r rigid couplings C (k, r), springs tau_0, limits
    |u| <= 1.2 |u_0| + 0.1, built around a lambda_0 inside the cones, u_0 in the box and any
    eta_0: tau_0 = J^T lambda_0 - S u_0 - C eta_0, feasible by construction."""
    rng = np.random.default_rng(seed)
    rg = random_grasp(seed, n, model)
    base = rg.problem
    J = rng.normal(scale=0.03, size=(base.n_vars, k))
    S = rng.normal(size=(k, p))
    C = rng.normal(size=(k, couplings)) if couplings else None
    lam0 = inside_force(rng, base)
    u0 = rng.normal(size=p)
    tau0 = J.T @ lam0 - S @ u0
    if C is not None:
        tau0 -= C @ rng.normal(size=couplings)
    hi = np.abs(u0) * 1.2 + 0.1
    act = gf.Actuation(S, -hi, hi, couplings=C, offset=tau0)
    prob = gf.ForceProblem(base.grasp, jacobian=J, actuation=act)
    return prob, -base.G @ lam0


def _cvxpy_actuated(p: gf.ForceProblem, g: np.ndarray):
    """min ||W lambda||^2 s.t. G lambda = -g, exact cones, J^T lambda = A u + C eta + tau_0,
    u_L <= u <= u_U, stated with the actuator forces u (and eta) as variables."""
    cp = pytest.importorskip("cvxpy")
    act = p.actuation
    lam = cp.Variable(p.n_vars)
    u = cp.Variable(act.n_actuators)
    cons = [p.G @ lam == -g]
    tau = act.matrix @ u + act.offset
    if act.n_couplings:
        eta = cp.Variable(act.n_couplings)
        tau = tau + act.couplings @ eta
    cons.append(p.jacobian.T @ lam == tau)
    cons += cone_constraints(p, lam)
    lo, hi = np.isfinite(act.lower), np.isfinite(act.upper)
    if hi.any():
        cons.append(u[np.flatnonzero(hi)] <= act.upper[hi])
    if lo.any():
        cons.append(u[np.flatnonzero(lo)] >= act.lower[lo])
    prob = cp.Problem(cp.Minimize(cp.sum_squares(cp.multiply(p.weights, lam))), cons)
    prob.solve(solver=cp.CLARABEL)
    x = None if lam.value is None else np.array(lam.value)
    return prob.status, x, (None if u.value is None else np.array(u.value)), prob.value


@pytest.mark.parametrize("method", QUADRATIC)
@pytest.mark.parametrize(
    ("seed", "model", "couplings"), [(0, "hard", 0), (1, "hard", 0), (2, "soft", 0), (4, "hard", 2)]
)
def test_synergies_match_cvxpy(seed, model, couplings, method):
    prob, g = _synergy_case(seed, model=model, couplings=couplings)
    assert prob.actuation.n_couplings == couplings
    status, lam, u, value = _cvxpy_actuated(prob, g)
    sol = gf.solve(prob, g, method=method)
    assert status == "optimal"
    if method == "rnn" and not sol.found:
        # the network spends its evaluation budget (50 000) on the soft case: it must say so,
        # never claim an optimum it has not reached
        assert sol.status == "max_iterations", sol.info
        return
    assert sol.found, sol.info
    assert sol.objective == pytest.approx(value, rel=1e-6)
    np.testing.assert_allclose(sol.lam, lam, atol=1e-4 * np.abs(lam).max())
    np.testing.assert_allclose(sol.actuator_forces, u, atol=1e-4 * np.abs(u).max())
    assert sol.certificate.holds
    assert sol.residuals()["equality_residual"] <= 1e-8 * np.abs(sol.joint_torques).max()


def test_synergy_limits_bind_and_are_named():
    # shrink the box until the free optimum's synergy forces leave it
    prob, g = _synergy_case(3)
    act = prob.actuation
    unlimited = gf.Actuation(act.matrix, [-np.inf] * 2, [np.inf] * 2, offset=act.offset)
    free = gf.solve(prob.with_options(actuation=unlimited), g)
    assert free.found
    u = free.actuator_forces
    j = int(np.argmax(np.abs(u)))
    lo, hi = np.full(2, -np.inf), np.full(2, np.inf)
    if u[j] > 0:
        hi[j] = 0.7 * u[j]
    else:
        lo[j] = 0.7 * u[j]
    limited = prob.with_options(actuation=gf.Actuation(act.matrix, lo, hi, offset=act.offset))
    sol = gf.solve(limited, g)
    status, _, _, value = _cvxpy_actuated(limited, g)
    if sol.status == "infeasible":
        assert status == "infeasible" and sol.certificate.holds
        return
    assert sol.found and status == "optimal"
    assert sol.objective == pytest.approx(value, rel=1e-6)
    np.testing.assert_array_equal(sol.certificate.binding_actuators, [j])
    assert sol.actuator_forces[j] == pytest.approx(0.7 * u[j], rel=1e-6)


def test_the_certificate_checks_the_actuation_rows():
    tg = tendon_gripper()
    g = _load(0.6)
    sol = gf.solve(tg.problem, g)
    cert = sol.certificate
    assert cert.holds and cert.equality_multipliers.size == 2
    k = tg.problem.n_joints
    eq = cert.equality_multipliers
    up = np.concatenate([cert.torque_upper_multipliers, cert.actuator_upper_multipliers,
                         np.maximum(eq, 0)])  # fmt: skip
    lo = np.concatenate([cert.torque_lower_multipliers, cert.actuator_lower_multipliers,
                         np.maximum(-eq, 0)])  # fmt: skip
    again = gf.Certificate.from_multipliers(tg.problem, g, sol.lam, cert.equilibrium_multipliers,
                                            lo, up)  # fmt: skip
    assert again.holds
    up[k + 2 :], lo[k + 2 :] = 0.0, 0.0  # without the equality rows' multipliers: no proof
    wrong = gf.Certificate.from_multipliers(tg.problem, g, sol.lam, cert.equilibrium_multipliers,
                                            lo, up)  # fmt: skip
    assert not wrong.holds and max(wrong.dual_residual, wrong.duality_gap) > 1e-3
    # a squeeze 1 % harder keeps the object's equilibrium but not the mechanism's
    squeezed = sol.lam.copy()
    squeezed[[0, 3]] *= 1.01
    bad = gf.Certificate.from_primal(tg.problem, g, squeezed)
    assert not bad.holds and bad.primal_residual > 1e-4
    off = gf.Solution(tg.problem, g, squeezed, "optimal", "test")
    assert not off.check()
    assert off.residuals()["equality_residual"] == pytest.approx(
        np.abs(tg.problem.limit_rows.excess(squeezed)).max()
    )
    assert off.residuals()["equality_residual"] > 1e-4


# ------------------------------------------------------------------ the problem
def test_actuation_needs_a_jacobian_of_matching_width():
    tg = tendon_gripper()
    p = tg.problem
    with pytest.raises(InputError, match="needs a jacobian"):
        gf.ForceProblem(p.grasp, actuation=p.actuation)
    with pytest.raises(DimensionError, match="4 joint rows but the jacobian has 3"):
        gf.ForceProblem(p.grasp, jacobian=p.jacobian[:, :3], actuation=p.actuation)
    with pytest.raises(InputError, match=r"graspforce\.Actuation"):
        gf.ForceProblem(p.grasp, jacobian=p.jacobian, actuation=np.eye(4))
    with pytest.raises(InputError, match="needs a jacobian"):
        gf.ForceProblem.from_matrices(p.G, "hard", 0.5, actuation=p.actuation)


def test_from_matrices_and_with_options_keep_the_actuation():
    tg = tendon_gripper()
    p = tg.problem
    raw = gf.ForceProblem.from_matrices(
        p.G, "hard", 0.5, jacobian=p.jacobian, actuation=p.actuation
    )
    assert raw.actuation is p.actuation
    assert p.with_options(friction_safety=1.1).actuation is p.actuation
    a, b = gf.solve(raw, _load(1.0)), gf.solve(p, _load(1.0))
    np.testing.assert_allclose(a.lam, b.lam, atol=1e-9)
    with pytest.raises(ValueError):
        p.limit_rows.matrix[0, 0] = 1.0  # immutable like the rest of the problem
    assert gf.ForceProblem(p.grasp, jacobian=p.jacobian).limit_rows.n_rows == 4


def test_torque_limits_with_an_actuation_are_extra_rows():
    tg = tendon_gripper()
    p = tg.problem
    # the proximal joints carry l1 n* = 0.1176 N m; a structural limit of 0.1 N m forbids it
    tau1 = 0.08 * tg.grip
    lim = p.with_options(torque_lower=[-1.0] * 4, torque_upper=[0.1, 1.0, 0.1, 1.0])
    sol = gf.solve(lim, _load(0.5))
    assert tau1 > 0.1
    assert sol.status == "infeasible" and sol.certificate.holds
    ok = p.with_options(torque_lower=[-1.0] * 4, torque_upper=[tau1 * (1 + 1e-9), 1.0] * 2)
    sol = gf.solve(ok, _load(0.5))
    assert sol.found
    np.testing.assert_array_equal(sol.certificate.binding_torques, [0, 2])
    assert sol.residuals()["torque_violation"] <= 1e-9


def test_no_actuation_reports_no_actuator_forces():
    rg = random_grasp(0, 3, "hard", binding=True)
    sol = gf.solve(rg.problem, rg.wrench)
    assert sol.actuator_forces is None
    assert sol.certificate.binding_actuators.size == 0
    assert "actuator_violation" not in sol.residuals()


# ------------------------------------------------------------------ a tolerance on the mechanism
#: a posture 0.5 % off the symmetry: the left finger's proximal joint 0.4 mm deeper
OFF = dict(l1_left=0.0804)


def _off_symmetry_grips(e: float) -> tuple[float, float, float, float]:
    """(n_right*, n_left*, least and largest squeeze within the tolerance e) by hand
    (tests/_tendon_gripper.py, with the per-joint rows of ``Actuation.equality_rows``: the
    unreachable torque of finger i at joint j is v_j a_i, |v_j| <= r1 / |r|)."""
    r1, r2, l2, s = 0.01, 0.008, 0.03, -0.05
    stars, lows, highs = [], [], []
    for l1 in (0.08, OFF["l1_left"]):
        D = r1 * l2 - r2 * l1
        star = r1 * s / D
        # per joint |v_j a| <= e with v = (r2, -r1) / |r|: |a| <= e |r| / r1
        half = e * (r1**2 + r2**2) / (abs(D) * max(r1, r2))
        stars.append(star)
        lows.append(star - half)
        highs.append(star + half)
    return stars[0], stars[1], max(lows), min(highs)


@pytest.mark.parametrize("method", DECIDE)
def test_off_the_symmetry_the_exact_mechanism_admits_no_grip(method):
    """Two fingers whose mechanisms fix different squeezes (n_right* != n_left*) for the
    one the object allows: exact equality rows leave no force, and the ray says so."""
    n_r, n_l, _, _ = _off_symmetry_grips(0.0)
    assert abs(n_r - n_l) > 1e-3  # the two grips really differ
    sol = gf.solve(tendon_gripper(**OFF).problem, _load(0.0), method=method)
    assert sol.status == "infeasible"


@pytest.mark.parametrize("method", (*DECIDE, "barrier"))
def test_a_tolerance_on_the_mechanism_admits_the_squeeze_both_fingers_allow(method):
    """With |(N N^T (J^T lambda - tau_0))_j| <= e the exact methods find the least squeeze,
    the hand-computed larger lower end of the two fingers' intervals (barrier, whose
    objective is its own, a squeeze inside both); every relaxed row within e."""
    e = 2e-4  # [N m]: wider than the fingers' mismatch
    n_r, n_l, least, largest = _off_symmetry_grips(e)
    assert min(n_r, n_l) < least < largest < max(n_r, n_l)
    tg = tendon_gripper(**OFF, tolerance=e)
    sol = gf.solve(tg.problem, _load(0.0), method=method)
    assert sol.status == "optimal"
    n = sol.normal_forces
    np.testing.assert_allclose(n[0], n[1], rtol=1e-9)  # one squeeze: the object's balance
    if method == "barrier":
        assert least * (1 - 1e-9) <= n[0] <= largest * (1 + 1e-9)
    else:
        np.testing.assert_allclose(n, [least, least], rtol=1e-6)
        assert sol.certificate.holds
    rows = tg.problem.limit_rows
    part = rows.equalities
    assert part.stop - part.start == 4 and not rows.is_equality.any()  # a row per joint
    residual = rows.values(sol.lam)[part] - 0.5 * (rows.lower[part] + rows.upper[part])
    assert np.all(np.abs(residual) <= e * (1 + 1e-6))
    if method != "barrier":
        assert np.max(np.abs(residual)) > 0.99 * e  # the tolerance is what admits it


def test_a_tolerance_must_be_a_finite_number_at_least_zero():
    A = np.array([[0.01], [0.008]])
    for bad in (-1e-3, float("nan"), float("inf"), "x", True):
        with pytest.raises(InputError, match="tolerance"):
            gf.Actuation(A, [0.0], [1.0], tolerance=bad)
    assert "tolerance 0.001 N m" in repr(gf.Actuation(A, [0.0], [1.0], tolerance=1e-3))


def test_barrier_refuses_equality_rows_by_name():
    tg = tendon_gripper()
    with pytest.raises(InputError, match="'barrier' takes an actuation's actuator limits but not"):
        gf.solve(tg.problem, _load(0.5), method="barrier")


def test_a_method_that_does_not_pose_the_actuation_refuses_it():
    from graspforce.solvers.base import MethodSolver

    class Plain(MethodSolver):  # a method written before actuations (the default)
        name = "plain"

    tg = tendon_gripper()
    with pytest.raises(InputError, match="'plain' does not support an actuation model"):
        Plain(tg.problem)
    Plain(gf.ForceProblem(tg.problem.grasp, jacobian=tg.problem.jacobian))  # no actuation: fine


# ------------------------------------------------------------------ realtime and batches
def test_realtime_kernel_takes_the_actuation_rows_itself():
    # the equality rows go to the compiled kernel as lower == upper pairs: no socp fallback
    tg = tendon_gripper()
    rs = gf.RealtimeSolver(tg.problem)
    for W in (0.0, 0.6, 1.2):
        sol = rs.solve(_load(W))
        assert sol.found and sol.certificate.holds
        np.testing.assert_allclose(sol.normal_forces, [tg.grip] * 2, rtol=1e-7)
    assert rs.solve(_load(1.6)).status == "infeasible"
    assert rs.stats["fallback"] == 0


def test_solve_many_compiles_members_with_an_actuation():
    items, loads = [], []
    for seed in range(3):
        prob, g = _synergy_case(seed)
        items.append(prob)
        loads.append(g)
    tg = tendon_gripper()
    items += [tg.problem, tg.problem]
    loads += [_load(1.0), _load(2.0)]
    res = gf.solve_many(items, np.array(loads))
    assert not res.fallback.any()  # every member on the compiled path
    for i, (p, g) in enumerate(zip(items, loads)):
        ref = gf.solve(p, g)
        assert res.status[i] == ref.status
        if ref.found:
            assert res.objective[i] == pytest.approx(ref.objective, rel=1e-7)
            lam = res.forces_of(i)
            np.testing.assert_allclose(lam, ref.lam, atol=1e-5 * np.abs(ref.lam).max())
            u = res.actuator_forces[i, : p.actuation.n_actuators]
            np.testing.assert_allclose(u, p.actuation.actuator_forces(p.jacobian.T @ lam))


# ------------------------------------------------------------------ the analysis layer
def test_capacity_of_the_tendon_gripper_is_its_friction_on_the_fixed_grip():
    tg = tendon_gripper()
    cap = gf.analysis.capacity(tg.problem, (0, -1, 0))
    assert cap.status == "optimal"
    assert cap.scale == pytest.approx(2 * 0.5 * tg.grip, rel=1e-8)  # W / 2 = mu n*
    assert cap.sliding == (0, 1) and cap.binding_actuators == ()
    tight = tendon_gripper(u_max=tg.tension * (1 + 1e-9))
    cap = gf.analysis.capacity(tight.problem, (0, -1, 0))
    assert cap.binding_actuators == ((0, "upper"), (1, "upper"))


@pytest.mark.parametrize("direction", [(1, 0, 0), (0, 1, 0, 0, 0, 0.01), (0, 0, 1)])
def test_capacity_fully_actuated_equals_the_torque_limits(direction):
    rg = random_grasp(1, 4, "hard", binding=True)
    a = gf.analysis.capacity(rg.problem, direction, base=rg.wrench)
    b = gf.analysis.capacity(_fully_actuated_twin(rg.problem), direction, base=rg.wrench)
    assert a.status == b.status
    if a.status == "optimal":
        assert b.scale == pytest.approx(a.scale, rel=1e-7)
        assert b.binding_actuators == a.binding_torques


def test_an_underactuated_hand_controls_fewer_internal_forces():
    prob, _ = _synergy_case(0)  # 6 joints, 2 synergies, 5 hard contacts: null(G) is 9-D
    plain = gf.ForceProblem(prob.grasp, jacobian=prob.jacobian)
    act = prob.actuation
    full = plain.with_options(actuation=gf.Actuation(np.eye(6), [-1] * 6, [1] * 6))
    c = gf.analysis.controllable_internal_forces
    basis = {name: c(q, 1e4, 10.0) for name, q in (("joints", plain), ("A=I", full),
                                                     ("A=S", prob))}  # fmt: skip
    assert basis["joints"].shape[1] == 6 and basis["A=I"].shape[1] == 6
    assert basis["A=S"].shape[1] == act.n_actuators == 2
    # the synergies' internal forces are among the joints' ones
    B = basis["joints"]
    np.testing.assert_allclose(B @ (B.T @ basis["A=S"]), basis["A=S"], atol=1e-9)


def test_gradients_refuse_an_actuation():
    tg = tendon_gripper()
    with pytest.raises(InputError, match="gradients does not support an actuation"):
        gf.analysis.gradients(tg.problem, _load(0.5))


def _robustness_factors(problem, wrench, **options):
    from graspforce.robustness import robustness

    res = robustness((problem, wrench), samples=64, sigma=0.002, seed=3, workers=1,
                     criteria=("grip", "replan"), **options)  # fmt: skip
    return res.samples.sort_values("sample").reset_index(drop=True)


@pytest.mark.parametrize("seed", [0, 1])
def test_robustness_with_a_fully_actuated_twin_equals_the_torque_limits(seed):
    """A = I with the torque limits as actuator bounds is the same problem: every draw's grip
    and replan factors agree (the actuator rows are the torque rows, through limit_rows)."""
    rg = random_grasp(seed, 4, "hard", binding=True)
    a = _robustness_factors(rg.problem, rg.wrench)
    b = _robustness_factors(_fully_actuated_twin(rg.problem), rg.wrench)
    assert len(a) == len(b) == 64
    for crit in ("grip", "replan"):
        fa, fb = a[f"{crit}_factor"].to_numpy(), b[f"{crit}_factor"].to_numpy()
        np.testing.assert_array_equal(np.isfinite(fa), np.isfinite(fb))
        ok = np.isfinite(fa)
        np.testing.assert_allclose(fb[ok], fa[ok], rtol=1e-6)
    assert np.isfinite(a["grip_factor"]).sum() > 32  # most draws hold at some factor


def test_robustness_of_an_underactuated_gripper_keeps_its_mechanism():
    """The tendon gripper: the mechanism fixes the grip, so on the planned grasp the grip
    factor is 1 (no smaller squeeze is possible); with the mechanism's equality rows left
    out (joints unlimited), the same draws need no more squeeze than with them."""
    from graspforce.robustness.criteria import GripCriterion
    from graspforce.robustness.perturb import GraspModel

    tg = tendon_gripper(u_max=30.0)
    g = _load(0.5)
    sol = gf.solve(tg.problem, g)
    model = GraspModel.from_problem(tg.problem, g)
    assert "actuation held at the planned posture" in model.notes
    crit = GripCriterion(model, sol.normal_forces)
    assert crit.rows_eq.size == 2  # one equality row per finger
    G, J = tg.problem.grasp.grasp_matrix(), tg.problem.jacobian
    mu, tors = np.full(2, 0.5), np.full(2, np.nan)
    s, status = crit.factor(G, J, mu, tors, g)
    assert status == "Solved" and s == pytest.approx(1.0, rel=1e-6)
    free = GripCriterion(GraspModel.from_problem(tg.problem.with_options(actuation=None), g),
                         sol.normal_forces)  # fmt: skip
    res = _robustness_factors(tg.problem, g)
    loose = _robustness_factors(tg.problem.with_options(actuation=None), g)
    both = np.isfinite(res["grip_factor"]) & np.isfinite(loose["grip_factor"])
    assert both.sum() > 10
    assert np.all(loose["grip_factor"][both] <= res["grip_factor"][both] * (1 + 1e-6))
    assert free.rows_eq.size == 0


def test_manipulation_reports_actuator_use_and_names_the_actuation():
    from graspforce.manipulation import _limits, _torque_use

    tg = tendon_gripper(u_max=20.0)
    loads = np.array([_load(0.5), _load(2.0)])
    sols = [gf.solve(tg.problem, g) for g in loads]
    assert [s.found for s in sols] == [True, False]
    use = _torque_use(tg.problem, sols[0].joint_torques[None, :])
    np.testing.assert_allclose(use, [tg.tension / 20.0], rtol=1e-7)  # u* / u_max
    # the load beyond the grip is held once the mechanism is relaxed: the actuation stops it
    np.testing.assert_array_equal(
        _limits(tg.problem, loads, np.array([True, False])), ["", "actuation"]
    )
