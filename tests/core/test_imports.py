"""The package's imports form no cycle: walked from the source with ast.

Every import statement counts, also those inside functions (a lazy import is still a
dependency); ``if TYPE_CHECKING:`` blocks do not (they never run).  ``from X import name``
is an edge to the module X.name when that is a module of the package, else to X.
"""

from __future__ import annotations

import ast
from pathlib import Path

import graspforce

ROOT = Path(graspforce.__file__).parent
PKG = "graspforce"


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = [PKG, *rel.parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST):
    """Import nodes outside ``if TYPE_CHECKING:`` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def _edges(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in _imports(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            targets = [f"{target}.{a.name}" if f"{target}.{a.name}" in modules else target
                       for a in node.names]  # fmt: skip
        out |= {t for t in targets if t in modules and t != name}
    return out


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: _edges(name, path, modules) for name, path in modules.items()}


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    path: list[str] = []

    def visit(u: str) -> list[str] | None:
        state[u] = 1
        path.append(u)
        for v in sorted(graph[u]):
            if state.get(v) == 1:
                return [*path[path.index(v) :], v]
            if v not in state and (cycle := visit(v)):
                return cycle
        path.pop()
        state[u] = 2
        return None

    for u in sorted(graph):
        if u not in state and (cycle := visit(u)):
            return cycle
    return None


def test_graph_is_built():
    g = _graph()
    assert "graspforce.solvers.registry" in g["graspforce.solvers.socp"]
    assert "graspforce.core.conic_form" in g["graspforce.solvers.conic"]


def test_no_import_cycle():
    cycle = _find_cycle(_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_detector_finds_a_cycle():
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_core_imports_no_solver():
    g = _graph()
    core = [
        "graspforce.core.contact",
        "graspforce.core.grasp",
        "graspforce.core.problem",
        "graspforce.core.solution",
        "graspforce.core._kkt",
        "graspforce.core._multipliers",
    ]
    above = ("graspforce.solvers", "graspforce.analysis", "graspforce.core.conic_form")
    for name in core:
        upward = {t for t in g[name] if t.startswith(above)}
        assert not upward, f"{name} imports {upward}"


def test_core_imports_only_the_core_and_the_errors():
    """The core knows nothing of hands, scenarios, files or plots (layers: errors -> core)."""
    g = _graph()
    for name, targets in g.items():
        if name.startswith("graspforce.core"):
            allowed = ("graspforce.core", "graspforce.errors")
            outside = {t for t in targets if not t.startswith(allowed)}
            assert not outside, f"{name} imports {outside}"


def test_all_and_dir_list_the_lazily_imported_names():
    """``dir(graspforce)`` and ``__all__`` show the names loaded on first access, and
    listing them imports nothing (a fresh interpreter: numba and scipy.optimize stay out)."""
    import subprocess
    import sys

    lazy = set(graspforce._LAZY_MODULES) | set(graspforce._LAZY_NAMES)
    assert lazy <= set(graspforce.__all__)
    code = (
        "import sys, graspforce as gf; d = dir(gf); "
        "print(sorted(set(gf.__all__) - set(d)), 'numba' in sys.modules, "
        "'graspforce.analysis' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["[]", "False", "False"], out.stdout + out.stderr
    for name in ("analysis", "mujoco", "RealtimeSolver", "solve_many", "scenarios", "Status"):
        assert name in dir(graspforce)
    for name in graspforce.__all__:  # every listed name resolves
        assert getattr(graspforce, name) is not None, name
