"""Tests of hexopt.comparison.results_csv and records: rows round-trip, sweeps resume."""

from __future__ import annotations

import math

import pytest

from hexopt.comparison.records import COLUMNS, RunRecord
from hexopt.comparison.results_csv import ResultsFile, read_results
from hexopt.errors import InputFileError


def record(problem: str = "flat", solver: str = "ipopt-amd", repeat: int = 0, **kw) -> RunRecord:
    return RunRecord(problem, solver, repeat, kw.pop("status", "converged"), **kw)


def test_a_record_round_trips_through_a_row():
    """to_row then from_row gives the same record (NaN stays NaN, notes with commas survive)."""
    original = record(
        converged=True, verified=False, solve_s=1.25, iterations=42, objective=0.5,
        failed_checks="a;b", note='status "x", y', plan_id="abc",
    )  # fmt: skip
    back = RunRecord.from_row(original.to_row())
    assert back == RunRecord(**{**original.__dict__, "solve_s": 1.25})
    assert math.isnan(back.build_s)


def test_appended_rows_are_on_disk_and_reopening_resumes(tmp_path):
    """Each appended row is in the file at once; a reopened file knows which runs are done."""
    path = tmp_path / "results.csv"
    results = ResultsFile(path)
    results.append(record(repeat=0))
    assert len(read_results(path)) == 1
    results.append(record(solver="fatrop", status="timeout"))
    again = ResultsFile(path)
    assert again.done == {("flat", "ipopt-amd", 0), ("flat", "fatrop", 0)}
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)


def test_a_row_cut_short_by_an_interruption_is_dropped(tmp_path):
    """A truncated last row (the run being written when the sweep stopped) is not kept."""
    path = tmp_path / "results.csv"
    results = ResultsFile(path)
    results.append(record(repeat=0))
    results.append(record(repeat=1))
    text = path.read_text()
    path.write_text(text[: len(text) - 20])
    reopened = ResultsFile(path)
    assert reopened.done == {("flat", "ipopt-amd", 0)}
    reopened.append(record(repeat=1))
    assert [r.repeat for r in read_results(path)] == [0, 1]


def test_a_file_of_other_columns_is_an_error(tmp_path):
    """Results with other columns are refused with an InputFileError, not mixed."""
    path = tmp_path / "results.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(InputFileError):
        ResultsFile(path)
