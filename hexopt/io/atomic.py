"""Atomic file writing: write to a temporary file in the target folder, then rename.

A crash or an error half-way never leaves a half-written output behind.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.errors import OutputError


def ensure_output_dir(path: str | Path) -> Path:
    """Create ``path`` (and parents) and check it is writable.

    Raises:
        OutputError: the folder cannot be created or written.
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(folder, f"cannot create output folder: {exc.strerror}") from exc
    if not os.access(folder, os.W_OK):
        raise OutputError(folder, "output folder is not writable", hint="choose another --out")
    return folder


def check_output_dir(path: str | Path) -> Path:
    """Check, creating nothing, that the folder ``path`` exists and is writable or can be made.

    The nearest existing ancestor must be a writable folder. Used before long work, so that a
    run that fails (or is interrupted) leaves no new empty folders behind.

    Raises:
        OutputError: ``path`` is a file, or neither it nor an ancestor can be written.
    """
    folder = Path(path)
    probe = folder.absolute()
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(probe, "exists and is not a folder", hint="choose another output folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(probe, "folder is not writable", hint="choose another output folder")
    return folder


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds.

    Raises:
        OutputError: the target folder does not exist or is not writable.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(folder, "output folder does not exist")
    try:
        handle, tmp_name = tempfile.mkstemp(
            prefix=f".{target.stem}-", suffix=target.suffix, dir=folder
        )
    except OSError as exc:
        raise OutputError(folder, f"cannot write here: {exc.strerror}") from exc
    os.close(handle)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, _default_file_mode())
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def _default_file_mode() -> int:
    """The mode ``open()`` would give a new file: 0o666 less the process umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def write_atomic(path: str | Path, write: Callable[[Path], Any]) -> Path:
    """Call ``write(tmp_path)`` then move the result onto ``path``; returns ``path``."""
    with atomic_path(path) as tmp:
        write(tmp)
    return Path(path)


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    return write_atomic(path, lambda tmp: tmp.write_text(text))


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return value.as_posix()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON (numpy arrays become lists) to ``path`` atomically."""
    return write_text_atomic(path, json.dumps(data, indent=2, default=_json_default) + "\n")


def write_npz_atomic(path: str | Path, **arrays: Any) -> Path:
    """Write ``arrays`` to a compressed ``.npz`` at ``path`` atomically."""
    return write_bytes_atomic(path, npz_bytes(**arrays))


def npz_bytes(**arrays: Any) -> bytes:
    """The bytes of a compressed ``.npz`` of ``arrays`` (what :func:`write_npz_atomic` writes)."""
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return buffer.getvalue()


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    return write_atomic(path, lambda tmp: tmp.write_bytes(data))


def save_figure_atomic(figure: Any, path: str | Path, **savefig_kwargs: Any) -> Path:
    """Save a matplotlib figure to ``path`` atomically (format from the suffix)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    return write_atomic(path, lambda tmp: figure.savefig(tmp, format=fmt, **savefig_kwargs))
