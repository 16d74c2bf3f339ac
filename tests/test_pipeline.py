"""Tests of hexopt.pipeline's own logic: overrides, input checks and all-or-nothing outputs."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from hexopt.errors import ConfigError, OutputError, TerrainError
from hexopt.io.terrain_file import save_terrain
from hexopt.paths import problems_dir
from hexopt.pipeline import (
    OUTPUT_FILES,
    check_endpoints,
    customise_problem,
    footprint_margins,
    prepare_output,
    publish,
    staging_dir,
)
from hexopt.pipeline.problem import load_problem
from hexopt.terrain import HeightMap


@pytest.fixture()
def problem():
    return load_problem(problems_dir() / "default.toml")


#: A 0.2 m x 0.1 m rectangle of feet (base frame), as a standing robot's footprint.
FEET = np.array([[0.1, 0.05], [0.1, -0.05], [-0.1, 0.05], [-0.1, -0.05]])


def flat_map(nx: int = 101, ny: int = 61, origin=(-0.5, -0.3)) -> HeightMap:
    return HeightMap(np.zeros((ny, nx)), 0.01, origin, name="flat test map")


def test_goal_override_keeps_the_file_tolerance(problem):
    """--goal X Y moves the goal centre and keeps the problem file's tolerance."""
    moved = customise_problem(problem, goal=(0.7, -0.1))
    assert (moved.goal.x, moved.goal.y) == (0.7, -0.1)
    assert moved.goal.tolerance == problem.goal.tolerance
    assert moved.start == problem.start


def test_goal_override_rejects_non_finite(problem):
    """A NaN goal is a ConfigError naming the goal."""
    with pytest.raises(ConfigError, match="goal"):
        customise_problem(problem, goal=(float("nan"), 0.0))


def test_terrain_override_loads_the_user_file(tmp_path, problem):
    """--terrain FILE replaces [terrain]; the built map is the file's map."""
    mine = flat_map()
    save_terrain(mine, tmp_path / "mine.npz")
    custom = customise_problem(problem, terrain_file=tmp_path / "mine.npz")
    built = custom.build_terrain()
    np.testing.assert_array_equal(built.heights, mine.heights)
    assert built.origin == mine.origin


def test_terrain_override_passes_image_options(tmp_path, problem):
    """--resolution and --height-range reach the image loader: white maps to the top height."""
    from PIL import Image

    pixels = np.zeros((40, 80), dtype=np.uint8)
    pixels[:, 40:] = 255
    Image.fromarray(pixels, mode="L").save(tmp_path / "map.png")
    custom = customise_problem(
        problem,
        terrain_file=tmp_path / "map.png",
        terrain_options={"resolution": 0.02, "height_range": (0.0, 0.05), "origin": None},
    )
    built = custom.build_terrain()
    assert built.resolution == 0.02 and built.shape == (40, 80)
    assert built.heights.max() == pytest.approx(0.05) and built.heights.min() == 0.0


@pytest.mark.parametrize(
    ("label", "goal", "reason"),
    [
        ("goal", (5.0, 0.0), "off the map"),
        ("goal", (0.45, 0.0), "too close to its edge"),
        ("goal", (0.2, 0.27), "too close to its edge"),
    ],
)
def test_endpoints_off_the_map_are_named(problem, label, goal, reason):
    """A goal off the map, or within the robot's footprint of its edge, is named with the reason."""
    custom = customise_problem(problem, goal=goal)
    with pytest.raises(TerrainError, match=f"the {label} .* is {reason}") as info:
        check_endpoints(flat_map(), custom, FEET)
    assert "--goal" in info.value.hint


def test_endpoints_inside_pass(problem):
    """Start and goal inside the map by more than the margin pass."""
    check_endpoints(flat_map(), customise_problem(problem, goal=(0.2, 0.0)), FEET)


def test_footprint_turns_with_the_heading():
    """Turned by 90 degrees, the footprint's x and y half-extents swap."""
    assert footprint_margins(FEET, 0.0) == pytest.approx((0.1, 0.05))
    assert footprint_margins(FEET, np.pi / 2) == pytest.approx((0.05, 0.1))


def test_start_off_the_map_is_named(problem):
    """A start off the map is reported as the start, not the goal."""
    shifted = flat_map(origin=(0.5, -0.3))
    with pytest.raises(TerrainError, match="the start"):
        check_endpoints(shifted, customise_problem(problem, goal=(1.0, 0.0)), FEET)


def test_prepare_output_rejects_a_folder_under_a_file(tmp_path):
    """An output folder that cannot be created (its parent is a file) is an OutputError."""
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError):
        prepare_output(tmp_path / "file" / "out")
    with pytest.raises(OutputError, match="not a folder"):
        prepare_output(tmp_path / "file")


def test_staging_is_removed_when_the_run_fails(tmp_path):
    """An error inside the staging block leaves neither the staging folder nor the output."""
    out = tmp_path / "out"
    with pytest.raises(RuntimeError), staging_dir(out) as staged:
        (staged / "report.json").write_text("{}")
        raise RuntimeError("stage failed")
    assert list(tmp_path.iterdir()) == []


def test_publish_moves_everything_and_drops_stale_outputs(tmp_path):
    """Publishing into an existing folder replaces our files, drops stale ones, keeps the user's."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "trajectory.npz").write_text("old success")
    (out / "notes.txt").write_text("user file")
    with staging_dir(out) as staged:
        (staged / "trajectory.rejected.npz").write_text("new failure")
        (staged / "report.json").write_text("{}")
        names = publish(staged, out)
    assert names == ("report.json", "trajectory.rejected.npz")
    assert sorted(p.name for p in out.iterdir()) == [
        "notes.txt",
        "report.json",
        "trajectory.rejected.npz",
    ]
    assert [p for p in tmp_path.iterdir() if p.name.startswith(".")] == []
    assert "trajectory.npz" in OUTPUT_FILES


def test_publish_creates_the_folder_by_rename(tmp_path):
    """A new output folder is the staging folder renamed: all files appear at once."""
    out = tmp_path / "new"
    with staging_dir(out) as staged:
        (staged / "plan.json").write_text("{}")
        publish(staged, out)
    assert [p.name for p in out.iterdir()] == ["plan.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new"]
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o777 & ~umask


def test_json_safe_makes_report_values_writable():
    """Numpy scalars/arrays become Python values, NaN a string, unknown objects their str."""
    import json

    from hexopt.pipeline.report import json_safe

    value = {"a": np.float64(1.5), "b": np.arange(3), "c": float("nan"), "d": Path("x"), 1: (2,)}
    safe = json_safe(value)
    assert safe == {"a": 1.5, "b": [0, 1, 2], "c": "nan", "d": "x", "1": [2]}
    json.dumps(safe, allow_nan=False)


def test_count_steps_counts_swing_legs():
    """A plan's steps are its swing legs summed over phases (an all-feet-down phase adds none)."""
    from hexopt.footsteps.plan import BodyPose, FootstepPlan, Phase
    from hexopt.pipeline import count_steps

    feet = np.zeros((3, 3))
    body = BodyPose((0.0, 0.0, 0.2))
    phases = tuple(
        Phase(0.5, swing, feet, np.zeros(3), body, 0.05) for swing in [("a", "b"), (), ("c",)]
    )
    plan = FootstepPlan("r", ("a", "b", "c"), feet, body, phases, "t.npz", 0.8, {})
    assert count_steps(plan) == 3
