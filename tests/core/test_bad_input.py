"""Every wrong input gets a clear GraspForceError, through the API."""

import numpy as np
import pytest

import graspforce as gf
from graspforce.errors import DimensionError, InputError, UnknownMethodError


def grasp():
    return gf.Grasp(
        [gf.Contact([0, -0.01, 0], [0, 1, 0], 0.6), gf.Contact([0, 0.01, 0], [0, -1, 0], 0.6)]
    )


@pytest.mark.parametrize(
    "wrench, exc, match",
    [
        ([0, 0, -1], DimensionError, "length 6"),
        ([0, 0, np.nan, 0, 0, 0], InputError, "finite"),
        ([0, 0, np.inf, 0, 0, 0], InputError, "finite"),
        ("abc", InputError, "numbers"),
        ([[0] * 6], DimensionError, "1-D"),
    ],
)
def test_bad_wrench(wrench, exc, match):
    with pytest.raises(exc, match=match):
        gf.solve(grasp(), wrench)


def test_jacobian_rows_must_match():
    with pytest.raises(DimensionError, match="6 rows"):
        gf.ForceProblem(grasp(), jacobian=np.zeros((5, 2)))


def test_lower_above_upper():
    with pytest.raises(InputError, match=r"joint\(s\) \[1\]"):
        gf.ForceProblem(
            grasp(), jacobian=np.zeros((6, 2)), torque_lower=[0, 2], torque_upper=[1, 1]
        )


def test_limits_without_jacobian():
    with pytest.raises(InputError, match="jacobian"):
        gf.ForceProblem(grasp(), torque_upper=[1.0])


@pytest.mark.parametrize("eta", [0.5, np.nan])
def test_bad_safety(eta):
    with pytest.raises(InputError, match="friction_safety"):
        gf.ForceProblem(grasp(), friction_safety=eta)


def test_bad_min_normal():
    with pytest.raises(InputError, match="min_normal"):
        gf.ForceProblem(grasp(), min_normal=-1)
    with pytest.raises(DimensionError):
        gf.ForceProblem(grasp(), min_normal=[1, 2, 3])


def test_unknown_method_lists_available():
    with pytest.raises(UnknownMethodError, match=r"available methods: .*socp"):
        gf.solve(grasp(), [0, 0, -1, 0, 0, 0], method="magic")


def test_not_a_problem():
    with pytest.raises(InputError, match="ForceProblem or Grasp"):
        gf.solve("tip", [0] * 6)


def test_from_matrices_checks():
    G = grasp().grasp_matrix()
    with pytest.raises(DimensionError, match="6x"):
        gf.ForceProblem.from_matrices(G[:5], "hard", 0.5)
    with pytest.raises(DimensionError, match="columns"):
        gf.ForceProblem.from_matrices(G, "soft", 0.5, torsion=0.01)
    with pytest.raises(InputError, match="torsion"):
        gf.ForceProblem.from_matrices(np.zeros((6, 8)), "soft", 0.5)
    with pytest.raises(InputError, match="mu"):
        gf.ForceProblem.from_matrices(G, "hard", [0.5, -1])


def test_empty_grasp():
    with pytest.raises(InputError, match="at least one"):
        gf.Grasp([])


def test_problem_arrays_read_only():
    p = gf.ForceProblem(grasp())
    with pytest.raises(ValueError):
        p.G[0, 0] = 1.0


def test_mixed_from_matrices_accepts_missing_hard_torsion_and_with_options():
    soft = gf.Contact([0, 0.01, 0], [0, -1, 0], 0.6, model="soft", torsion=0.005)
    hard = gf.Contact([0, -0.01, 0], [0, 1, 0], 0.6)
    G = gf.Grasp([hard, soft]).grasp_matrix()
    for torsion in ([None, 0.005], [0.0, 0.005], [np.nan, 0.005], 0.005):
        p = gf.ForceProblem.from_matrices(G, ["hard", "soft"], 0.6, torsion=torsion)
        q = p.with_options(friction_safety=1.5)
        assert q.friction_safety == 1.5 and np.isnan(q.torsion[0]) and q.torsion[1] > 0
    with pytest.raises(InputError, match=r"soft contact.*contact\(s\) \[1\]"):
        gf.ForceProblem.from_matrices(G, ["hard", "soft"], 0.6, torsion=[0.005, 0.0])


@pytest.mark.parametrize("bad", ["abc", [1, 2], None])
def test_non_numeric_options(bad):
    with pytest.raises(InputError, match="friction_safety"):
        gf.ForceProblem(grasp(), friction_safety=bad)
    with pytest.raises(InputError, match="torsion_weight"):
        gf.ForceProblem(grasp(), torsion_weight=bad)


def test_huge_load_in_range_is_not_called_outside():
    import warnings

    p = gf.ForceProblem(grasp())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow
        assert not p.outside_range(np.array([0, 0, 1e300, 0, 0, 0]))
        assert p.outside_range(np.array([0, 0, 1e300, 0, 1e300, 0]))
