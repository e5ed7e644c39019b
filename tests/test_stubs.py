"""bindings/ringsim/_core.pyi, the type stub of the compiled module, against the module itself: every public
class, function and member on one side is on the other, so the stub mypy reads cannot drift from the bindings."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

from ringsim import _core

STUB = Path(__file__).resolve().parents[1] / "bindings" / "ringsim" / "_core.pyi"


def public(names: object) -> set[str]:
    return {n for n in names if not n.startswith("_")}  # type: ignore[attr-defined]


def stub_tree() -> dict[str, set[str]]:
    """Top-level names of the stub, and each class's members (methods, properties, attributes)."""
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    out: dict[str, set[str]] = {"": set()}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[""].add(node.name)
            members = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    members.add(item.target.id)
                elif isinstance(item, ast.Assign):
                    members.update(t.id for t in item.targets if isinstance(t, ast.Name))
            out[node.name] = public(members)
        elif isinstance(node, ast.FunctionDef):
            out[""].add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[""].add(node.target.id)
        elif isinstance(node, ast.Assign) and not isinstance(node.value, ast.Subscript):  # not a type alias
            out[""].update(t.id for t in node.targets if isinstance(t, ast.Name))
    out[""] = public(out[""])
    return out


def test_the_stub_names_what_the_module_has() -> None:
    stub = stub_tree()
    module = public(dir(_core))
    problems = []
    if stub[""] != module:
        problems.append(f"module: only in the stub {stub[''] - module}, only in the module {module - stub['']}")
    for name in sorted(module & stub[""]):
        obj = getattr(_core, name)
        if not inspect.isclass(obj):
            continue
        members = public(vars(obj))
        if stub[name] != members:
            extra, missing = stub[name] - members, members - stub[name]
            problems.append(f"{name}: only in the stub {extra}, only in the module {missing}")
    assert not problems, "\n".join(problems)
