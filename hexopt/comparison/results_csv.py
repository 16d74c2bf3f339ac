"""``results.csv``: one row per finished run, appended as runs finish, so a sweep resumes.

Each row is written and flushed to disk (``fsync``) as its run finishes. A sweep that is
interrupted leaves every finished row; at most the row being written is incomplete, and
:func:`open_results` drops it (rewriting the file atomically) before appending again. A file
whose header is not this version's columns is an error, not silently mixed.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from hexopt.comparison.records import COLUMNS, RunRecord
from hexopt.errors import InputFileError
from hexopt.io.atomic import write_text_atomic


def read_results(path: str | Path) -> list[RunRecord]:
    """Every complete row of ``path`` (none if it does not exist).

    Raises:
        InputFileError: the header is not :data:`COLUMNS`.
    """
    path = Path(path)
    if not path.exists():
        return []
    text = path.read_text()
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is not None and tuple(reader.fieldnames) != COLUMNS:
        raise InputFileError(
            path, "its columns are not those of this hexopt version's results",
            hint="give another --out folder or move the old results away",
        )  # fmt: skip
    records = []
    complete = text.endswith("\n")
    rows = list(reader)
    for i, row in enumerate(rows):
        if i == len(rows) - 1 and not complete:
            break  # the row being written when the sweep stopped
        try:
            records.append(RunRecord.from_row(row))
        except (ValueError, KeyError, TypeError):
            continue
    return records


class ResultsFile:
    """Appends records to ``results.csv`` (see the module docstring)."""

    def __init__(self, path: str | Path) -> None:
        """Open ``path``, keeping its complete rows.

        Raises:
            InputFileError: the existing file has other columns.
        """
        self.path = Path(path)
        self.records = read_results(self.path)
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for record in self.records:
            writer.writerow(record.to_row())
        if not self.path.exists() or self.path.read_text() != buffer.getvalue():
            write_text_atomic(self.path, buffer.getvalue())

    @property
    def done(self) -> set[tuple[str, str, int]]:
        """Keys of the runs already recorded."""
        return {r.key for r in self.records}

    def append(self, record: RunRecord) -> None:
        """Write one row and flush it to disk."""
        buffer = io.StringIO()
        csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n").writerow(record.to_row())
        with self.path.open("a") as handle:
            handle.write(buffer.getvalue())
            handle.flush()
            os.fsync(handle.fileno())
        self.records.append(record)
