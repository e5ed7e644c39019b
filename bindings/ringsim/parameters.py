"""The scene parameters' table (core/parameters.hpp, read through the bindings) and the files made from it.

`python -m ringsim.parameters --write`, in the repository, regenerates the Scene dataclasses' fields
(bindings/ringsim/scene_fields.py), the stub's parameter records (bindings/ringsim/_core.pyi) and
docs/parameters.md; `--check` exits 1 naming each stale file (tests/test_parameters.py runs it in CI). The survey
schema's scene keys are filled from :func:`names` when a configuration is validated.
"""

from __future__ import annotations

import argparse
import functools
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ringsim import _core

_PYTHON_TYPES = {"real": "float", "integer": "int", "choice": "str", "optional real": "float | None"}


@functools.cache
def table() -> tuple[dict[str, Any], ...]:
    """One dict per parameter: name (dotted), group, kind, default, unit, choices or minimum/maximum (and whether
    each is included), live_when ((switch, value) or None), doc."""
    return tuple(dict(row) for row in _core.parameter_table())


@functools.cache
def names() -> tuple[str, ...]:
    """Every scene parameter's dotted name, in the table's order."""
    return tuple(row["name"] for row in table())


def by_name(name: str) -> dict[str, Any]:
    """The table's row of the parameter `name` (dotted); KeyError for an unknown one."""
    for row in table():
        if row["name"] == name:
            return row
    raise KeyError(name)


def allowed(row: dict[str, Any], bar: str = " | ") -> str:
    """What the table allows: 'a' | 'b' (`bar` between choices), or [lo, hi], (lo, hi] and so on."""
    if row["kind"] == "choice":
        return bar.join(f"'{c}'" for c in row["choices"])
    lo = "[" if row["minimum_closed"] else "("
    hi = "]" if row["maximum_closed"] else ")"
    return f"{lo}{_number(row['minimum'], row['kind'])}, {_number(row['maximum'], row['kind'])}{hi}"


def _number(value: float, kind: str = "real") -> str:
    if kind == "integer" and value >= 2.0**63:
        return "2^63 - 1"  # the core's 64-bit integers; the table holds the bound as a double
    return f"{value:.0f}" if value == int(value) and abs(value) < 1e15 else f"{value:.6g}"


def _docstring(text: str, indent: str) -> list[str]:
    """A docstring wrapped within the line length that ruff checks (120)."""
    lines = textwrap.wrap(f'"""{text}"""', width=116 - len(indent), break_long_words=False, break_on_hyphens=False)
    return [indent + line for line in lines]


def _live(row: dict[str, Any]) -> str:
    live = row["live_when"]
    return "always" if live is None else f"{live[0]} = '{live[1]}'"


def fields_source(_: str) -> str:
    """bindings/ringsim/scene_fields.py as the table makes it."""
    lines = [
        "# Generated from core/parameters.hpp by `python -m ringsim.parameters --write`: do not edit.",
        '"""The scene parameters as dataclass fields: a class per group and the scene\'s own fields (SceneFields, the',
        'base of ringsim.Scene). Each attribute\'s docstring: unit, allowed values, the switch that makes it live."""',
        "",
        "from __future__ import annotations",
        "",
        "from dataclasses import dataclass, field",
    ]

    def attribute(row: dict[str, Any]) -> list[str]:
        leaf = row["name"].rsplit(".", 1)[-1]
        unit = "" if row["unit"] in ("", "1") else f"{row['unit']}; "
        live = "" if row["live_when"] is None else f"; live when {_live(row)}"
        doc = f"{unit}{allowed(row)}{live}: {row['doc']}"
        value = row["default"]
        default = f'"{value}"' if isinstance(value, str) else repr(value).replace("e+", "e")  # as ruff formats it
        return [f"    {leaf}: {_PYTHON_TYPES[row['kind']]} = {default}", *_docstring(doc, "    "), ""]

    groups = _core.parameter_groups()
    for member, _, class_name, doc in groups:
        lines += ["", "", "@dataclass", f"class {class_name}:", *_docstring(f"{doc[0].upper()}{doc[1:]}.", "    "), ""]
        for row in table():
            if row["group"] == member:
                lines += attribute(row)
        lines.pop()
    scene_doc = "One local shearing-box simulation; the defaults are the paper's standard case."
    lines += ["", "", "@dataclass", "class SceneFields:", *_docstring(scene_doc, "    "), ""]
    for row in table():
        if row["group"] == "":
            lines += attribute(row)
    for member, _, class_name, _ in groups:
        lines.append(f"    {member}: {class_name} = field(default_factory={class_name})")
    return "\n".join(lines) + "\n"


def docs_source(_: str) -> str:
    """docs/parameters.md as the table makes it."""
    lines = [
        "# Scene parameters",
        "",
        "<!-- Generated from core/parameters.hpp by `python -m ringsim.parameters --write`: do not edit. -->",
        "",
        "Every parameter of a scene, as `ringsim.Scene` (Python), `--set KEY=VALUE` (command line) and a survey's",
        "`scene` / `set` (dotted keys) take it. A parameter whose switch has another value is inert there and must",
        "keep its default: a value set anyway is refused, naming both. Bounds that depend on other parameters are",
        "checked after these: `sizes.r_max` above `sizes.r_min`, eq. (11) for `gravity.r_grav`, a box side",
        "`L > 8 r_max` for `tau`.",
        "",
    ]
    header = ["| parameter | default | unit | allowed | live when | meaning |", "|---|---|---|---|---|---|"]
    groups = [("", "SceneConfig", "Scene", "the scene's own")] + [tuple(g) for g in _core.parameter_groups()]
    for member, _, class_name, doc in groups:
        lines += [f"## `{class_name}`{' (`' + member + '`)' if member else ''}: {doc}", "", *header]
        for row in table():
            if row["group"] != member:
                continue
            default = "unset" if row["default"] is None else f"`{row['default']!r}`".replace("'", "")
            unit = "" if row["unit"] == "1" else row["unit"]
            values = allowed(row, " \\| ")  # a bar inside a Markdown table cell is escaped
            lines.append(f"| `{row['name']}` | {default} | {unit} | {values} | {_live(row)} | {row['doc']} |")
        lines.append("")
    return "\n".join(lines)


STUB_BEGIN = "# <parameter records: generated by `python -m ringsim.parameters --write`>\n"
STUB_END = "# </parameter records>\n"


def stub_source(text: str) -> str:
    """The stub `text` (bindings/ringsim/_core.pyi) with its parameter records (SceneConfig and the groups'
    records) as the table makes them; the rest of it is written by hand and checked against the module
    (tests/test_stubs.py)."""
    head, rest = text.split(STUB_BEGIN, 1)
    tail = rest.split(STUB_END, 1)[1]

    def record(name: str, rows: list[tuple[str, str]]) -> list[str]:
        fields = [f"    {field}: {kind}" for field, kind in rows]
        return [f"class {name}:", *fields, "    def __init__(self) -> None: ..."]

    lines: list[str] = []
    groups = _core.parameter_groups()
    for member, record_name, _, _ in groups:
        rows = [(r["name"].rsplit(".", 1)[-1], _PYTHON_TYPES[r["kind"]]) for r in table() if r["group"] == member]
        lines += record(record_name, rows) + [""]
    own = [(r["name"], _PYTHON_TYPES[r["kind"]]) for r in table() if r["group"] == ""]
    lines += record("SceneConfig", own + [(member, record_name) for member, record_name, _, _ in groups])
    return head + STUB_BEGIN + "\n".join(lines) + "\n\n" + STUB_END + tail


# Each generated file, relative to the repository, and what makes it from the file's present text.
GENERATED: dict[str, Callable[[str], str]] = {
    "bindings/ringsim/scene_fields.py": fields_source,
    "bindings/ringsim/_core.pyi": stub_source,
    "docs/parameters.md": docs_source,
}


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8") if path.is_file() else ""


def stale(repository: Path) -> list[str]:
    """The generated files of `repository` that differ from what the table makes now."""
    return [name for name, make in GENERATED.items() if _text(repository / name) != make(_text(repository / name))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ringsim.parameters", description=__doc__.split("\n")[0])
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="regenerate the files made from the table")
    mode.add_argument("--check", action="store_true", help="exit 1 naming each generated file that is stale")
    parser.add_argument("--repo", type=Path, default=Path.cwd(), help="the repository (default: this folder)")
    args = parser.parse_args(argv)
    if not (args.repo / "core" / "parameters.hpp").is_file():
        parser.error(f"--repo {args.repo}: not the ringsim repository (no core/parameters.hpp)")
    if args.write:
        for name, make in GENERATED.items():
            path = args.repo / name
            path.write_text(make(_text(path)), encoding="utf-8")
            print(f"wrote {name}")
        return 0
    out_of_date = stale(args.repo)
    for name in out_of_date:
        print(f"{name} is stale: run `python -m ringsim.parameters --write`", file=sys.stderr)
    return 1 if out_of_date else 0


if __name__ == "__main__":
    sys.exit(main())
