"""The import graph of hexopt's packages has no cycle, and its layers only point down.

The graph is read from the source (every ``import`` statement, at module level, inside
functions and under ``TYPE_CHECKING`` alike), so a lazy import cannot hide a cycle.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

import hexopt

ROOT = Path(hexopt.__file__).parent


def unit_of(module: str) -> str:
    """The graph node of a module: ``hexopt.io.atomic`` → ``io``, ``hexopt.errors`` → ``errors``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "hexopt"


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


#: Every module of hexopt, by name (``from hexopt.io import atomic`` imports a module, ``from
#: hexopt.errors import ConfigError`` a name).
MODULES = {module_name(p) for p in ROOT.rglob("*.py")}


def imported_modules(path: Path) -> set[str]:
    """Every ``hexopt...`` module ``path`` imports (absolute and relative imports)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = (
        module_name(path) if path.name == "__init__.py" else module_name(path).rpartition(".")[0]
    )
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            found.add(base)
            found |= {f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in MODULES}
    return {name for name in found if name == "hexopt" or name.startswith("hexopt.")}


def module_edges() -> dict[str, set[str]]:
    """``module -> modules it imports`` over every module of hexopt."""
    return {module_name(p): imported_modules(p) for p in ROOT.rglob("*.py")}


def package_graph() -> dict[str, set[str]]:
    """``package -> packages it imports`` (a top-level module such as errors.py is a node)."""
    graph: dict[str, set[str]] = defaultdict(set)
    for source, targets in module_edges().items():
        for target in targets:
            a, b = unit_of(source), unit_of(target)
            if a != b and b != "hexopt":
                graph[a].add(b)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as a list of nodes (first == last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_cycle_finder_finds_a_cycle():
    """The cycle finder itself: a → b → c → a is found, a tree is not a cycle."""
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_the_graph_sees_lazy_imports():
    """Imports inside functions count: the pipeline's lazy import of the learning package is an
    edge of the graph."""
    assert "learning" in package_graph()["pipeline"]


def test_no_import_cycle_between_packages():
    """No package of hexopt imports, directly or through others, a package that imports it."""
    cycle = find_cycle(package_graph())
    assert cycle is None, " -> ".join(cycle or [])


@pytest.mark.parametrize(
    ("package", "allowed"),
    [
        # file formats: the only thing above errors they know is the HeightMap value they carry
        ("io", {"hexopt.errors", "hexopt.terrain.heightmap"}),
        ("terrain", {"hexopt.errors"}),
        ("gait", {"hexopt.errors"}),
    ],
)
def test_bottom_layers_import_only_below_them(package, allowed):
    """io (file formats), terrain (height maps) and gait import nothing of hexopt beyond the
    listed modules (and their own package)."""
    outside = {
        target
        for source, targets in module_edges().items()
        if unit_of(source) == package
        for target in targets
        if unit_of(target) != package
    }
    assert outside <= allowed, sorted(outside - allowed)


def test_verifier_never_imports_the_optimiser():
    """hexopt.verify checks a trajectory without importing hexopt.trajopt (nor the pipeline)."""
    assert not {"trajopt", "pipeline"} & package_graph()["verify"]


def test_trajopt_never_imports_the_verifier():
    """The optimiser does not verify its own output: optimise → verify is the pipeline's."""
    assert "verify" not in package_graph()["trajopt"]


def test_only_the_command_line_imports_the_command_line():
    """No library package imports hexopt.cli or hexopt.commands (the CLI is a layer on top)."""
    users = {p for p, targets in package_graph().items() if {"cli", "commands"} & targets}
    assert users <= {"cli", "commands", "__main__"}, sorted(users)
