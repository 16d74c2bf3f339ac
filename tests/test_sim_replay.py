"""Replaying trajectories in MuJoCo: a good plan walks, a broken one falls, bad input is refused."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from hexopt.cli import main
from hexopt.errors import RobotModelError
from hexopt.io.trajectory_file import load_trajectory, write_trajectory
from hexopt.pipeline.trajectory import optimize_to_folder
from hexopt.robot import load_robot
from hexopt.sim.replay import replay_trajectory
from hexopt.terrain import HeightMap, make_terrain
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.static import standing_trajectory

REPLAY_FILES = {"replay.npz", "replay.json", "replay.png", "replay.gif"}


@pytest.fixture(scope="module")
def standing(robot):
    return standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0), duration=1.0)


@pytest.fixture(scope="module")
def walk_file(tmp_path_factory, robot):
    """A verified 2-step tripod walk on flat ground (the optimiser's own output file; slow)."""
    flat = make_terrain("flat", length=1.5, width=1.2)
    plan = tripod_walk_plan(robot, flat, n_steps=2, step_length=0.08)
    out = tmp_path_factory.mktemp("walk")
    files = optimize_to_folder(plan, flat, robot, TrajoptOptions(knots_per_phase=4), out)
    assert files.outcome.passed
    return files.trajectory_path


def test_standing_robot_stays_put_and_carries_its_weight(robot, standing):
    """Standing still: no fall, body within 5 mm, feet within 2 mm, the ground carries m·g."""
    result = replay_trajectory(standing, robot, record_interval=0.01)
    m = result.metrics
    assert not m.fell and m.walks
    assert m.body_position_error_max < 5e-3 and m.stance_slip_max < 2e-3
    weight = robot.mass * 9.81
    total = result.forces[-10:].sum(axis=1).mean(axis=0)
    assert abs(total[2] - weight) < 0.02 * weight and np.all(np.abs(total[:2]) < 0.02 * weight)
    assert m.missed_footholds == 0 and m.torque_saturation_fraction == 0.0


@pytest.mark.slow
def test_planned_walk_walks_in_simulation(robot, walk_file):
    """The verified flat walk, replayed with torques + PD, meets every bound of WalkCriteria."""
    result = replay_trajectory(load_trajectory(walk_file), robot)
    m = result.metrics
    assert m.walks, m.failures()
    assert m.touchdowns > 0 and m.contact_lost_fraction < 0.05


@pytest.mark.slow
def test_zeroed_torques_feed_forward_only_falls(robot, walk_file):
    """The same walk with its torques zeroed, replayed feed-forward only, is reported fallen."""
    trajectory = load_trajectory(walk_file)
    broken = trajectory.with_dense(tau=np.zeros_like(trajectory.dense.tau))
    m = replay_trajectory(broken, robot, controller="ff").metrics
    assert m.fell and not m.walks and m.fall_time < m.planned_time
    assert any("fell" in reason for reason in m.failures())


def test_replay_command_writes_its_files(standing, tmp_path, capsys):
    """`hexopt replay` exits 0 on a plan that holds and writes npz, json, png and gif."""
    path = write_trajectory(tmp_path / "trajectory.npz", standing)
    out = tmp_path / "replay"
    assert main(["replay", str(path), "--out", str(out), "--quiet"]) == 0
    assert {p.name for p in out.iterdir()} == REPLAY_FILES
    summary = json.loads((out / "replay.json").read_text())
    for key in ("fell", "body_position_error_max", "body_orientation_error_max",
                "stance_slip_max", "missed_footholds", "torque_saturation_fraction"):  # fmt: skip
        assert key in summary
    assert summary["fell"] is False and summary["video"] in ("mujoco", "matplotlib")
    assert f"{summary['video']} rendering" in capsys.readouterr().out
    with np.load(out / "replay.npz") as data:
        assert data["q"].shape[1] == 25 and data["forces"].shape[1:] == (6, 3)


def test_replay_command_reports_a_fall_with_exit_6(robot, standing, tmp_path, capsys):
    """Zeroed torques replayed feed-forward only: exit 6, the verdict says it fell."""
    path = write_trajectory(
        tmp_path / "broken.npz", standing.with_dense(tau=np.zeros_like(standing.dense.tau))
    )
    out = tmp_path / "replay"
    assert main(["replay", str(path), "--controller", "ff", "--out", str(out), "--no-video"]) == 6
    assert json.loads((out / "replay.json").read_text())["fell"] is True
    assert "FAILS: fell" in capsys.readouterr().out


def test_trajectory_for_another_robot_is_refused(standing, tmp_path, capsys):
    """A snake_monster file replayed on solo12: exit 2, one clear error, no files written."""
    path = write_trajectory(tmp_path / "trajectory.npz", standing)
    out = tmp_path / "replay"
    assert main(["replay", str(path), "--robot", "solo12", "--out", str(out)]) == 2
    assert "was made for robot 'snake_monster'" in capsys.readouterr().err
    assert not out.exists()
    with pytest.raises(RobotModelError):
        replay_trajectory(standing, load_robot("solo12"))


def test_terrain_the_height_field_cannot_represent_is_refused(standing, tmp_path, capsys):
    """A sharply twisted cell under a foot: exit 2, the error names the fix, no files written."""
    terrain = standing.terrain
    iy, ix = terrain.cell_of(*standing.dense.footholds[0, 0, :2])
    heights = np.array(terrain.heights)
    heights[iy + 1, ix + 1] = heights[iy + 2, ix + 2] = 0.10  # 5 cm saddle by the foot
    twisted = replace(standing, terrain=HeightMap(heights, terrain.resolution, terrain.origin))
    path = write_trajectory(tmp_path / "trajectory.npz", twisted)
    out = tmp_path / "replay"
    assert main(["replay", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "cannot be represented as a MuJoCo height field" in err and "finer resolution" in err
    assert not out.exists()
