"""MkDocs hook: fill ``<!-- hexopt-table: NAME -->`` markers with tables generated from the code.

The problem-file reference must list every key hexopt accepts with its default and meaning.
Writing those tables by hand lets them drift from the code; this hook builds them at every
``mkdocs build`` from the option dataclasses (field names, defaults, and the ``Attributes:``
section of their docstrings) and from the terrain registry.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
from typing import Any


def _attributes(cls: type) -> dict[str, str]:
    """Map each ``name: text`` entry of a Google-style ``Attributes:`` section to its text."""
    doc = inspect.getdoc(cls) or ""
    if "Attributes:" not in doc:
        return {}
    out: dict[str, str] = {}
    current = None
    for line in doc.split("Attributes:", 1)[1].splitlines():
        entry = re.match(r"^    (\w+): (.*)", line)
        if entry:
            current = entry.group(1)
            out[current] = entry.group(2)
        elif current and line.startswith("        "):
            out[current] += " " + line.strip()
        elif line.strip() and not line.startswith(" "):
            break
    return {k: v.replace("``", "`").replace("|", "/") for k, v in out.items()}


def _value(value: Any) -> str:
    if value is None:
        return "unset"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, tuple):
        return "`[" + ", ".join(_value(v).strip("`") for v in value) + "]`"
    return f"`{value}`"


def options_table(cls: type) -> str:
    """Markdown table of a frozen options dataclass: key, default, meaning."""
    meaning = _attributes(cls)
    rows = ["| key | default | meaning |", "| --- | --- | --- |"]
    for f in dataclasses.fields(cls):
        if f.name.startswith("_"):
            continue
        if f.default is not dataclasses.MISSING:
            default = _value(f.default)
        elif dataclasses.is_dataclass(f.type) or f.default_factory is not dataclasses.MISSING:
            default = "see below" if f.name in ("weights", "variable_scales") else "(table)"
        else:
            default = "required"
        rows.append(f"| `{f.name}` | {default} | {meaning.get(f.name, '')} |")
    return "\n".join(rows)


def terrains_table() -> str:
    """Markdown table of every named terrain with its parameters and defaults."""
    from hexopt.terrain import terrain_names, terrain_parameters
    from hexopt.terrain.registry import GENERATORS

    rows = ["| generator | what it makes | parameters (defaults) |", "| --- | --- | --- |"]
    for name in terrain_names():
        doc = (inspect.getdoc(GENERATORS[name]) or "").splitlines()[0].replace("``", "`")
        params = ", ".join(f"`{k}` = {v!r}" for k, v in terrain_parameters(name).items())
        rows.append(f"| `{name}` | {doc} | {params} |")
    return "\n".join(rows)


def problems_table() -> str:
    """Markdown table of the shipped problem files: what each one is and what it asks."""
    from hexopt.paths import problems_dir
    from hexopt.pipeline.problem import load_problem

    rows = [
        "| problem | what it is | terrain | start → goal [m] | gait |",
        "| --- | --- | --- | --- | --- |",
    ]
    for path in sorted(problems_dir().glob("*.toml")):
        p = load_problem(path)
        table = p.terrain.table
        terrain = table.get("generator", table.get("file", "?"))
        rows.append(
            f"| `{path.stem}` | {p.description} | `{terrain}` | "
            f"({p.start.x:g}, {p.start.y:g}) → ({p.goal.x:g}, {p.goal.y:g}) | `{p.gait.type}` |"
        )
    return "\n".join(rows)


def _tables() -> dict[str, Any]:
    from hexopt.footsteps.options import PlannerOptions
    from hexopt.gait.options import GaitOptions
    from hexopt.trajopt.options import CostWeights, TrajoptOptions, VariableScales

    return {
        "gait": lambda: options_table(GaitOptions),
        "planner": lambda: options_table(PlannerOptions),
        "trajopt": lambda: options_table(TrajoptOptions),
        "weights": lambda: options_table(CostWeights),
        "variable_scales": lambda: options_table(VariableScales),
        "terrains": terrains_table,
        "problems": problems_table,
    }


MARKER = re.compile(r"<!-- hexopt-table: (\w+) -->")


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Replace every table marker of a page by its generated table."""
    if not MARKER.search(markdown):
        return markdown
    tables = _tables()

    def fill(match: re.Match[str]) -> str:
        name = match.group(1)
        if name not in tables:
            raise KeyError(f"{page.file.src_path}: unknown hexopt table {name!r}")
        return tables[name]()

    return MARKER.sub(fill, markdown)
