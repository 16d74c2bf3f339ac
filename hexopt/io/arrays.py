"""Reading ``.npz`` and ``.npy`` files that may be empty, truncated or not numpy files at all.

numpy's own errors for such files are misleading (a text file named ``.npz`` gets advice about
``allow_pickle``; a truncated archive raises ``BadZipFile`` or ``EOFError``). These readers look
at the file's first bytes, read every array eagerly (so a damaged member fails here, not later)
and turn every failure into one :class:`~hexopt.errors.InputFileError` naming the file.
"""

from __future__ import annotations

import io
import zipfile
import zlib
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import InputFileError

NPZ_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")  # a zip archive (the second: an empty one)
NPY_MAGIC = b"\x93NUMPY"
_READ_ERRORS = (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, MemoryError)


def _check_magic(path: Path, what: str, suffix: str, magic: tuple[bytes, ...]) -> None:
    if not path.is_file():
        raise InputFileError(path, f"no such {what} file", hint="check the path")
    try:
        with open(path, "rb") as stream:
            head = stream.read(8)
    except OSError as exc:
        raise InputFileError(path, f"cannot read the {what} file: {exc.strerror}") from exc
    if not head:
        raise InputFileError(path, f"the {what} file is empty", hint="write it again")
    if not any(head.startswith(m) for m in magic):
        raise InputFileError(
            path,
            f"is not a numpy {suffix} file (it starts with {head[:8]!r})",
            hint=f"save it with numpy.{'savez' if suffix == '.npz' else 'save'}",
        )


def read_npz(path: str | Path, what: str) -> dict[str, NDArray]:
    """Read every array of an ``.npz`` file (no pickles).

    Args:
        path: The file.
        what: What the file should hold (``"terrain"``, ``"trajectory"``), for messages.

    Raises:
        InputFileError: missing, empty, not a zip archive, truncated or corrupt.

    """
    file = Path(path)
    _check_magic(file, what, ".npz", NPZ_MAGIC)
    try:
        with np.load(file, allow_pickle=False) as data:
            return {key: np.asarray(data[key]) for key in data.files}
    except _READ_ERRORS as exc:
        raise _corrupt(file, what, exc) from exc


def read_npz_bytes(data: bytes, source: str, what: str) -> dict[str, NDArray]:
    """Read every array of the bytes of an ``.npz`` file (no pickles).

    Raises:
        InputFileError: not a zip archive, truncated or corrupt (naming ``source``).

    """
    file = Path(source)
    if not any(data.startswith(m) for m in NPZ_MAGIC):
        raise InputFileError(file, f"is not a numpy .npz file (it starts with {data[:8]!r})")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            return {key: np.asarray(archive[key]) for key in archive.files}
    except _READ_ERRORS as exc:
        raise _corrupt(file, what, exc) from exc


def read_npy(path: str | Path, what: str) -> NDArray:
    """Read an ``.npy`` file (no pickles).

    Raises:
        InputFileError: missing, empty, not an ``.npy`` file, truncated or corrupt.

    """
    file = Path(path)
    _check_magic(file, what, ".npy", (NPY_MAGIC,))
    try:
        return np.asarray(np.load(file, allow_pickle=False))
    except _READ_ERRORS as exc:
        raise _corrupt(file, what, exc) from exc


def _corrupt(file: Path, what: str, exc: BaseException) -> InputFileError:
    return InputFileError(
        file,
        f"the {what} file is truncated or corrupt ({type(exc).__name__}: {exc})",
        hint="write it again",
    )
