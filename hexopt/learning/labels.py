"""Label files: one CSV row per labelled patch, appended as each label is given.

Columns: ``terrain, iy, ix, x, y, label, patch_size, resolution, relative_to_centre, h0 …
h{size²−1}`` — the terrain's name, the patch's centre cell and world position [m], the label
(+1 good, −1 bad, 0 skipped), the patch convention, and the patch heights [m] (row-major,
rows along +y), so a label file is self-contained training data. Every append rewrites the
file atomically (temp file, then rename): a session stopped at any moment loses nothing and
never leaves a half-written row. A file whose patch size or resolution differs from the
session's is refused (:class:`~hexopt.errors.ModelMismatchError`).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import InputFileError, ModelMismatchError
from hexopt.io.atomic import write_text_atomic
from hexopt.learning.datasets import PatchSet

GOOD, BAD, SKIP = 1, -1, 0
FIXED_COLUMNS = (
    "terrain",
    "iy",
    "ix",
    "x",
    "y",
    "label",
    "patch_size",
    "resolution",
    "relative_to_centre",
)


def columns(patch_size: int) -> list[str]:
    """Header of a label file for ``patch_size × patch_size`` patches."""
    return [*FIXED_COLUMNS, *(f"h{i}" for i in range(patch_size * patch_size))]


@dataclass(frozen=True)
class LabelRecord:
    """One labelled patch.

    Attributes:
        terrain: Name of the terrain it came from.
        iy: Row of the centre cell.
        ix: Column of the centre cell.
        x: World x [m] of the centre cell.
        y: World y [m] of the centre cell.
        label: +1 good, −1 bad, 0 skipped.
        patch: ``[s, s]`` heights [m].
        resolution: Grid spacing [m/cell].
        relative_to_centre: Whether ``patch`` is relative to the centre cell.

    """

    terrain: str
    iy: int
    ix: int
    x: float
    y: float
    label: int
    patch: NDArray[np.float64]
    resolution: float
    relative_to_centre: bool = True

    def row(self) -> list[str]:
        """Return the CSV fields of this record (``repr`` of floats: exact round trip)."""
        fixed = [self.terrain, str(self.iy), str(self.ix), repr(float(self.x)), repr(float(self.y))]
        fixed += [str(int(self.label)), str(self.patch.shape[0]), repr(float(self.resolution))]
        fixed.append("1" if self.relative_to_centre else "0")
        return fixed + [repr(float(h)) for h in self.patch.ravel()]


def read_labels(path: str | Path) -> list[LabelRecord]:
    """Read every record of a label file (an empty list if the file does not exist).

    Raises:
        InputFileError: the file is not a label file (header, field count or values).

    """
    source = Path(path)
    if not source.exists():
        return []
    with source.open(newline="") as stream:
        reader = csv.reader(stream)
        header = next(reader, None)
        if header is None:
            return []
        if tuple(header[: len(FIXED_COLUMNS)]) != FIXED_COLUMNS:
            raise InputFileError(source, "not a hexopt label file (unexpected header)")
        records = []
        for line, fields in enumerate(reader, start=2):
            if len(fields) != len(header):
                raise InputFileError(
                    source, f"line {line}: {len(fields)} fields, expected {len(header)}"
                )
            try:
                size = int(fields[6])
                heights = np.array([float(v) for v in fields[len(FIXED_COLUMNS) :]])
                records.append(
                    LabelRecord(
                        fields[0],
                        int(fields[1]),
                        int(fields[2]),
                        float(fields[3]),
                        float(fields[4]),
                        int(fields[5]),
                        heights.reshape(size, size),
                        float(fields[7]),
                        fields[8] == "1",
                    )
                )
            except ValueError as exc:
                raise InputFileError(source, f"line {line}: {exc}") from exc
            if records[-1].label not in (GOOD, BAD, SKIP):
                raise InputFileError(source, f"line {line}: label must be 1, -1 or 0")
    return records


def check_compatible(
    path: str | Path, records: list[LabelRecord], patch_size: int, resolution: float
) -> None:
    """Raise :class:`ModelMismatchError` if ``records`` use another patch size or resolution."""
    for record in records[:1]:
        if record.patch.shape[0] != patch_size:
            raise ModelMismatchError(
                f"{path}: labels are of {record.patch.shape[0]} × {record.patch.shape[0]} "
                f"patches, this session uses {patch_size} × {patch_size}",
                hint="use another --out file or the same patch size",
            )
        if not np.isclose(record.resolution, resolution, rtol=1e-9):
            raise ModelMismatchError(
                f"{path}: labels are at {record.resolution} m/cell, the terrain is at "
                f"{resolution} m/cell",
                hint="use another --out file or a terrain of the same resolution",
            )


def append_label(path: str | Path, record: LabelRecord) -> None:
    """Append ``record`` to the label file (creating it with a header), atomically.

    Raises:
        ModelMismatchError: the file holds patches of another size or resolution.
        InputFileError: the existing file is not a label file.

    """
    target = Path(path)
    existing = read_labels(target)
    check_compatible(target, existing, record.patch.shape[0], record.resolution)
    text = target.read_text() if existing or target.exists() else ""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    if not text:
        writer.writerow(columns(record.patch.shape[0]))
    writer.writerow(record.row())
    write_text_atomic(target, text + buffer.getvalue())


def labels_to_patchset(records: list[LabelRecord]) -> PatchSet:
    """Return the labelled (not skipped) records as a :class:`PatchSet` (costs NaN).

    Raises:
        ModelMismatchError: no labels, or records mixing patch sizes or resolutions.

    """
    kept = [r for r in records if r.label != SKIP]
    if not kept:
        raise ModelMismatchError("no good/bad labels to train on", hint="label some patches")
    size, resolution = kept[0].patch.shape[0], kept[0].resolution
    if any(r.patch.shape[0] != size or not np.isclose(r.resolution, resolution) for r in kept):
        raise ModelMismatchError("labels mix patch sizes or resolutions")
    return PatchSet(
        np.stack([r.patch for r in kept]),
        np.array([r.label for r in kept], dtype=np.int64),
        np.full(len(kept), np.nan),
        np.array([r.terrain for r in kept]),
        np.array([[r.iy, r.ix] for r in kept], dtype=np.int64),
        resolution,
    )
