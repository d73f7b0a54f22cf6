"""Every Python block of README.md runs as written, in order, in one namespace (as a reader
pasting them one after another would), from the repository root. A block whose first line
starts with ``# signature:`` shows a call's shape with the reader's own arrays: it is only
compiled. The MuJoCo block needs the mujoco extra (the test extra installs it)."""

from __future__ import annotations

import re

import pytest

from _paths import ROOT

BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


@pytest.mark.slow
def test_readme_python_blocks_run_in_order(monkeypatch, capsys):
    pytest.importorskip("mujoco")
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    ran = 0
    for k, block in enumerate(BLOCKS):
        code = compile(block, f"README.md, python block {k + 1}", "exec")
        if block.startswith("# signature:"):
            continue
        exec(code, namespace)
        ran += 1
    assert ran >= len(BLOCKS) - 1  # at most one block is a signature only
    assert "optimal" in capsys.readouterr().out
    assert namespace["plan"].held.all() and namespace["res"].held
