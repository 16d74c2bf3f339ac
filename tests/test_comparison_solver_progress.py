"""Tests of hexopt.comparison.solver_progress: what a stopped solver process leaves behind."""

from __future__ import annotations

from hexopt.comparison.solver_progress import PROGRESS_FILE, ProgressFile, read_progress


def test_the_last_stage_and_iteration_written_are_read_back(tmp_path):
    """Stage, plan digest and iteration count written by the process are what the task reads."""
    progress = ProgressFile(tmp_path)
    progress.update(stage="planning the footsteps")
    progress.update(stage="building the problem", plan_id="abc")
    progress.iteration(1)
    assert read_progress(tmp_path) == {"stage": "solving", "plan_id": "abc", "iterations": 1}


def test_iterations_closer_than_the_interval_are_kept_and_written_later(tmp_path):
    """Fast iterations do not rewrite the file each time, but the next forced write has them."""
    progress = ProgressFile(tmp_path)
    progress.iteration(1)
    progress.iteration(2)  # within MIN_INTERVAL_S of the first: not written yet
    assert read_progress(tmp_path)["iterations"] == 1
    progress.update(stage="writing the trajectory")
    assert read_progress(tmp_path) == {"stage": "writing the trajectory", "iterations": 2}


def test_a_missing_or_broken_file_reads_as_no_progress(tmp_path):
    """No file, half a file or a file that is not an object: no progress, no exception."""
    assert read_progress(tmp_path) == {}
    (tmp_path / PROGRESS_FILE).write_text('{"stage": "sol')
    assert read_progress(tmp_path) == {}
    (tmp_path / PROGRESS_FILE).write_text("[1, 2]")
    assert read_progress(tmp_path) == {}
