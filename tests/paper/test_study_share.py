"""study/share.py: a value built once per key among processes, and the study's rows unchanged."""

from __future__ import annotations

import multiprocessing as mp

from graspforce.study.share import shared


def _count_builds(directory: str, log: str) -> int:
    def build():
        with open(log, "a") as f:
            f.write("built\n")
        return {"answer": 42}

    return shared(directory, ("k", 1), build)["answer"]


def test_built_once_then_loaded(tmp_path):
    log = tmp_path / "log.txt"
    calls = [_count_builds(str(tmp_path), str(log)) for _ in range(3)]
    assert calls == [42, 42, 42]
    assert log.read_text().count("built") == 1
    # another key is built on its own
    assert shared(str(tmp_path), ("k", 2), lambda: 7) == 7


def test_shared_between_processes(tmp_path):
    log = tmp_path / "log.txt"
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        out = pool.starmap(_count_builds, [(str(tmp_path), str(log))] * 4)
    assert out == [42] * 4
    assert log.read_text().count("built") == 1


def test_no_directory_builds_every_time():
    n = []
    assert shared(None, ("k",), lambda: n.append(1) or len(n)) == 1
    assert shared(None, ("k",), lambda: n.append(1) or len(n)) == 2
