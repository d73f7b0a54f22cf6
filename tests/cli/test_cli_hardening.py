"""The command line never breaks: hostile or odd input gets exit 2 and one clear line, at once.

Each case of issue 16 ("A CLI that never breaks") is one test: exit code, message, no
traceback, and bounded time/memory (subprocess timeouts, tracemalloc peaks; bounds, not timings).
"""

import os
import re
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
import yaml

from _paths import ROOT
from graspforce.cli import main
from graspforce.cli.common import MAX_SEGMENTS
from graspforce.io import textload

ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src")}

ONE = "contacts:\n  - {position: [0,0,0], normal: [0,0,1], mu: 1}\nwrench: [0,0,-1,0,0,0]\n"

# 9 levels of 9-fold aliases: 9**9 = 387 million strings if expanded (~800 bytes of text)
BOMB = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{','.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8)
)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _fails(argv, capsys, match):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert "Traceback" not in err
    return err


def test_billion_laughs_refused_at_once(tmp_path, capsys):
    f = _write(tmp_path, "bomb.yaml", BOMB + ONE.replace("contacts", "extra_contacts", 0))
    tracemalloc.start()
    try:
        _fails(["solve", f], capsys, r"aliases .* not allowed")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20e6  # bytes: the aliases were never expanded


def test_billion_laughs_subprocess_bounded():
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "bomb.yaml"
        f.write_text(BOMB)
        r = subprocess.run(
            [sys.executable, "-m", "graspforce", "solve", str(f)],
            capture_output=True, text=True, timeout=120, env=ENV,
        )  # fmt: skip
    assert r.returncode == 2 and "alias" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("suffix", ["yaml", "json"])
def test_integer_beyond_float_range(tmp_path, capsys, suffix):
    big = "1" + "0" * 400
    text = (
        f"contacts:\n  - {{position: [0,0,0], normal: [0,0,1], mu: {big}}}\nwrench: [0,0,-1,0,0,0]"
        if suffix == "yaml"
        else '{"contacts": [{"position": [0,0,0], "normal": [0,0,1], "mu": 1}], '
        f'"wrench": [0,0,{big},0,0,0]}}'
    )
    err = _fails(["solve", _write(tmp_path, f"big.{suffix}", text)], capsys, "float range")
    assert "OverflowError" not in err


def test_broken_pipe_no_traceback():
    r = subprocess.run(
        f"{sys.executable} -m graspforce solve tip --json | head -1",
        shell=True, capture_output=True, text=True, timeout=120, env=ENV,
    )  # fmt: skip
    assert r.stdout.strip() == "{"
    assert "Traceback" not in r.stderr and "BrokenPipe" not in r.stderr, r.stderr


@pytest.mark.parametrize(
    "name, text",
    [
        ("dup.yaml", ONE + "wrench: [0,0,-2,0,0,0]\n"),
        ("dup.json", '{"contacts": [{"position": [0,0,0], "normal": [0,0,1], "mu": 1, "mu": 2}],'
                     ' "wrench": [0,0,-1,0,0,0]}'),
    ],
)  # fmt: skip
def test_duplicate_keys_refused(tmp_path, capsys, name, text):
    _fails(["solve", _write(tmp_path, name, text)], capsys, "duplicate key '(wrench|mu)'")


@pytest.mark.parametrize("value, kind", [("true", "bool"), ('"0.6"', "str"), ("yes", "bool")])
def test_booleans_and_strings_are_not_numbers(tmp_path, capsys, value, kind):
    text = ONE.replace("mu: 1", f"mu: {value}")
    f = _write(tmp_path, "b.yaml", text)
    _fails(["solve", f], capsys, f"contact 1: friction coefficient mu .*{kind}")
    text = ONE.replace("wrench: [0,0,-1,", f"wrench: [0,0,{value},")
    _fails(["solve", _write(tmp_path, "w.yaml", text)], capsys, f"wrench .*{kind}")


def test_json_errors_are_json_errors(tmp_path, capsys):
    deep = '{"contacts": ' + "[" * 100_000 + "]" * 100_000 + ', "wrench": [0,0,0,0,0,0]}'
    err = _fails(["solve", _write(tmp_path, "deep.json", deep)], capsys, "malformed JSON")
    assert "YAML" not in err
    _fails(["solve", _write(tmp_path, "nan.json", '{"a": NaN}')], capsys, "malformed JSON.*NaN")
    _fails(["solve", _write(tmp_path, "bad.json", '{"a": [1,}')], capsys, "malformed JSON")
    _fails(["solve", _write(tmp_path, "deep.yaml", "a: " + "[" * 50 + "]" * 50)], capsys,
           "malformed YAML.*nesting")  # fmt: skip


def test_contacts_numbered_from_1_in_errors(tmp_path, capsys):
    text = ONE + "  - {position: [0,0,1], normal: [0,0,-1], mu: -1}\n"
    text = text.replace("wrench: [0,0,-1,0,0,0]\n", "") + "wrench: [0,0,-1,0,0,0]\n"
    _fails(["solve", _write(tmp_path, "c.yaml", text)], capsys, "contact 2")


def test_input_size_limit_and_c_loader(tmp_path, capsys, monkeypatch):
    for name, limit in (("huge.yaml", textload.MAX_YAML_BYTES),
                        ("huge.json", textload.MAX_JSON_BYTES)):  # fmt: skip
        f = tmp_path / name
        with open(f, "wb") as fh:
            fh.truncate(limit + 1)  # sparse: costs no disk
        _fails(["solve", str(f)], capsys, "larger than the .* MiB")
    _, loader = textload._yaml_loader()
    if yaml.__with_libyaml__:
        assert issubclass(loader, yaml.CSafeLoader)


def test_segments_bounded(capsys):
    with pytest.raises(SystemExit) as e:
        main(["solve", "tip", "--method", "linear", "--segments", "100000"])
    assert e.value.code == 2
    assert f"between 3 and {MAX_SEGMENTS}" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["compare", "tip", "--segments", "4,100000"])
    assert "between 3" in capsys.readouterr().err


def test_study_help_documents_workers_0(capsys):
    with pytest.raises(SystemExit):
        main(["study", "--help"])
    assert "0 = one per CPU core" in " ".join(capsys.readouterr().out.split())


def test_readme_snippet_prints_when_run_as_a_script(capsys):
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    first = block.split("\nsc = ")[0]  # the two-contact part (the rest compiles the kernel)
    exec(compile(first, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert out.startswith("optimal")


def test_robustness_samples_bounded(tmp_path, capsys):
    big = "1" + "0" * 30
    _fails(["robustness", "tip", "--samples", big, "--out", str(tmp_path)], capsys,
           "more than --max-samples")  # fmt: skip


def test_progress_bar_follows_expected_work(capsys):
    from graspforce.parallel import map_chunks

    out = map_chunks(abs, [-3, 4, -5], weights=[10.0, 1.0, 1.0], progress=False)
    assert out == [3, 4, 5]
    from graspforce.errors import InputError

    with pytest.raises(InputError, match="weights"):
        map_chunks(abs, [1, 2], weights=[1.0])
