"""The package's layout: its modules import one another without a cycle (lazy imports inside functions count too),
so each subpackage can be read, and changed, knowing what it rests on."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "bindings" / "ringsim"


def imports() -> dict[str, set[str]]:
    """Each module of the package (dotted) and the package modules it imports anywhere in its body."""
    modules: dict[str, set[str]] = {}
    for path in PACKAGE.rglob("*.py"):
        parts = ("ringsim", *path.relative_to(PACKAGE).with_suffix("").parts)
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("ringsim"):
                found |= {node.module, *(f"{node.module}.{alias.name}" for alias in node.names)}
            elif isinstance(node, ast.Import):
                found |= {alias.name for alias in node.names if alias.name.startswith("ringsim")}
        modules[name] = found
    return {name: {m for m in found if m in modules and m not in (name, "ringsim")} for name, found in modules.items()}


def test_no_module_imports_itself_through_others():
    graph = imports()
    assert "ringsim.survey.plan" in graph and "ringsim.run.runner" in graph  # the walk sees the subpackages
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    cycles: list[list[str]] = []

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for dep in sorted(graph[name]):
            if state.get(dep) == 1:
                cycles.append(path[path.index(dep) :] + [dep])
            elif dep not in state:
                visit(dep, [*path, dep])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)
