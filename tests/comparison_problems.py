"""Short problems for the comparison tests: the shipped ``flat`` with a goal 15 cm away."""

from __future__ import annotations

from pathlib import Path

from hexopt.paths import problems_dir


def short_flat_problem(folder: Path, name: str = "flat_short") -> Path:
    """Write ``flat.toml`` with the goal at x = 0.15 m on a 1.2 m map, as ``folder/NAME.toml``."""
    text = (problems_dir() / "flat.toml").read_text()
    text = text.replace('name = "flat"', f'name = "{name}"').replace("x = 1.5", "x = 0.15")
    text = text.replace("length = 2.5", "length = 1.2")
    path = folder / f"{name}.toml"
    path.write_text(text)
    return path
