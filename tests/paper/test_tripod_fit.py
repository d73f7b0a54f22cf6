"""The coplanar tripod against Table 9's n and o columns (docs/fidelity.md, "The fit at
mu = 2"): the claims the section makes, recomputed at its committed points."""

import importlib.util

import numpy as np
import pytest

import graspforce as gf
from _paths import BENCHMARKS


def _load(name: str):
    """The benchmark script benchmarks/<name>.py as a module."""
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


F = _load("tripod_fit")
#: the committed best points of docs/fidelity.md (single load: index and middle angles from
#: the thumb's [deg], the total load's elevation and azimuth [rad])
HAND_BEST = (81.018, 170.804, 0.12, 0.285)  # --fit all --hand
SPLIT_BEST = (226.031, 305.057, -0.342, 0.855)  # --fit lp1020 (LP-4 held out)
MIDDLE_O_LP4 = F.KEYS.index((2, 2, 0))


def _factors(x):
    return 2 ** np.abs(F.log2_residuals(x, "single", ref="nonlinear"))


def test_single_load_parameters_cover_the_family():
    """Every ratio is unchanged by scaling the load and by turning the pads and the load
    together about the axis, so (two spacings, the load's direction) is every coplanar
    layout at every single load: the 4-parameter search is over the whole family."""
    th, w = F.single_load(HAND_BEST)
    base = F.cells_at(F.problem(th), w)
    turn = np.radians(37.0)
    rot = np.array([[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]])
    w2 = w.copy()
    w2[:3] = 3.7 * rot @ w[:3]
    moved = F.cells_at(F.problem(np.array(th) + 37.0), w2)
    assert np.allclose(moved, base, rtol=1e-5, atol=1e-9)


def test_coplanar_lp_moves_no_t_and_the_o_differences_sum_to_zero():
    """null(G) of the coplanar layout: no t component, and the axial moment row makes the
    o components of lambda_LP - lambda_nl sum to zero (every o = the pad's in-plane
    tangent at radius r), whatever the load."""
    th, w = F.single_load(SPLIT_BEST)
    pb = F.problem(th)
    ref = np.asarray(gf.solve(pb, w, method="nonlinear").forces)
    for s in F.LP:
        d = np.asarray(gf.solve(pb, w, method="linear", segments=s).forces) - ref
        assert np.abs(d[:, 1]).max() < 1e-7 * np.abs(ref).max()
        assert abs(d[:, 2].sum()) < 1e-7 * np.abs(ref).max()
        assert np.abs(d[:, [0, 2]]).max() > 1e-3 * np.abs(ref).max()  # n and o do move


def test_best_single_load_misses_the_target_at_the_middle_o_lp4_cell():
    """The committed claim: the best coplanar layout and load at mu = 2 (the paper's) is a
    factor 3.41 off, at the middle's o column under LP-4, where LP-4 sets the middle's o to
    zero (a 100 % cell against the paper's 340.6 %); the other 17 cells are within 3.1."""
    f = _factors(HAND_BEST)
    assert np.argmax(f) == MIDDLE_O_LP4
    assert f.max() == pytest.approx(340.6 / 100.0, rel=0.01)
    assert np.delete(f, MIDDLE_O_LP4).max() < 3.1
    th, w = F.single_load(HAND_BEST)
    lp4 = np.asarray(gf.solve(F.problem(th), w, method="linear", segments=4).forces)
    assert abs(lp4[2, 2]) < 1e-6 * np.abs(lp4).max()


def test_fit_on_lp10_lp20_and_its_held_out_lp4_cells():
    """Fitted on the 12 LP-10/LP-20 cells: a factor 2.66 (the middle's o, which LP-10 and
    LP-20 move alike while the paper's 71.3 % and 10.6 % differ 6.7x); held out LP-4:
    a factor 3.41."""
    f = _factors(SPLIT_BEST)
    fitted = F.fitted_mask("lp1020")
    assert f[fitted].max() == pytest.approx(2.66, rel=0.02)
    assert f[~fitted].max() == pytest.approx(3.41, rel=0.02)
    middle_o = [F.KEYS.index((2, 2, j)) for j in (1, 2)]
    v = F.cells(SPLIT_BEST, "single", ref="nonlinear")[middle_o]
    assert v[0] == pytest.approx(v[1], rel=1e-6)


def test_lp4_vertex_has_an_o_at_zero_or_every_contact_on_a_face():
    """The calculation behind the 3.41 bound: LP-4's cone is |l_t| + |l_o| <= mu l_n; with
    the three l_t fixed and nonzero, its vertex (<= 6 of 12 edge weights nonzero) either
    sets some l_o to exactly 0 (type A: that o cell is 100 %) or puts every contact on a
    face of its square with no slack (type B). Checked on a seeded sample of the family."""
    rng = np.random.default_rng(11)
    kinds = set()
    for _ in range(40):
        x = (rng.uniform(1, 359), rng.uniform(1, 359), rng.uniform(-1.3, 1.3), rng.uniform(-3, 3))
        th, w = F.single_load(x)
        pb = F.problem(th)
        sol = gf.solve(pb, w, method="linear", segments=4)
        if sol.status != "optimal":
            continue
        lam = np.asarray(sol.forces)
        scale = np.abs(lam).max()
        assert np.abs(lam[:, 1]).min() > 1e-6 * scale  # every l_t nonzero
        zero_o = np.abs(lam[:, 2]) < 1e-7 * scale
        slack = F.MU * lam[:, 0] - np.abs(lam[:, 1]) - np.abs(lam[:, 2])
        if zero_o.any():
            kinds.add("A")
            ref = np.asarray(gf.solve(pb, w, method="nonlinear").forces)
            i = int(np.argmax(zero_o))
            assert 100 * abs(lam[i, 2] - ref[i, 2]) / abs(ref[i, 2]) == pytest.approx(100.0)
        else:
            kinds.add("B")
            assert np.abs(slack).max() < 1e-7 * scale
    assert kinds == {"A", "B"}  # the sample meets both types


B = _load("tripod_bound")
#: docs/fidelity.md's type-B point where LP-4's six cells are met (``tripod_bound.py``:
#: as (index - thumb, middle - thumb [deg], polar angle, azimuth [rad]) of
#: (o_1, o_2, F_z) under the reference's active set {middle}, LP-4 o-signs (+, -, -))
LP4_MET = (270.3795, 129.8113, 0.7453, -0.7776)


def test_type_b_closed_forms_match_the_solvers():
    """The reference of eq. 12 from its KKT system per active set of cones, and LP-4's
    type-B vertex from mu n_i = tau_i + s_i o_i with its multipliers' signs, against
    ``method="socp"`` and HiGHS at the loads of a seeded sample."""
    e_ref, e_lp, n_all, n_b = B.check(12, seed=4)
    assert n_b >= 2 and n_all > n_b  # both LP-4 types met
    assert e_ref < 1e-4
    assert e_lp < 1e-9


def test_lp4_six_cells_are_met_at_a_type_b_load():
    """No bound from LP-4's cells alone: at this type-B load the six LP-4 cells are within
    a factor 1.2 of the paper's (the library's solvers), while LP-10/20 miss by far more."""
    v, lam = B.solver_cells(LP4_MET)
    f = 2 ** np.abs(np.log2(v / F.PAPER))
    lp4 = np.array([j == 0 for _, _, j in F.KEYS])
    assert f[lp4].max() < 1.2
    assert f[~lp4].max() > 2.0
    scale = np.abs(lam).max()
    assert np.abs(lam[:, 2]).min() > 1e-3 * scale  # type B: no o at zero ...
    face = F.MU * lam[:, 0] - np.abs(lam[:, 1]) - np.abs(lam[:, 2])
    assert np.abs(face).max() < 1e-7 * scale  # ... and every contact on a face
