"""Issue 27's adversarial inputs: each is refused in one clear line, or computed exactly.

Items: (1) normals that overflow or underflow when squared, (2) keys of mixed types and
integers over 4300 digits, (7) the range check and loaders linear in the number of contacts,
(8) non-regular files, PyYAML's multi-line errors, warnings leaking before the status,
control characters in user text, (9) the sign of the equilibrium multipliers y.
"""

from __future__ import annotations

import os
import re
import tracemalloc
import warnings

import numpy as np
import pytest

import graspforce as gf
from graspforce.cli import main
from graspforce.cli.safe_text import terminal_safe
from graspforce.core.checks import unit_vector
from graspforce.errors import InputError

ONE = "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,-1,0,0,0]\n"
PINCH = (
    "contacts:\n"
    "  - {position: [0, -0.0105, 0], normal: NORMAL, mu: 0.6}\n"
    "  - {position: [0, 0.0105, 0], normal: [0, -1, 0], mu: 0.6}\n"
    "wrench: [0, 0, -0.981, 0, 0, 0]\n"
)


def _run(argv, capsys):
    """(exit code, stdout, stderr) of the CLI in-process, every warning an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# ------------------------------------------------------------------ item 1: normals
@pytest.mark.parametrize("size", [1e-200, 1e-300, 1.0, 1e200, 1e300])
def test_normal_of_any_size_gives_the_unit_frame(size):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = gf.Contact([0, -0.0105, 0], [size, size, 0], mu=0.6)
    ref = gf.Contact([0, -0.0105, 0], [1, 1, 0], mu=0.6)
    np.testing.assert_allclose(c.normal, [2**-0.5, 2**-0.5, 0], rtol=1e-15)
    np.testing.assert_allclose(c.frame, ref.frame, atol=1e-15)
    np.testing.assert_allclose(c.frame.T @ c.frame, np.eye(3), atol=1e-15)


def test_huge_normal_grasp_solves_like_the_unit_one():
    """The issue's silent wrong answer: 'load outside range(G)' from a [0, 0, 0] normal."""
    big = gf.Contact([0, -0.0105, 0], [1e200, 1e200, 0], mu=0.6)
    unit = gf.Contact([0, -0.0105, 0], [1, 1, 0], mu=0.6)
    other = gf.Contact([0, 0.0105, 0], [0, -1, 0], mu=0.6)
    g = [0, 0, -0.981, 0, 0, 0]
    a, b = gf.solve(gf.Grasp([big, other]), g), gf.solve(gf.Grasp([unit, other]), g)
    assert a.status == b.status
    assert gf.Grasp([big, other]).rank == gf.Grasp([unit, other]).rank
    if a.found:
        np.testing.assert_allclose(a.lam, b.lam, atol=1e-12)


@pytest.mark.parametrize("tangent", [[1e-200, 0, 1e-200], [1e250, 0, 1e250], [3e-310, 0, 0]])
def test_tangent_of_any_size(tangent):
    """A tangent only gives a direction; its size (even subnormal ones beside a zero) does not
    matter as long as it has a normal-sized entry; all-subnormal ones are refused."""
    if max(abs(v) for v in tangent) < 2.2e-308:
        with pytest.raises(InputError, match="subnormal"):
            gf.Contact([0, 0, 0], [0, 1, 0], 0.5, tangent=tangent)
        return
    c = gf.Contact([0, 0, 0], [0, 1, 0], 0.5, tangent=tangent)
    ref = gf.Contact([0, 0, 0], [0, 1, 0], 0.5, tangent=np.sign(tangent))
    np.testing.assert_allclose(c.frame, ref.frame, atol=1e-15)


@pytest.mark.parametrize(
    "normal, match",
    [([0, 0, 0], "non-zero"), ([5e-324, 0, 1e-320], "subnormal"), ([1, np.inf, 0], "finite")],
)
def test_degenerate_normals_refused(normal, match):
    with pytest.raises(InputError, match=match):
        gf.Contact([0, 0, 0], normal, 0.5)


def test_unit_vector_is_exact_over_the_double_range():
    rng = np.random.default_rng(0)
    for _ in range(50):
        v = rng.normal(size=3)
        ref = v / np.linalg.norm(v)
        for k in (1e-300, 1e-150, 1e150, 1e300):
            np.testing.assert_allclose(unit_vector("v", v * k), ref, rtol=1e-14, atol=1e-15)


def test_capacity_direction_of_any_size():
    from graspforce.analysis import CapacitySolver

    sc = gf.scenarios.paper_grasp("tip")
    solver = CapacitySolver(sc.problem)
    ref = solver.solve([0, 0, -1, 0, 0, 0])
    assert ref.status == "optimal" and ref.scale > 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for k in (1e-200, 1e200):
            cap = solver.solve([0, 0, -k, 0, 0, 0])  # load = base + t d: t scales as 1/k
            assert cap.status == "optimal"
            assert np.isclose(cap.scale * k, ref.scale, rtol=1e-9), (k, cap.scale, ref.scale)
            np.testing.assert_allclose(cap.load, ref.load, rtol=1e-9, atol=1e-12)


# ----------------------------------------------------- item 2: mixed keys, huge integers
@pytest.mark.parametrize(
    "text",
    [
        ONE + "1: 2\nfoo: 3\n",
        ONE.replace("mu: 1}", "mu: 1, 1: 2, foo: 3}"),
        ONE + "? [1, 2]\n: 3\n",
    ],
)
def test_mixed_key_types_are_one_line(tmp_path, capsys, text):
    f = tmp_path / "k.yaml"
    f.write_text(text)
    code, _, err = _run(["solve", str(f)], capsys)
    assert code == 2
    line = _one_error_line(err)
    assert re.search(r"unknown key|mapping key must be a plain value", line), line


@pytest.mark.parametrize("digits", [400, 4301, 10_000])
@pytest.mark.parametrize("suffix", ["json", "yaml"])
def test_integers_of_any_length_refused_in_one_line(tmp_path, capsys, digits, suffix):
    big = "1" * digits
    f = tmp_path / f"big.{suffix}"
    if suffix == "json":
        f.write_text('{"contacts": [{"position": [0,0,0], "normal": [0,0,1], "mu": 1}], '
                     f'"wrench": [0,0,{big},0,0,0]}}')  # fmt: skip
    else:
        f.write_text(ONE.replace("mu: 1", f"mu: {big}"))
    code, _, err = _run(["solve", str(f)], capsys)
    assert code == 2
    assert "float range" in _one_error_line(err)


def test_huge_integer_through_the_api_is_an_input_error():
    with pytest.raises(InputError, match="float range"):
        gf.Contact([10**400, 0, 0], [0, 0, 1], 0.5)
    with pytest.raises(InputError, match="float range"):
        gf.ForceProblem(gf.Grasp([gf.Contact([0, 0, 0], [0, 0, 1], 0.5)]), min_normal=10**400)


# -------------------------------------------------------------- item 8: messages
def test_non_regular_files_are_named(tmp_path, capsys):
    d = tmp_path / "dir.json"
    d.mkdir()
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    link = tmp_path / "zero.yaml"
    link.symlink_to("/dev/zero")
    for path, kind in ((d, "a directory"), (fifo, "a FIFO"), (link, "a character device")):
        code, _, err = _run(["solve", str(path)], capsys)
        assert code == 2
        line = _one_error_line(err)
        assert kind in line and "not a regular file" in line and "not found" not in line, line
    plain_dir = tmp_path / "grasps"  # no suffix: not taken for a file, still named
    plain_dir.mkdir()
    code, _, err = _run(["solve", str(plain_dir)], capsys)
    assert code == 2 and "is a directory, not a grasp file" in _one_error_line(err)
    missing = tmp_path / "missing.json"
    code, _, err = _run(["solve", str(missing)], capsys)
    assert code == 2 and "not found" in _one_error_line(err)


@pytest.mark.parametrize(
    "text, match",
    [
        ("a: " + "[" * 2000 + "]" * 2000, r"nesting depth \(line 1, column \d+\)"),
        (ONE + "<<: {name: x}\n", r"merge keys .*\(line 4, column 1\)"),
        (ONE + "? [1, 2]\n: 3\n", r"plain value .*\(line 4, column 3\)"),
        (ONE + "---\n" + ONE, r"single document.*\(line 4, column 1\)"),
        (ONE + "name:\n\t- x\n", r"a tab.*\(line 5, column 1\)"),
        (ONE + "name: !!python/object:os.system {}\n", r"tags .*\(line 4, column 7\)"),
        (ONE + "name: !!python/name:os.system ''\n", r"tags .*\(line 4, column 7\)"),
    ],
)
def test_yaml_errors_are_one_line_with_line_and_column(tmp_path, capsys, text, match):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    code, _, err = _run(["solve", str(f)], capsys)
    assert code == 2
    line = _one_error_line(err)
    assert "malformed YAML" in line and re.search(match, line), line


@pytest.mark.parametrize("normal", ["[1.0e+200, 1.0e+200, 0]", "[1.0e-200, 1.0e-200, 0]"])
def test_no_warning_before_the_status(tmp_path, capsys, normal):
    """The issue's normal: exit 0 or 1, no RuntimeWarning (warnings are errors in _run)."""
    f = tmp_path / "n.yaml"
    f.write_text(PINCH.replace("NORMAL", normal))
    code, out, err = _run(["solve", str(f)], capsys)
    ref = tmp_path / "unit.yaml"
    ref.write_text(PINCH.replace("NORMAL", "[1, 1, 0]"))
    ref_code, ref_out, _ = _run(["solve", str(ref)], capsys)
    assert err == "" and code == ref_code
    status = re.search(r"status: (\w+)", out).group(1)
    assert status == re.search(r"status: (\w+)", ref_out).group(1)


@pytest.mark.parametrize("mu", ["5.0e-324", "1.0e-300", "1.0e+300"])
def test_out_of_range_friction_refused_without_warnings(tmp_path, capsys, mu):
    f = tmp_path / "mu.yaml"
    f.write_text(PINCH.replace("NORMAL", "[0, 1, 0]").replace("mu: 0.6}", f"mu: {mu}}}", 1))
    code, out, err = _run(["solve", str(f)], capsys)
    assert code == 2 and out == ""
    assert "friction coefficient mu must be a finite number > 0 in [1e-06, 1e+06]" in (
        _one_error_line(err)
    )


def test_yaml_e_notation_without_dot_is_explained(tmp_path, capsys):
    f = tmp_path / "e.yaml"
    f.write_text(ONE.replace("mu: 1", "mu: 5e-1"))
    code, _, err = _run(["solve", str(f)], capsys)
    assert code == 2 and "with a dot and a sign" in _one_error_line(err)


@pytest.mark.parametrize(
    "name", ["\u202eexe.pdf", "\x1b[2J\x1b[31mred", "two\nlines", "bell\x07", "nul\x00x"]
)
def test_control_characters_in_names_are_escaped(tmp_path, capsys, name):
    import json

    data = {"contacts": [{"position": [0, 0, 0], "normal": [0, 0, 1], "mu": 1}],
            "wrench": [0, 0, -1, 0, 0, 0], "name": name}  # fmt: skip
    f = tmp_path / "n.json"
    f.write_text(json.dumps(data))
    code, out, err = _run(["solve", str(f)], capsys)
    assert code in (0, 1)
    grasp_line = out.splitlines()[0]
    assert grasp_line == "grasp: " + terminal_safe(name)
    assert grasp_line.isprintable()
    # in an error message too (here: the name is quoted by the unknown-key error)
    data[name] = 1
    f.write_text(json.dumps(data))
    code, out, err = _run(["solve", str(f)], capsys)
    assert code == 2 and _one_error_line(err).isprintable()


def test_terminal_safe_keeps_ordinary_text():
    text = "pinch – ручка 把手 😀 [N]"
    assert terminal_safe(text) == text
    assert terminal_safe("a\u202eb\x1bc\u2028d") == "a\\u202eb\\x1bc\\u2028d"
    assert terminal_safe("\ud800") == "\\ud800"  # a lone surrogate would break print()


# ------------------------------------------- one bad value: the same words, API and CLI
@pytest.mark.parametrize(
    "field, value, api",
    [
        ("mu", '"0.6"', lambda: gf.Contact([0, 0, 0], [0, 0, 1], "0.6")),
        ("mu", "true", lambda: gf.Contact([0, 0, 0], [0, 0, 1], True)),
        ("mu", "0.0", lambda: gf.Contact([0, 0, 0], [0, 0, 1], 0.0)),
        ("normal", "[0, 0, 0]", lambda: gf.Contact([0, 0, 0], [0, 0, 0], 1.0)),
        ("position", "[0, null, 0]", lambda: gf.Contact([0, None, 0], [0, 0, 1], 1.0)),
        ("min_normal", "-1", lambda: gf.ForceProblem(_grasp(), min_normal=-1)),
        ("friction_safety", '"2"', lambda: gf.ForceProblem(_grasp(), friction_safety="2")),
        ("wrench", "[0, 0, yes, 0, 0, 0]", lambda: gf.solve(_grasp(), [0, 0, True, 0, 0, 0])),
    ],
)
def test_same_words_through_the_api_and_the_cli(tmp_path, capsys, field, value, api):
    with pytest.raises(InputError) as e:
        api()
    api_message = str(e.value)
    if field in ("mu", "normal", "position"):
        given = {"mu": "1", "normal": "[0,0,1]", "position": "[0,0,0]"}[field]
        text = ONE.replace(f"{field}: {given}", f"{field}: {value}")
    elif field == "wrench":
        text = ONE.replace("wrench: [0,0,-1,0,0,0]", f"wrench: {value}")
    else:
        text = ONE + f"{field}: {value}\n"
    f = tmp_path / "v.yaml"
    f.write_text(text)
    code, _, err = _run(["solve", str(f)], capsys)
    assert code == 2
    line = _one_error_line(err)
    assert line.endswith(api_message), (line, api_message)


def _grasp():
    return gf.Grasp([gf.Contact([0, 0, 0], [0, 0, 1], 1.0)])


# --------------------------------------------------- item 7: linear in the contacts
def _line_grasp_file(path, n):
    """n hard contacts on the x axis (rank 5: no moment about it) and a load with one."""
    import json

    x = np.linspace(-0.05, 0.05, n)
    contacts = [{"position": [float(v), 0.0, 0.0], "normal": [0.0, 1.0 - 2.0 * (i % 2), 0.0],
                 "mu": 0.6} for i, v in enumerate(x)]  # fmt: skip
    path.write_text(json.dumps({"contacts": contacts, "wrench": [0, 0, -1, 1, 0, 0]}))


def test_large_grasp_memory_is_linear(tmp_path, capsys):
    """Peak traced memory of the CLI's parse and range check per contact does not grow with
    the number of contacts (an m x m or m^2 step would multiply it by 4 here)."""
    from graspforce.io.gripfile import load_grasp_file

    per_contact = []
    for n in (2_000, 8_000):
        f = tmp_path / f"line{n}.json"
        _line_grasp_file(f, n)
        tracemalloc.start()
        try:
            gfile = load_grasp_file(f)
            assert gfile.problem.outside_range(gfile.wrench)
            assert gfile.problem.rank == 5
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        per_contact.append(peak / n)
    assert per_contact[1] < 1.5 * per_contact[0], per_contact


@pytest.mark.parametrize("mu", ["[0.5, 0.6]", "[0.5]", "[[0.5]]", "{a: 1}"])
def test_a_list_where_one_number_belongs(tmp_path, capsys, mu):
    """One contact's mu given as a list beside plain ones: the one-pass loader must not
    build a ragged array (a ValueError traceback); the API's words name the contact."""
    f = tmp_path / "m.yaml"
    f.write_text(
        ONE.replace("mu: 1}", f"mu: {mu}}}\n  - {{position: [0,0,1], normal: [0,0,-1], mu: 1}}")
    )
    code, _, err = _run(["solve", str(f)], capsys)
    assert code == 2
    assert "contact 1: friction coefficient mu must be" in _one_error_line(err)


def test_vectorised_loader_matches_the_api(tmp_path):
    """The loader's one-pass contacts equal those the API builds one by one."""
    import json

    from graspforce.io.gripfile import load_grasp_file

    rng = np.random.default_rng(3)
    raw = []
    for i in range(40):
        c = {"position": rng.normal(size=3).tolist(), "normal": (rng.normal(size=3) * 10.0 **
             rng.integers(-200, 200)).tolist(), "mu": float(rng.uniform(0.1, 1))}  # fmt: skip
        if i % 3 == 0:
            c.update(model="soft", torsion=0.01)
        if i % 4 == 0:
            c["tangent"] = rng.normal(size=3).tolist()
        raw.append(c)
    f = tmp_path / "r.json"
    f.write_text(json.dumps({"contacts": raw, "wrench": [0, 0, -1, 0, 0, 0]}))
    loaded = load_grasp_file(f).problem.grasp
    api = gf.Grasp([gf.Contact(**c) for c in raw])
    np.testing.assert_array_equal(loaded.grasp_matrix(), api.grasp_matrix())
    for a, b in zip(loaded.contacts, api.contacts, strict=True):
        assert (a.model, a.mu, a.torsion) == (b.model, b.mu, b.torsion)
        np.testing.assert_array_equal(a.frame, b.frame)
        np.testing.assert_array_equal(a.normal, b.normal)
        assert not a.frame.flags.writeable and not a.position.flags.writeable


# ---------------------------------------------------- item 9: the sign of y
def _readme_pinch():
    thumb = gf.Contact([0, -0.0105, 0], [0, 1, 0], mu=0.6)
    index = gf.Contact([0, 0.0105, 0], [0, -1, 0], mu=0.6, model="soft", torsion=0.005)
    return gf.ForceProblem(gf.Grasp([thumb, index]), min_normal=0.1, friction_safety=1.2)


def _tripod(model):
    sc = gf.scenarios.paper_grasp("tripod", model=model)
    return sc.problem, np.asarray(sc.weight, dtype=float)


@pytest.mark.parametrize("case", ["readme", "readme-no-margins", "tripod:hard", "tripod:soft"])
def test_equilibrium_multipliers_are_d_objective_d_g(case):
    """y = d f*/d g, not d f*/d(-g).  The optimal objective f*(g) is convex in the load, and y
    is a subgradient: backward <= y . d <= forward one-sided differences along every direction
    d inside range(G) (a minimum normal force that binds on one side makes kinks), and where
    both sides agree (along the load itself) y . d equals the derivative."""
    if case.startswith("readme"):
        p, g = _readme_pinch(), np.array([0, 0, -0.981, 0, 0, 0])
        if case.endswith("no-margins"):
            p = gf.ForceProblem(p.grasp)
    else:
        p, g = _tripod(case.split(":")[1])
    sol = gf.solve(p, g)
    assert sol.status == "optimal" and sol.certificate.holds
    y = sol.certificate.equilibrium_multipliers
    f0 = sol.objective
    h = 1e-5 * float(np.abs(g).max())
    inside = np.linalg.svd(p.G, full_matrices=False)[0][:, : p.rank]  # range(G), orthonormal
    along_load = g / np.linalg.norm(g)
    for d in [*inside.T, along_load]:
        up, down = gf.solve(p, g + h * d), gf.solve(p, g - h * d)
        assert up.status == down.status == "optimal"
        forward, backward = (up.objective - f0) / h, (f0 - down.objective) / h
        tol = 1e-4 * (1.0 + abs(forward) + abs(backward))
        assert backward - tol <= y @ d <= forward + tol, (d, backward, y @ d, forward)
    assert np.isclose(forward, backward, rtol=1e-3)  # smooth along the load ...
    assert np.isclose(y @ along_load, forward, rtol=1e-3), (y @ along_load, forward)  # ... = y . d
    assert abs(y @ along_load) > 0.1 * f0 / np.linalg.norm(g)  # a sign error could not pass


@pytest.mark.parametrize("where", ["position", "center"])
def test_coordinates_beyond_a_thousand_kilometres_are_refused(where):
    """A moment arm of 1e300 m squares past the double range: refused, naming the bound."""
    far = [0.0, 0.0, 1e300]
    with pytest.raises(InputError, match=r"within \+/-1e\+06 m"):
        if where == "position":
            gf.Contact(far, [0, 0, 1], mu=0.5)
        else:
            gf.Grasp([gf.Contact([0, 0, 0], [0, 0, 1], mu=0.5)], center=far)
