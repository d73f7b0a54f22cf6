"""Property test of the grasp-file path: random YAML and JSON trees through ``graspforce solve``.

Whatever the file holds (keys of mixed types, integers of thousands of digits, deep nesting,
YAML's odd scalars and tags, text with control characters, near-valid grasps with wrong
values), the command line ends with exit 0, 1 or 2; on 2, exactly one printable line on
stderr and no traceback; no warning escapes (warnings are errors here); each file within a
bounded time (hypothesis deadline) and memory (tracemalloc peak).
"""

from __future__ import annotations

import contextlib
import io
import json
import tempfile
import tracemalloc
import warnings
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspforce.cli import main


class Raw(str):
    """A fragment written into the file as is (a YAML plain scalar, a huge integer...)."""


CONTROL_TEXT = st.text(
    alphabet=st.sampled_from([*"ab é😀", "\x1b", "\u202e", "\n", "\t", "\x00", "\x7f",
                              "\u2028", "\x85", '"', "\\", ":", "#", "'"]),
    max_size=12,
)  # fmt: skip
HUGE_INT = st.integers(300, 12_000).map(lambda n: Raw("1" * n))
YAML_ODDITIES = st.sampled_from([
    "yes", "no", "on", "~", "null", ".inf", "-.inf", ".nan", "1e-3", "1.0e200", "1.0e+200",
    "5.0e-324", "0x1F", "0o17", "1_000", "1:2:3", "2001-12-14", "!!python/object:os.system {}",
    "!!binary aGVsbG8=", "!!float 1e-3", "!!str 0.5", "&a 1", "*a", "<<", "? [1, 2]", "|\n  x",
    "!!set {a, b}", "!!omap [a: 1]", "[" * 40 + "]" * 40, "{" * 3 + "}" * 3, "'", '"\\ud800"',
]).map(Raw)  # fmt: skip
NUMBER = st.one_of(
    st.integers(-(10**6), 10**6),
    st.integers(-(10**400), 10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e-320, 5e-324, 1e300, -1e300, 1e200, 0.6, 1.0]),
    HUGE_INT,
)
SCALAR = st.one_of(NUMBER, st.booleans(), st.none(), CONTROL_TEXT, YAML_ODDITIES)
KEY = st.one_of(CONTROL_TEXT, st.integers(-5, 5), st.booleans(), st.none(), st.floats(0, 1),
                st.sampled_from(["contacts", "wrench", "mu", "name", "position"]))  # fmt: skip
TREE = st.recursive(
    SCALAR,
    lambda kids: st.one_of(st.lists(kids, max_size=4), st.dictionaries(KEY, kids, max_size=4)),
    max_leaves=20,
)
# near-valid grasps, so that most files reach the contact, problem and solver checks: sane
# values most of the time, an odd one now and then


def mostly(common, rare, tenths: int = 8):
    """``common`` in ``tenths`` out of 10 draws, else ``rare``."""
    return st.integers(0, 9).flatmap(lambda i: common if i < tenths else rare)


GOOD = st.one_of(st.floats(-1, 1, allow_subnormal=False), st.integers(-2, 2))
VALUE = mostly(GOOD, st.one_of(NUMBER, SCALAR))
VECTOR3 = mostly(
    st.lists(GOOD, min_size=3, max_size=3),
    st.one_of(st.lists(VALUE, min_size=3, max_size=3), TREE),
)
CONTACT = st.fixed_dictionaries(
    {
        "position": VECTOR3,
        "normal": VECTOR3,
        "mu": mostly(st.floats(0.1, 1.5), st.one_of(VALUE, VECTOR3, TREE)),
    },
    optional={
        "model": st.sampled_from(["hard", "soft", "soft", "rubber", 1, None]),
        "torsion": mostly(st.floats(1e-3, 1e-2), st.one_of(VALUE, VECTOR3, TREE)),
        "tangent": VECTOR3,
    },
)
EXTRA_KEYS = st.dictionaries(KEY, VALUE, min_size=2, max_size=3)  # typos, keys of any type
CONTACT = mostly(CONTACT, st.one_of(st.builds(lambda c, x: {**c, **x}, CONTACT, EXTRA_KEYS),
                                    SCALAR), 9)  # fmt: skip
GRASP = st.fixed_dictionaries(
    {"contacts": mostly(st.lists(CONTACT, min_size=1, max_size=4), TREE, 9),
     "wrench": mostly(st.lists(GOOD, min_size=6, max_size=6),
                      st.one_of(st.lists(VALUE, min_size=6, max_size=6), TREE))},
    optional={"name": mostly(CONTROL_TEXT, TREE), "center": VECTOR3,
              "min_normal": VALUE, "friction_safety": mostly(st.floats(1, 2), VALUE),
              "method": st.sampled_from(["socp", "socp", "no-such-method", 3, None]),
              "torque_lower": TREE, "jacobian": TREE},
)  # fmt: skip
GRASP = mostly(GRASP, st.builds(lambda g, x: {**g, **x}, GRASP, EXTRA_KEYS), 6)
DOCUMENT = mostly(GRASP, TREE)


def _json_text(obj) -> str:
    """JSON of any tree: keys as strings (JSON's rule), Raw fragments written out as they are
    (so JSON gets integers of 10^4 digits and invalid tokens too)."""
    if isinstance(obj, Raw):
        return str(obj)
    if isinstance(obj, dict):
        return (
            "{" + ", ".join(f"{json.dumps(str(k))}: {_json_text(v)}" for k, v in obj.items()) + "}"
        )
    if isinstance(obj, list):
        return "[" + ", ".join(_json_text(v) for v in obj) + "]"
    if isinstance(obj, float) and obj != obj:
        return "NaN"
    return json.dumps(obj)  # inf -> Infinity: refused as non-standard


def _yaml_text(obj, indent: int = 0) -> str:
    """Block-style YAML of any tree; scalars as JSON (valid YAML) or Raw fragments as is."""
    pad = "  " * indent
    if isinstance(obj, dict) and obj:
        lines = []
        for k, v in obj.items():
            key = _yaml_scalar(k)
            if isinstance(v, (dict, list)) and v:
                lines.append(f"{pad}{key}:\n{_yaml_text(v, indent + 1)}")
            else:
                lines.append(f"{pad}{key}: {_yaml_scalar(v)}")
        return "\n".join(lines)
    if isinstance(obj, list) and obj:
        lines = []
        for v in obj:
            if isinstance(v, (dict, list)) and v:
                lines.append(f"{pad}-\n{_yaml_text(v, indent + 1)}")
            else:
                lines.append(f"{pad}- {_yaml_scalar(v)}")
        return "\n".join(lines)
    return pad + _yaml_scalar(obj)


def _yaml_scalar(v) -> str:
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, dict):
        return "{}"
    if isinstance(v, list):
        return "[]"
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return ".nan" if v != v else (".inf" if v == float("inf") else
                                      "-.inf" if v == float("-inf") else repr(v))  # fmt: skip
    # characters as they are: YAML refuses JSON's surrogate-pair escapes of emoji
    return json.dumps(v, ensure_ascii=False)


def _solve(path: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a warning leaking before the status fails
            try:
                code = main(["solve", str(path)])
            except SystemExit as e:  # argparse
                code = e.code
    return code, out.getvalue(), err.getvalue()


@settings(
    max_examples=100,
    deadline=5000,  # [ms] per file
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(document=DOCUMENT, fmt=st.sampled_from(["json", "yaml"]))
def test_any_file_gives_an_exit_code_and_at_most_one_error_line(document, fmt):
    text = _json_text(document) if fmt == "json" else _yaml_text(document) + "\n"
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"grasp.{fmt}"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        tracemalloc.start()
        try:
            code, out, err = _solve(path)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in err
    if code == 2:
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("graspforce solve: error: "), err
        assert lines[0].isprintable(), lines[0]
    else:
        assert err == "", err
        assert out.startswith("grasp") and out.splitlines()[0].isprintable(), out
    assert peak < 64e6, f"peak {peak / 1e6:.0f} MB"  # [bytes] files here are < 100 kB
