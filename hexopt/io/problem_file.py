"""The problem file as a file format: read a TOML file into its table, nothing more.

Turning the table into a validated :class:`~hexopt.pipeline.problem.Problem` (robot, terrain,
gait, planner and optimiser options) is the pipeline's job (:mod:`hexopt.pipeline.problem`);
this module imports nothing above :mod:`hexopt.errors`, so the verifier can read the settings a
problem file records without importing the pipeline.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from hexopt.errors import ProblemFileError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def read_problem_toml(path: str | Path) -> dict[str, Any]:
    """The parsed TOML of a problem file, not yet validated.

    Raises:
        ProblemFileError: the file does not exist or is not valid TOML.

    """
    path = Path(path)
    if not path.is_file():
        raise ProblemFileError(path, "no such problem file", hint="see problems/ for examples")
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ProblemFileError(path, f"not a valid TOML file: {exc}") from exc
