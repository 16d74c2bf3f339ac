"""The replay stage of `hexopt plan`: its files, its verdicts, and its early terrain check."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hexopt.errors import TerrainError
from hexopt.pipeline.replay_stage import (
    VERDICTS,
    check_replay_possible,
    replay_in_memory,
    replay_verdict,
)
from hexopt.terrain import HeightMap, make_terrain
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.static import standing_trajectory


def test_replay_stage_runs_in_memory_then_writes_the_replay_files(robot, tmp_path):
    """The stage replays in memory, writing nothing; write() leaves replay.npz/json/png."""
    standing = standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))
    outcome = replay_in_memory(standing, robot)
    assert outcome.walks and outcome.failures == ()
    assert list(tmp_path.iterdir()) == []
    files = outcome.write(tmp_path, video=False)
    assert set(files.files) == {"replay.npz", "replay.json", "replay.png"} and files.video is None
    assert json.loads((tmp_path / "replay.json").read_text())["walks"] is True
    entry = outcome.to_dict(files)
    assert entry["controller"] == "ff+pd" and entry["fell"] is False
    assert entry["files"] == sorted(files.files)


def test_verdicts_tell_walking_from_failing_in_simulation():
    """Only a verified run is judged by its replay; a failing replay is never an OK verdict."""
    assert replay_verdict("verified", True) == "verified-walks"
    assert replay_verdict("verified", False) == "verified-fails-in-simulation"
    assert replay_verdict("verified", None) == "verified"
    assert replay_verdict("verification-failed", True) == "verification-failed"
    assert VERDICTS["verified-fails-in-simulation"].startswith("FAILED")


def test_twisted_terrain_at_a_foothold_stops_the_run_before_the_nlp(robot):
    """A cell the height field cannot represent under a planned foothold is a TerrainError."""
    flat = make_terrain("flat", length=1.5, width=1.2)
    plan = tripod_walk_plan(robot, flat, n_steps=2, step_length=0.08)
    check_replay_possible(flat, plan)  # flat ground is fine
    iy, ix = flat.cell_of(*plan.phases[0].footholds[0, :2])
    heights = np.array(flat.heights)
    heights[iy, ix] = 0.10  # a 10 cm spike: its cells twist 5 cm, 1.25 cm on a 2x grid
    spiky = HeightMap(heights, flat.resolution, flat.origin, name="spike")
    with pytest.raises(TerrainError, match="near a foothold"):
        check_replay_possible(spiky, plan)
