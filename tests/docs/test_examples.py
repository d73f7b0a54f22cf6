"""Every example runs, and writes only where it is told.

The examples run in a fresh clone of this checkout (``git clone`` of the committed HEAD), with
the clone's own package first on the path, from the clone's root, as a user would run them:

- with default arguments: exit 0, and ``git status --porcelain`` of the clone stays empty
  (the default ``--out`` is ``results/NAME``, git-ignored), the files in that folder;
- with ``--out DIR`` outside the clone: the same files land in DIR and no file of the clone
  is created or rewritten, not even an ignored one (``__pycache__``, where Python and numba
  keep their caches, aside).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from _paths import ROOT

#: example -> (default --out folder, the files it writes there); ``mujoco`` marks need MuJoCo
EXAMPLES = [
    pytest.param("quickstart.py", "results/quickstart", ["quickstart.csv"], id="quickstart"),
    pytest.param("carry.py", "results/carry", ["carry.csv"], id="carry"),
    pytest.param(
        "improve_grasp.py", "results/improve_grasp", ["improve_grasp.csv"], id="improve_grasp"
    ),
    pytest.param("paper_grasps.py", "results/paper_grasps", ["cylinder.png"], id="paper_grasps"),
    pytest.param(
        "manipulation.py", "results/manipulation", ["manipulation.png"], id="manipulation"
    ),
    pytest.param(
        "mujoco_hand.py",
        "results/mujoco_hand",
        ["hand16_box.png"],
        id="mujoco_hand",
        marks=pytest.mark.mujoco,
    ),
    pytest.param(
        "hands/build_hands.py",
        "results/hands",
        [f"{hand}_{obj}.xml" for hand in ("gripper3", "hand16") for obj in ("box", "cylinder")],
        id="build_hands",
        marks=pytest.mark.mujoco,
    ),
]
NEEDS_MUJOCO = {"mujoco_hand.py", "hands/build_hands.py"}


def _git(*args: str, cwd: Path) -> str:
    return subprocess.run(
        ["git", *args], cwd=cwd, capture_output=True, text=True, check=True
    ).stdout


def _in_git_checkout(root: Path) -> bool:
    if shutil.which("git") is None or not (root / ".git").exists():
        return False
    try:
        top = _git("rev-parse", "--show-toplevel", cwd=root).strip()
    except subprocess.CalledProcessError:
        return False
    return Path(top).resolve() == root


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """A clone of this checkout's HEAD, shared by the module's tests (one numba compile)."""
    if not _in_git_checkout(ROOT):
        pytest.skip(f"{ROOT} is not a git checkout: the examples are run in a clone of one")
    target = tmp_path_factory.mktemp("examples") / "repo"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(target)], check=True)
    return target


def _status(repo: Path) -> list[str]:
    """``git status --porcelain`` lines: files changed, deleted or new and not ignored."""
    return _git("status", "--porcelain", cwd=repo).splitlines()


def _snapshot(repo: Path) -> dict[str, int]:
    """Every file of the work tree (ignored ones too) -> its modification time [ns], but
    for ``.git`` and the ``__pycache__`` folders (byte-code, numba's kernel cache)."""
    files = {}
    for folder, dirs, names in os.walk(repo):
        dirs[:] = [d for d in dirs if d not in (".git", "__pycache__")]
        for name in names:
            path = Path(folder, name)
            files[str(path.relative_to(repo))] = path.stat().st_mtime_ns
    return files


def _listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []


def _run(repo: Path, script: str, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(repo / "src"), MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, str(repo / "examples" / script), *args],
        cwd=repo,
        env=env,
        capture_output=True,
        text=True,
    )


def _report(proc: subprocess.CompletedProcess) -> str:
    return f"exit {proc.returncode}\nstdout:\n{proc.stdout[-2000:]}\nstderr:\n{proc.stderr[-3000:]}"


@pytest.mark.slow
@pytest.mark.parametrize(("script", "default_out", "files"), EXAMPLES)
def test_example_writes_only_where_told(clone, tmp_path, script, default_out, files):
    if script in NEEDS_MUJOCO:
        pytest.importorskip("mujoco")
    assert _status(clone) == [], "the clone was not clean before this example ran"

    proc = _run(clone, script)
    assert _listing(clone / default_out) == sorted(files), _report(proc)
    for name in files:  # it says where each file went
        assert f"wrote {default_out}/{name}" in proc.stdout, _report(proc)
    assert _status(clone) == [], _report(proc)
    assert proc.returncode == 0, _report(proc)

    before = _snapshot(clone)
    out = tmp_path / "elsewhere"
    proc = _run(clone, script, "--out", str(out))
    assert _listing(out) == sorted(files), _report(proc)
    assert all((out / name).stat().st_size > 0 for name in files)
    after = _snapshot(clone)
    changed = sorted(k for k in after.keys() | before.keys() if after.get(k) != before.get(k))
    assert changed == [], _report(proc)
    assert proc.returncode == 0, _report(proc)
