"""Grasp matrix, decomposition and diagnostics."""

import numpy as np

import graspforce as gf
from _extras import given, settings, st  # hypothesis's, or stand-ins that skip
from graspforce.analysis import diagnostics

floats = st.floats(-1, 1, allow_nan=False)
# positions on a millimetre grid: realistic, and free of near-coincident contacts whose
# G is singular to round-off (where any pseudoinverse is ill-conditioned)
mm = st.integers(-50, 50).map(lambda k: k * 1e-3)


def contact_strategy():
    return st.tuples(
        st.lists(mm, min_size=3, max_size=3),
        st.lists(floats, min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1),
        st.booleans(),
    )


@settings(max_examples=50)
@given(
    st.lists(contact_strategy(), min_size=1, max_size=5),
    st.lists(floats, min_size=3, max_size=3),
    st.randoms(use_true_random=False),
)
def test_grasp_matrix_maps_forces_to_wrench(raw, center, rnd):
    contacts = [
        gf.Contact(p, n, 0.5, model="soft" if soft else "hard", torsion=0.01) for p, n, soft in raw
    ]
    grasp = gf.Grasp(contacts, center=center)
    G = grasp.grasp_matrix()
    lam = np.array([rnd.uniform(-2, 2) for _ in range(G.shape[1])])
    force, moment = np.zeros(3), np.zeros(3)
    k = 0
    for c in contacts:
        f = c.frame @ lam[k : k + 3]
        force += f
        moment += np.cross(c.position - np.array(center), f)
        if c.model == "soft":
            moment += c.frame[:, 0] * lam[k + 3]
        k += c.size
    assert np.allclose(G @ lam, np.concatenate([force, moment]), atol=1e-12)
    # decomposition: G G+ G = G, N orthonormal and in null(G)
    Gp, N = grasp.pseudoinverse(), grasp.null_space()
    assert np.allclose(G @ Gp @ G, G, atol=1e-9)
    assert np.allclose(G @ N, 0, atol=1e-9)
    assert np.allclose(N.T @ N, np.eye(N.shape[1]), atol=1e-9)
    assert N.shape[1] == G.shape[1] - grasp.rank


def antipodal(model="hard"):
    return gf.Grasp(
        [
            gf.Contact([0, -0.01, 0], [0, 1, 0], 0.6, model=model, torsion=0.005),
            gf.Contact([0, 0.01, 0], [0, -1, 0], 0.6, model=model, torsion=0.005),
        ]
    )


def test_two_hard_contacts_rank_five_and_unresisted_axis():
    g = antipodal()
    assert g.rank == 5
    d = g.unresisted_directions()
    assert d.shape == (6, 1)
    assert np.allclose(np.abs(d[:, 0]), [0, 0, 0, 0, 1, 0], atol=1e-12)  # moment about y
    assert diagnostics(g)["force_closure"] is False


def test_soft_antipodal_is_force_closure():
    g = antipodal("soft")
    assert g.rank == 6
    diag = diagnostics(g)
    assert diag["force_closure"] is True and diag["closure_margin"] > 0


def test_same_side_contacts_not_force_closure():
    contacts = [gf.Contact([x, 0, 0], [0, 0, 1], 0.5) for x in (-0.01, 0.0, 0.01)]
    diag = diagnostics(gf.Grasp(contacts))
    assert diag["force_closure"] is False


def test_grasp_keeps_what_was_given():
    cs = [gf.Contact([0, 0, 0.01], [0, 0, -1], 0.5)]
    g = gf.Grasp(cs, center=(0, 0, 0.002))
    assert g.contacts[0] is cs[0]
    assert np.allclose(g.center, [0, 0, 0.002])
    assert g.frames.shape == (1, 3, 3)
