"""Where hexopt's shipped data lives: robot descriptions, problem files, benchmarks.

In the source tree (and an editable install, ``pip install -e .``) the data folders sit at the
top of the tree (``robots/``, ``problems/``, ``tests/benchmarks/``), next to the ``hexopt``
package. A regular install (``pip install .``, a wheel) puts copies of them under
``<prefix>/share/hexopt/`` (``[tool.setuptools.data-files]`` in ``pyproject.toml``);
:data:`DATA_ROOT` is whichever of the two holds ``robots/``.
"""

from __future__ import annotations

import site
import sys
from pathlib import Path

from hexopt.errors import HexoptError

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parent


def installed_data_roots() -> list[Path]:
    """Where a regular install puts the shipped data: ``<prefix>/share/hexopt`` (env, user)."""
    prefixes = [Path(sys.prefix), Path(site.getuserbase())]
    return [prefix / "share" / "hexopt" for prefix in prefixes]


def find_data_root() -> Path:
    """The source tree if it holds ``robots/``, else the first installed data root that does.

    Falls back to the source tree (whose missing folders are then reported by name).
    """
    for root in [REPO_ROOT, *installed_data_roots()]:
        if (root / "robots").is_dir():
            return root
    return REPO_ROOT


DATA_ROOT = find_data_root()


def _shipped(folder: str) -> Path:
    path = DATA_ROOT / folder
    if not path.is_dir():
        places = ", ".join(str(p) for p in [REPO_ROOT, *installed_data_roots()])
        raise HexoptError(
            f"the shipped folder {folder}/ is in none of: {places}",
            hint="reinstall hexopt (`pip install .` or, from a source tree, `pip install -e .`)",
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
    """``path`` relative to the shipped data root when inside it, else absolute (POSIX)."""
    resolved = Path(path).resolve()
    try:
        return resolved.relative_to(DATA_ROOT.resolve()).as_posix()
    except ValueError:
        return resolved.as_posix()


def resolve_from_repo(path: str | Path) -> Path:
    """Inverse of :func:`relative_to_repo`: a relative path is taken from the data root."""
    candidate = Path(path)
    return candidate if candidate.is_absolute() else DATA_ROOT / candidate
