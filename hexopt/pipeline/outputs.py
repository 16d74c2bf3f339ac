"""Outputs of a run: check the folder first, stage every file, publish them all at once.

Files are written into a temporary folder next to the output folder and moved into place at
the end (a rename per file), so a crash or an error never leaves a half-written output.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hexopt.errors import OutputError
from hexopt.io.atomic import check_output_dir, ensure_output_dir

#: Every file ``hexopt plan`` may write; stale ones from an earlier run are removed.
OUTPUT_FILES = (
    "trajectory.npz",
    "trajectory.rejected.npz",
    "report.json",
    "plan.json",
    "costmap.npz",
    "terrain.npz",
    "top_view.png",
    "joints.png",
    "forces.png",
    "body.png",
    "walk.gif",
    "view3d.html",
    "search_failed.png",
    "replay.npz",
    "replay.json",
    "replay.png",
    "replay.gif",
)


def prepare_output(out_dir: str | Path) -> Path:
    """Check, before any work and creating nothing, that ``out_dir`` can be created and written.

    Raises:
        OutputError: the folder (or its parent) cannot be created or is not writable, or the
            path is an existing file.

    """
    folder = Path(out_dir)
    if folder.exists() and not folder.is_dir():
        raise OutputError(folder, "exists and is not a folder", hint="choose another --out")
    check_output_dir(folder)  # creates nothing: a failed run leaves no new folders
    if folder.is_dir() and not os.access(folder, os.W_OK):
        raise OutputError(folder, "output folder is not writable", hint="choose another --out")
    return folder


@contextmanager
def staging_dir(out_dir: Path) -> Iterator[Path]:
    """Yield a temporary folder next to ``out_dir``; it is deleted unless published."""
    parent = ensure_output_dir(out_dir.parent if str(out_dir.parent) else Path("."))
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}-", dir=parent))
    except OSError as exc:
        raise OutputError(parent, f"cannot write here: {exc.strerror}") from exc
    try:
        yield tmp
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current


def publish(staged: Path, out_dir: Path) -> tuple[str, ...]:
    """Move every file of ``staged`` into ``out_dir``; drop stale outputs of an earlier run.

    Each file lands with an atomic rename, so ``out_dir`` never holds a half-written file.
    Returns the names moved.
    """
    names = tuple(sorted(p.name for p in staged.iterdir()))
    if not out_dir.exists():
        try:
            os.chmod(staged, 0o777 & ~_umask())  # mkdtemp makes 0700; a folder gets the umask
            os.rename(staged, out_dir)
            return names
        except OSError:
            ensure_output_dir(out_dir)
    for name in OUTPUT_FILES:
        if name not in names and (out_dir / name).is_file():
            (out_dir / name).unlink()
    for name in names:
        os.replace(staged / name, out_dir / name)
    return names
