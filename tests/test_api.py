"""Tests of the library's front door (hexopt.api): plan in memory, write, verify the file."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

import hexopt
from hexopt.cli import main
from hexopt.paths import problems_dir

#: What a run with the pictures off writes (no replay: the short run below does not replay).
DATA_FILES = {"trajectory.npz", "report.json", "plan.json", "costmap.npz", "terrain.npz"}
REPLAY_FILES = {"replay.npz", "replay.json", "replay.png"}
STATIC_PICTURES = {"top_view.png", "joints.png", "forces.png", "body.png"}


def listing(folder: Path) -> list[str]:
    """Every path under ``folder``, relative, sorted (hidden files included)."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.fixture(scope="module")
def short_walk(tmp_path_factory):
    """flat.toml shortened to 0.3 m (4 phases, 4 knots a phase), planned from an empty cwd."""
    cwd = tmp_path_factory.mktemp("empty_cwd")
    before = Path.cwd()
    os.chdir(cwd)
    try:
        result = hexopt.plan(
            problems_dir() / "flat.toml", goal=(0.3, 0.0), knots_per_phase=4, replay=False
        )
    finally:
        os.chdir(before)
    return cwd, result


def test_plan_writes_nothing(short_walk):
    """hexopt.plan runs the whole pipeline in memory: the cwd (where out/flat would go) stays
    empty and the problem's output folder is not created."""
    cwd, result = short_walk
    assert result.problem.output_dir == Path("out/flat")  # relative to that cwd
    assert listing(cwd) == []


def test_plan_result_holds_every_stage(short_walk):
    """The result holds terrain, cost map, plan, trajectory, verification, solver facts and the
    time of every stage; a converged and verified run is ok."""
    _, result = short_walk
    assert result.converged and result.verified and result.ok, result.verification.format_table()
    assert result.verdict == "verified"  # not replayed
    assert result.replay is None
    assert isinstance(result.terrain, hexopt.HeightMap)
    assert result.costmap.cost.shape == result.terrain.heights.shape
    assert len(result.plan.phases) == 4
    assert result.trajectory.knots.n == 4 * 4 + 1
    assert result.solver["converged"] is True and result.solver["iterations"] > 0
    assert list(result.timings) == [
        "terrain", "robot", "cost map", "footsteps", "trajectory NLP", "verification",
    ]  # fmt: skip
    assert all(seconds >= 0.0 for seconds in result.timings.values())


def test_write_then_verify_the_file(short_walk, tmp_path):
    """write() puts the data files and pictures in place, and the written trajectory, loaded
    and verified on its own, passes every check; its stage lines continue the run's count
    to one total (the files, then the pictures)."""
    _, result = short_walk
    lines: list[str] = []
    written = result.write(tmp_path / "out", pictures="static", echo=lines.append)
    assert [line for line in lines if line.startswith("[")] == [
        "[7/8] files ...",
        "[8/8] pictures ...",
    ]
    assert set(written.files) == DATA_FILES | STATIC_PICTURES
    assert set(os.listdir(tmp_path / "out")) == set(written.files)  # no staging left behind
    report = hexopt.verify_trajectory(hexopt.load_trajectory(tmp_path / "out" / "trajectory.npz"))
    assert report.passed, report.format_table()
    saved = json.loads((tmp_path / "out" / "report.json").read_text())
    assert saved["passed"] is True and saved["trajectory"] == "trajectory.npz"
    assert saved["summary"]["verdict"] == "verified"
    assert [s["name"] for s in saved["stages"]][-2:] == ["files", "pictures"]


def test_written_bytes_are_the_verified_bytes(short_walk, tmp_path):
    """The file written is byte for byte the one verified in memory."""
    _, result = short_walk
    result.write(tmp_path, pictures="none")
    assert (tmp_path / "trajectory.npz").read_bytes() == result.outcome.file_bytes


def test_write_replaces_stale_outputs(short_walk, tmp_path):
    """Writing over an earlier run's folder removes its stale outputs (a rejected trajectory,
    pictures not made this time) and keeps files that are not hexopt's."""
    _, result = short_walk
    (tmp_path / "trajectory.rejected.npz").write_text("old")
    (tmp_path / "walk.gif").write_text("old")
    (tmp_path / "notes.txt").write_text("mine")
    written = result.write(tmp_path, pictures="none")
    assert set(os.listdir(tmp_path)) == DATA_FILES | {"notes.txt"}
    assert set(written.files) == DATA_FILES


def test_no_way_to_the_goal_raises_and_draws_only_when_asked(tmp_path):
    """A trench wider than any stride: hexopt.plan raises PlanningError and writes nothing; the
    error draws the furthest state into a folder only when its draw_failure is called (what
    `hexopt plan` does for search_failed.png)."""
    import numpy as np

    x = np.arange(-0.5, 1.6 + 1e-9, 0.01)
    y = np.arange(-0.6, 0.6 + 1e-9, 0.01)
    gx, _ = np.meshgrid(x, y)
    heights = np.where(np.abs(gx - 0.8) < 0.25, -0.2, 0.0)
    trench = hexopt.HeightMap(heights, 0.01, (x[0], y[0]), name="trench")
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    before = Path.cwd()
    os.chdir(cwd)
    try:
        with pytest.raises(hexopt.PlanningError, match="no path to the goal") as info:
            hexopt.plan(problems_dir() / "flat.toml", terrain=trench, goal=(1.2, 0.0))
    finally:
        os.chdir(before)
    assert listing(cwd) == []
    assert info.value.draw_failure is not None
    picture = info.value.draw_failure(tmp_path / "out")
    assert picture == tmp_path / "out" / "search_failed.png" and picture.stat().st_size > 0


def test_unknown_option_is_a_config_error_naming_it():
    """An option that is no field of [trajopt], [planner] or [gait] is refused before any work."""
    with pytest.raises(hexopt.ConfigError, match="knots_per_phse"):
        hexopt.plan(problems_dir() / "flat.toml", knots_per_phse=4)


def test_option_values_are_validated_by_their_section():
    """A value out of range is refused by the options dataclass it belongs to."""
    with pytest.raises(hexopt.ConfigError, match="knots_per_phase"):
        hexopt.plan(problems_dir() / "flat.toml", knots_per_phase=0)


def test_bad_pictures_level_is_refused(short_walk, tmp_path):
    """write() refuses an unknown pictures level before writing anything."""
    _, result = short_walk
    with pytest.raises(hexopt.ConfigError, match="pictures"):
        result.write(tmp_path / "out", pictures="movie")
    assert not (tmp_path / "out").exists()


def test_hexopt_exports_the_api():
    """Every name of hexopt.api's __all__ is an attribute of hexopt (loaded on first use), and
    every error type of hexopt.errors is exported too."""
    import hexopt.api

    assert set(hexopt._API) == set(hexopt.api.__all__)
    for name in hexopt.api.__all__:
        assert getattr(hexopt, name) is getattr(hexopt.api, name)
    assert {k.__name__ for k in _error_types() if issubclass(k, hexopt.HexoptError)} <= set(
        hexopt.__all__
    )


def test_errors_carry_no_exit_codes():
    """Exit codes live in the command line only: no error class defines one."""
    assert not any(hasattr(kind, "exit_code") for kind in _error_types())


def _error_types() -> list[type]:
    return [v for v in vars(hexopt.errors).values() if isinstance(v, type)]


@pytest.mark.slow
def test_flat_plan_in_memory_then_write_matches_hexopt_plan(tmp_path):
    """Done-when of issue 16: hexopt.plan("problems/flat.toml") converges, verifies and walks
    without writing a file; write() writes the same files as `hexopt plan`; the written
    trajectory passes verification on its own."""
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    before = Path.cwd()
    os.chdir(cwd)
    try:
        result = hexopt.plan(problems_dir() / "flat.toml")
        assert listing(cwd) == []
        assert result.converged and result.verified, result.verification.format_table()
        assert result.replay is not None and result.verdict == "verified-walks"
        written = result.write(tmp_path / "api", pictures="static")
        code = main(["plan", str(problems_dir() / "flat.toml"), "--out", str(tmp_path / "cli"),
                     "--pictures", "static", "--quiet"])  # fmt: skip
    finally:
        os.chdir(before)
    assert code == 0
    assert set(written.files) == set(os.listdir(tmp_path / "cli"))
    assert set(written.files) >= DATA_FILES | REPLAY_FILES | STATIC_PICTURES
    path = tmp_path / "api" / "trajectory.npz"
    assert hexopt.verify_trajectory(hexopt.load_trajectory(path)).passed
