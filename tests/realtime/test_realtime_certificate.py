"""The real-time answers' certificates: kernel duals for solve and solve_batch, Farkas rays for
infeasible loads.  The Farkas conditions are checked here from scratch, not by
Certificate.from_ray."""

from __future__ import annotations

import numpy as np
import pytest

import graspforce as gf
from _rt_grasps import random_loads, rt_problem
from graspforce.core.contact import fibonacci_sphere
from graspforce.errors import DimensionError, InputError
from graspforce.realtime import RealtimeSolver

# the real-time kernels compile once per session, before these tests (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("compiled_realtime")


# ------------------------------------------------------------------------------- helpers
def farkas(p: gf.ForceProblem, g: np.ndarray, cert: gf.Certificate) -> tuple[float, float]:
    """(bound b, worst dual-cone violation of z) of the certificate's ray, computed here.

    For every lambda with G lambda = -g in the exact cones, within the torque limits and with
    l_n >= f_min, 0 = y^T (G lambda + g) gives
    b := y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min <= -z^T lambda
    with z = G^T y + J (nu_U - nu_L) - E^T nu_f; z in K* makes the right side <= 0, so b > 0
    proves the load infeasible.
    """
    y = cert.infeasibility_ray
    nu_u, nu_l = cert.torque_upper_multipliers, cert.torque_lower_multipliers
    z = p.G.T @ y
    b = float(y @ g)
    if p.jacobian is not None:
        assert np.all(nu_u >= 0) and np.all(nu_l >= 0)
        z = z + p.jacobian @ (nu_u - nu_l)
        up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
        assert np.all(nu_u[~up] == 0) and np.all(nu_l[~lo] == 0)
        b += -nu_u[up] @ p.torque_upper[up] + nu_l[lo] @ p.torque_lower[lo]
    nu_f = cert.normal_lower_multipliers
    if nu_f.size:
        assert np.all(nu_f >= 0) and np.all(nu_f[p.min_normal == 0] == 0)
        z[p.normal_index] -= nu_f
        b += float(nu_f @ p.min_normal)
    worst = 0.0
    for i, md in enumerate(p.models):
        zi = z[p.offsets[i] : p.offsets[i + 1]]
        mu = p.mu[i]
        if md == "hard":  # dual of |(l_t, l_o)| <= mu l_n:  mu |(z_t, z_o)| <= z_n
            need = mu * np.hypot(zi[1], zi[2])
        else:  # dual of the elliptic cone: sqrt(mu^2 (z_t^2 + z_o^2) + mu_t^2 z_m^2) <= z_n
            need = np.sqrt(mu**2 * (zi[1] ** 2 + zi[2] ** 2) + (p.torsion[i] * zi[3]) ** 2)
        worst = max(worst, need - zi[0])
    return b, worst


def assert_certifies(p, g, cert) -> None:
    """The ray proves that no feasible force smaller than 1e6 |g|_inf exists (z^T lambda >=
    -worst |lambda|_1 bounds |lambda|_1 >= b / worst), and that the certificate says it holds."""
    assert cert is not None and cert.infeasibility_ray is not None
    assert cert.infeasibility_ray.shape == (6,)
    b, worst = farkas(p, g, cert)
    assert b > 0
    assert worst * 1e6 * np.abs(g).max() <= b
    assert cert.holds


def _cup(n: int, mu: float, seed: int, model: str) -> gf.ForceProblem:
    """Contacts on the lower half of a sphere only (normals up), very low friction: loads
    with a downward force are feasible with forces much larger than the load, most others
    are infeasible."""
    rng = np.random.default_rng(seed)
    d = fibonacci_sphere(2 * n) + 0.2 * rng.normal(size=(2 * n, 3))
    d = d[d[:, 2] < -0.1][:n]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    tors = 0.005 if model == "soft" else None
    return gf.ForceProblem(
        gf.Grasp([gf.Contact(0.03 * x, -x, mu=mu, model=model, torsion=tors) for x in d])
    )


def _downward_loads(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    f = np.column_stack([rng.normal(0, 1.0, (n, 2)), -5 + rng.normal(0, 2, n)])
    return np.column_stack([f, rng.normal(0, 0.02, (n, 3))])


def _tight(p: gf.ForceProblem, factor: float) -> gf.ForceProblem:
    return gf.ForceProblem(
        p.grasp, jacobian=p.jacobian, torque_lower=p.torque_lower * factor,
        torque_upper=p.torque_upper * factor, min_normal=p.min_normal,
    )  # fmt: skip


CASES = {
    "low friction": lambda: (_cup(8, 0.002, 1, "soft"), _downward_loads(50, 0)),
    "binding torque limits, hard": lambda: (
        _tight(rt_problem(8, "hard", 41), 0.3),
        random_loads(50, 9),
    ),
    "binding torque limits, soft": lambda: (
        _tight(rt_problem(8, "soft", 41), 0.3),
        random_loads(50, 9),
    ),
    "four hard contacts": lambda: (rt_problem(4, "hard", 3), random_loads(50, 9)),
}


# --------------------------------------------------------------------------- the rays
@pytest.mark.parametrize("case", list(CASES))
def test_infeasible_answers_carry_a_farkas_ray(case):
    p, loads = CASES[case]()
    rt, socp = RealtimeSolver(p), gf.get_solver(p, "socp")
    n = 0
    for g in loads:
        a = rt.solve(g)
        if a.status != "infeasible":
            continue
        b = socp.solve(g)
        assert b.status == "infeasible"
        if a.info["fallback"]:
            continue  # socp's answer, with socp's ray
        n += 1
        assert_certifies(p, g, a.certificate)
        assert_certifies(p, g, b.certificate)  # both certify (rays are not unique here)
    assert n >= 5


def test_outside_range_ray_is_socps():
    """Two hard contacts (rank 5): a load with a moment about their line is outside range(G);
    the Farkas ray is then unique in direction (the left null space of G, one-dimensional),
    and realtime's and socp's agree."""
    p = rt_problem(2, "hard", seed=5, torque_limits=False)
    rt, socp = RealtimeSolver(p), gf.get_solver(p, "socp")
    n = 0
    for g in random_loads(20, 3):
        a, b = rt.solve(g), socp.solve(g)
        assert a.status == b.status == "infeasible"
        assert "range(G)" in a.info["reason"]
        assert_certifies(p, g, a.certificate)
        u, v = a.certificate.infeasibility_ray, b.certificate.infeasibility_ray
        assert u @ v / np.linalg.norm(u) / np.linalg.norm(v) == pytest.approx(1.0, abs=1e-9)
        n += 1
    assert n == 20


def test_a_joint_no_contact_moves_with_limits_excluding_zero():
    """tau_j = 0 always, 0.5 <= tau_j <= 1 required: infeasible for every load; the ray is
    that row's multiplier alone (y = 0)."""
    p = rt_problem(6, "hard", seed=7)
    J = p.jacobian.copy()
    J[:, 0] = 0.0
    lo, up = p.torque_lower.copy(), p.torque_upper.copy()
    lo[0], up[0] = 0.5, 1.0
    q = gf.ForceProblem(p.grasp, jacobian=J, torque_lower=lo, torque_upper=up)
    rt = RealtimeSolver(q)
    for g in random_loads(5, 2):
        sol = rt.solve(g)
        assert sol.status == "infeasible"
        c = sol.certificate
        assert_certifies(q, g, c)
        assert np.all(c.infeasibility_ray == 0) and c.torque_lower_multipliers[0] > 0


def test_the_ray_survives_later_solves():
    """The certificate is built lazily, after the kernel has moved on to other loads."""
    p, loads = CASES["binding torque limits, hard"]()
    rt = RealtimeSolver(p)
    sols = [rt.solve(g) for g in loads]
    bad = [(g, s) for g, s in zip(loads, sols) if s.status == "infeasible"]
    assert bad
    for g, s in bad:
        assert_certifies(p, g, s.certificate)


# ------------------------------------------------------------------------ solve_batch
def _close(a, b, scale, rtol):
    assert np.abs(np.asarray(a) - np.asarray(b)).max(initial=0.0) <= rtol * scale


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_batch_certificates_from_the_kernel_duals(model):
    """solve_batch members: the kernel's duals (the same certificate solve gives on the same
    stream) and socp's multipliers (binding limits and minimum normal forces)."""
    p = rt_problem(15, model, seed=13)
    loads = random_loads(50, 14)
    batch = RealtimeSolver(p).solve_batch(loads)
    single = RealtimeSolver(p)
    socp = gf.get_solver(p, "socp")
    checked = binding = released = 0
    for g, a in zip(loads, batch):
        s = single.solve(g)
        assert a.status == s.status
        if not a.found or a.info["fallback"]:
            continue
        c, cs = a.certificate, s.certificate
        assert c.holds, (c.primal_residual, c.dual_residual, c.duality_gap)
        y, ys = c.equilibrium_multipliers, cs.equilibrium_multipliers
        np.testing.assert_allclose(y, ys, rtol=0, atol=1e-12 * np.abs(ys).max())
        d = socp.solve(g).certificate
        big = max(np.abs(d.equilibrium_multipliers).max(), 1e-300)
        _close(c.equilibrium_multipliers, d.equilibrium_multipliers, big, 1e-4)
        _close(c.torque_upper_multipliers, d.torque_upper_multipliers, big, 1e-4)
        _close(c.torque_lower_multipliers, d.torque_lower_multipliers, big, 1e-4)
        _close(c.normal_lower_multipliers, d.normal_lower_multipliers, big, 1e-4)
        checked += 1
        binding += c.binding_torques.size > 0
        released += bool(np.any(c.normal_lower_multipliers > 1e-6 * big))
    assert checked > 10 and binding > 0 and released > 0


@pytest.mark.parametrize("case", ["low friction", "binding torque limits, hard"])
def test_batch_infeasible_members_carry_the_ray(case):
    """Each infeasible member keeps the ray that proved it (the kernel's stored certificates
    change along the batch), the same one solve gives on the same stream."""
    p, loads = CASES[case]()
    batch = RealtimeSolver(p).solve_batch(loads)
    single = RealtimeSolver(p)
    n = 0
    for g, a in zip(loads, batch):
        s = single.solve(g)
        assert a.status == s.status
        if a.status != "infeasible" or a.info["fallback"]:
            continue
        n += 1
        assert_certifies(p, g, a.certificate)
        np.testing.assert_array_equal(a.certificate.infeasibility_ray,
                                      s.certificate.infeasibility_ray)  # fmt: skip
    assert n >= 5


def test_min_normal_multipliers_hold():
    """With f_min binding, the kernel certificate holds (nu_f from complementarity) and
    matches socp's nu_f."""
    p = rt_problem(8, "hard", seed=41)
    rt, socp = RealtimeSolver(p), gf.get_solver(p, "socp")
    at_min = 0
    for g in random_loads(40, 9):
        a = rt.solve(g)
        if not a.found:
            continue
        c, d = a.certificate, socp.solve(g).certificate
        assert c.holds, (c.primal_residual, c.dual_residual, c.duality_gap)
        big = np.abs(d.equilibrium_multipliers).max()
        _close(c.normal_lower_multipliers, d.normal_lower_multipliers, big, 1e-4)
        at_min += bool(np.any(c.normal_lower_multipliers > 1e-3 * big))
    assert at_min > 5


# ------------------------------------------------------------------- gf.solve(method=...)
def test_gf_solve_realtime_reports_the_certificate():
    """method="realtime" through gf.solve: the certificate like every method's (optimal
    answers hold and give socp's multipliers; infeasible ones carry a ray)."""
    p = rt_problem(8, "soft", seed=41)
    q = _tight(p, 0.3)
    opt = inf = 0
    for g in random_loads(30, 9):
        for prob in (p, q):
            a, b = gf.solve(prob, g, method="realtime"), gf.solve(prob, g, method="socp")
            assert a.status == b.status
            if a.found:
                opt += 1
                c, d = a.certificate, b.certificate
                assert c.holds
                big = np.abs(d.equilibrium_multipliers).max()
                _close(c.equilibrium_multipliers, d.equilibrium_multipliers, big, 1e-4)
                _close(c.torque_upper_multipliers, d.torque_upper_multipliers, big, 1e-4)
            elif a.status == "infeasible":
                inf += 1
                assert_certifies(prob, g, a.certificate)
    assert opt > 10 and inf > 10


# -------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("call", "exc"),
    [
        (lambda rt: rt.warm_start("x"), InputError),
        (lambda rt: rt.warm_start(np.full(rt.multipliers.size, np.nan)), InputError),
        (lambda rt: rt.warm_start(np.zeros(rt.multipliers.size + 1)), DimensionError),
        (lambda rt: rt.solve_batch(np.zeros((2, 6, 1))), DimensionError),
        (lambda rt: rt.solve_batch(True), DimensionError),
        (lambda rt: rt.solve_into(None, np.empty(rt.problem.n_vars)), DimensionError),
        (lambda rt: rt.solve_into(np.zeros(6), [0.0] * rt.problem.n_vars), DimensionError),
    ],
)
def test_bad_input_on_the_realtime_paths(call, exc):
    rt = RealtimeSolver(rt_problem(4, "hard", seed=3))
    with pytest.raises(exc):
        call(rt)


def test_unknown_realtime_option():
    p = rt_problem(4, "hard", seed=3)
    with pytest.raises(InputError, match="allowed: max_iter, fallback"):
        gf.solve(p, np.zeros(6), method="realtime", foo=1)
    with pytest.raises(InputError, match="max_iter"):
        gf.solve(p, np.zeros(6), method="realtime", max_iter=-1)


def test_an_empty_batch_is_empty():
    assert RealtimeSolver(rt_problem(4, "hard", seed=3)).solve_batch(np.zeros((0, 6))) == []


@pytest.mark.parametrize("model", ["hard", "soft"])
def test_paper_sweep_batch_members_all_certify(model):
    """The tripod's load sweep (every 10th load, through solve_batch): every optimal member's
    kernel certificate holds and every infeasible one carries a ray that proves it."""
    sc = gf.scenarios.paper_grasp("tripod", model=model)
    p, loads = sc.problem, gf.scenarios.loads("tripod")[::10]
    sols = RealtimeSolver(p).solve_batch(loads)
    n_inf = 0
    for g, s in zip(loads, sols):
        if s.found:
            assert s.certificate.holds
        else:
            assert s.status == "infeasible"
            n_inf += 1
            assert_certifies(p, g, s.certificate)
    assert n_inf > 0


def test_fast_optimal_solution_has_every_field_of_the_dataclass():
    """optimal_solution bypasses Solution.__init__ for speed: a field added to Solution later
    must be set there too, or this fails."""
    import dataclasses

    from graspforce.realtime.certificate import LazySolution, optimal_solution

    p = gf.ForceProblem(gf.scenarios.paper_grasp("tip", "hard").grasp)
    g = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    lam = np.zeros(p.G.shape[1])
    fast = optimal_solution(p, g, lam, 0.0, 1e-6, 3, lambda: None)
    slow = LazySolution(p, g, lam, "optimal", "realtime", 0.0, 1e-6, 3, {"fallback": False})
    for f in dataclasses.fields(gf.Solution):
        a, b = getattr(fast, f.name), getattr(slow, f.name)
        if isinstance(a, np.ndarray):
            assert np.array_equal(a, b), f.name
        else:
            assert a == b or (a is None and b is None), f.name
