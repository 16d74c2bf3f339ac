import numpy as np
import pytest

from hexopt.errors import InputFileError
from hexopt.io.trajectory_file import TRAJECTORY_FORMAT, load_trajectory, write_trajectory
from hexopt.robot import load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.static import standing_trajectory


@pytest.fixture(scope="module")
def trajectory():
    robot = load_robot("snake_monster")
    return standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))


def test_roundtrip_keeps_every_array(tmp_path, trajectory):
    """Writing then loading gives back the same arrays, names, terrain and metadata."""
    path = write_trajectory(tmp_path / "trajectory.npz", trajectory)
    back = load_trajectory(path)
    for grid, grid_back in ((trajectory.knots, back.knots), (trajectory.dense, back.dense)):
        for name in ("t", "q", "v", "a", "tau", "forces", "contact", "feet", "com", "footholds"):
            np.testing.assert_array_equal(getattr(grid, name), getattr(grid_back, name))
    assert back.joint_names == trajectory.joint_names
    assert back.foot_names == trajectory.foot_names
    np.testing.assert_array_equal(back.terrain.heights, trajectory.terrain.heights)
    assert back.terrain.origin == trajectory.terrain.origin
    assert back.mu == trajectory.mu and back.settings == trajectory.settings
    assert back.solver == trajectory.solver
    assert not back.robot_urdf.startswith("/")


def test_file_has_the_design_names(tmp_path, trajectory):
    """The .npz holds the DESIGN.md arrays, their dense_ copies and the metadata keys."""
    path = write_trajectory(tmp_path / "t.npz", trajectory)
    with np.load(path) as data:
        keys = set(data.files)
        assert str(data["format"]) == TRAJECTORY_FORMAT
    grid = {"t", "q", "v", "a", "tau", "forces", "contact", "feet", "com", "footholds"}
    meta = {
        "joint_names",
        "foot_names",
        "robot",
        "terrain_heights",
        "terrain_resolution",
        "terrain_origin",
        "mu",
        "integration",
    }
    assert grid | {f"dense_{k}" for k in grid} | meta <= keys


def test_bad_files_raise_input_errors(tmp_path):
    """A missing file, a non-npz and a foreign npz raise InputFileError naming the path."""
    with pytest.raises(InputFileError):
        load_trajectory(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_text("not a zip")
    with pytest.raises(InputFileError):
        load_trajectory(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(InputFileError, match="not a hexopt trajectory"):
        load_trajectory(tmp_path / "other.npz")
