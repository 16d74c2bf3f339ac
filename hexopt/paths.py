"""Where hexopt's shipped data lives: robot descriptions, problem files, benchmarks.

The data folders sit at the top of the source tree (``robots/``, ``problems/``), next to the
``hexopt`` package; hexopt is installed from that tree (``pip install -e .``).
"""

from __future__ import annotations

from pathlib import Path

from hexopt.errors import HexoptError

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parent


def _shipped(folder: str) -> Path:
    path = REPO_ROOT / folder
    if not path.is_dir():
        raise HexoptError(
            f"the shipped folder {folder}/ is missing next to {PACKAGE_DIR}",
            hint="install hexopt from its source tree with `pip install -e .`",
        )
    return path


def robots_dir() -> Path:
    """Folder of the shipped robot descriptions (``robots/``)."""
    return _shipped("robots")


def problems_dir() -> Path:
    """Folder of the shipped problem files (``problems/``)."""
    return _shipped("problems")


def benchmarks_dir() -> Path:
    """Folder of the benchmark scripts (``tests/benchmarks/``)."""
    return _shipped("tests") / "benchmarks"


def relative_to_repo(path: str | Path) -> str:
    """``path`` relative to the source tree when inside it, else absolute, as a POSIX string."""
    resolved = Path(path).resolve()
    try:
        return resolved.relative_to(REPO_ROOT).as_posix()
    except ValueError:
        return resolved.as_posix()


def resolve_from_repo(path: str | Path) -> Path:
    """Inverse of :func:`relative_to_repo`: a relative path is taken from the source tree."""
    candidate = Path(path)
    return candidate if candidate.is_absolute() else REPO_ROOT / candidate
