"""Which problem files a comparison runs: files, globs, or every shipped problem."""

from __future__ import annotations

import glob
from collections.abc import Sequence
from pathlib import Path

from hexopt.errors import ConfigError

GLOB_CHARACTERS = "*?["


def select_problem_files(patterns: Sequence[str] | None) -> tuple[Path, ...]:
    """Problem files named by ``patterns`` (files or globs); all shipped problems if empty.

    Raises:
        ConfigError: a file that does not exist, a glob that matches nothing, or a file that is
            not ``.toml``.
    """
    from hexopt.paths import problems_dir

    if not patterns:
        return tuple(sorted(problems_dir().glob("*.toml")))
    found: list[Path] = []
    for pattern in patterns:
        if any(c in pattern for c in GLOB_CHARACTERS):
            matches = sorted(Path(p) for p in glob.glob(pattern))
            if not matches:
                raise ConfigError("--problems", pattern, "the pattern matches no file")
        else:
            matches = [Path(pattern)]
            if not matches[0].is_file():
                shipped = problems_dir() / f"{pattern}.toml"
                if not shipped.is_file():
                    raise ConfigError(
                        "--problems", pattern, "no such problem file",
                        hint="give a .toml path, a glob or a shipped problem's name "
                        f"({', '.join(p.stem for p in sorted(problems_dir().glob('*.toml')))})",
                    )  # fmt: skip
                matches = [shipped]
        for path in matches:
            if path.suffix != ".toml":
                raise ConfigError("--problems", str(path), "a problem file ends in .toml")
            if path.resolve() not in [p.resolve() for p in found]:
                found.append(path)
    return tuple(found)
