"""The catalogue of bad inputs: each is one clear error naming the file and the fix, exit 2,
no traceback, and no new folders left behind."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hexopt.cli import main
from hexopt.io.terrain_file import save_terrain
from hexopt.io.trajectory_file import write_trajectory
from hexopt.paths import problems_dir, robots_dir
from hexopt.robot import load_robot
from hexopt.terrain.heightmap import HeightMap
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.static import standing_trajectory

FLAT = str(problems_dir() / "flat.toml")


def _error(capsys, argv, code=2):
    """Run ``hexopt argv``; return the error line after checking exit code and no traceback."""
    got = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == code, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.startswith("hexopt: error:")]
    assert len(lines) == 1, err
    return err


def _npz_bytes(tmp_path):
    terrain = make_terrain("flat", length=1.0, width=1.0)
    return save_terrain(terrain, tmp_path / "good.npz").read_bytes()


@pytest.fixture
def bad_terrains(tmp_path):
    """Empty, truncated and text-as-numpy terrain files."""
    good = _npz_bytes(tmp_path)
    files = {
        "empty.npz": b"",
        "truncated.npz": good[: len(good) // 2],
        "text.npz": b"heights = 1, 2, 3\n",
        "empty.npy": b"",
        "text.npy": b"not numpy\n",
    }
    np.save(tmp_path / "whole.npy", np.zeros((40, 40)))
    files["truncated.npy"] = (tmp_path / "whole.npy").read_bytes()[:300]
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    return tmp_path


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("empty.npz", "is empty"),
        ("truncated.npz", "truncated or corrupt"),
        ("text.npz", "is not a numpy .npz file"),
        ("empty.npy", "is empty"),
        ("truncated.npy", "truncated or corrupt"),
        ("text.npy", "is not a numpy .npy file"),
    ],
)
def test_bad_terrain_file_in_plan_and_terrain_make(bad_terrains, capsys, name, words):
    """``plan --terrain`` and ``terrain make`` name the file and what is wrong with it."""
    file = bad_terrains / name
    new = bad_terrains / "new"
    extra = ["--resolution", "0.01"] if name.endswith(".npy") else []
    err = _error(capsys, ["plan", FLAT, "--terrain", file, "--out", new / "out", *extra])
    assert name in err and words in err and "allow_pickle" not in err
    assert "hexopt: hint:" in err
    assert not new.exists()
    err = _error(capsys, ["terrain", "make", file, "--out", new / "map.npz", *extra])
    assert name in err and words in err
    assert not new.exists()


def test_bad_terrain_file_in_optimize(bad_terrains, capsys):
    """``optimize --terrain`` with a truncated map fails before any solve, creating nothing."""
    robot = load_robot("snake_monster")
    plan = tripod_walk_plan(robot, make_terrain("flat", length=1.0, width=1.0), n_steps=1)
    plan.save(bad_terrains / "plan.json")
    new = bad_terrains / "new"
    err = _error(
        capsys,
        ["optimize", bad_terrains / "plan.json", "--terrain", bad_terrains / "truncated.npz"]
        + ["--out", new / "out"],
    )
    assert "truncated.npz" in err
    assert not new.exists()


def test_terrain_npz_with_wrong_arrays(tmp_path, capsys):
    """A terrain .npz whose resolution is an array, or whose heights are text, is named."""
    np.savez(tmp_path / "res.npz", heights=np.zeros((5, 5)), resolution=np.ones(3))
    err = _error(capsys, ["terrain", "make", tmp_path / "res.npz", "--out", tmp_path / "o.npz"])
    assert "res.npz" in err and "resolution must be one number" in err
    np.savez(tmp_path / "txt.npz", heights=np.array([["a", "b"], ["c", "d"]]), resolution=0.01)
    err = _error(capsys, ["terrain", "make", tmp_path / "txt.npz", "--out", tmp_path / "o.npz"])
    assert "txt.npz" in err and "real numbers" in err


@pytest.fixture(scope="module")
def standing():
    robot = load_robot("snake_monster")
    return standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))


@pytest.mark.parametrize(
    ("content", "words"),
    [(b"", "is empty"), (b"{'q': 1}", "is not a numpy .npz file")],
)
def test_verify_empty_or_text_trajectory(tmp_path, capsys, content, words):
    """``hexopt verify`` of an empty or text file: exit 2 naming the file."""
    path = tmp_path / "trajectory.npz"
    path.write_bytes(content)
    err = _error(capsys, ["verify", path])
    assert "trajectory.npz" in err and words in err


def test_verify_truncated_trajectory(standing, tmp_path, capsys):
    """A trajectory file cut in half: exit 2, "truncated or corrupt"."""
    whole = write_trajectory(tmp_path / "whole.npz", standing).read_bytes()
    path = tmp_path / "cut.npz"
    path.write_bytes(whole[: len(whole) // 2])
    err = _error(capsys, ["verify", path])
    assert "cut.npz" in err and "truncated or corrupt" in err


def test_verify_q_of_the_wrong_width(standing, tmp_path, capsys):
    """``q`` with 3 columns fewer than the joints need: named, no Pinocchio error."""
    path = write_trajectory(tmp_path / "t.npz", standing.with_knots(q=standing.knots.q[:, :-3]))
    err = _error(capsys, ["verify", path])
    assert "t.npz" in err and "q has shape" in err and "18 joints" in err


@pytest.mark.parametrize("name", ["q", "v"])
def test_verify_nan_in_q_or_v(standing, tmp_path, capsys, name):
    """NaN in ``q``/``v`` is reported as NaN in that array, not as a point off the map."""
    values = getattr(standing.knots, name).copy()
    values[2, 0] = np.nan
    path = write_trajectory(tmp_path / "t.npz", standing.with_knots(**{name: values}))
    err = _error(capsys, ["verify", path])
    assert f"{name} holds NaN" in err and "outside the height map" not in err


def test_verify_with_the_wrong_robot(standing, tmp_path, capsys):
    """Verifying a hexapod trajectory with a quadruped: the robot mismatch is named."""
    path = write_trajectory(tmp_path / "t.npz", standing)
    err = _error(capsys, ["verify", path, "--robot", "solo12"])
    assert "do not match the trajectory" in err


def test_tiny_map_hint_is_not_an_empty_interval(tmp_path, capsys):
    """A map smaller than the robot's footprint says so instead of an empty interval."""
    save_terrain(HeightMap(np.zeros((11, 11)), 0.01, (-0.05, -0.05)), tmp_path / "tiny.npz")
    err = _error(capsys, ["plan", FLAT, "--terrain", tmp_path / "tiny.npz", "--out",
                          tmp_path / "new" / "out"])  # fmt: skip
    assert "smaller than the robot" in err
    assert not (tmp_path / "new").exists()


def test_cli_resolution_error_blames_the_option(tmp_path, capsys):
    """A bad ``--resolution`` is blamed on the option, not on the problem file."""
    np.save(tmp_path / "map.npy", np.zeros((200, 200)))
    err = _error(capsys, ["plan", FLAT, "--terrain", tmp_path / "map.npy", "--resolution", "-1",
                          "--out", tmp_path / "new" / "out"])  # fmt: skip
    assert "--resolution" in err and "flat.toml" not in err


def test_missing_model_in_problem_file_names_the_key(tmp_path, capsys):
    """A missing ``[costmap] model`` file names the key in the problem file, not ``--model``."""
    text = Path(FLAT).read_text().replace('model = "default"', 'model = "missing.joblib"')
    (tmp_path / "p.toml").write_text(text)
    err = _error(capsys, ["plan", tmp_path / "p.toml", "--out", tmp_path / "new" / "out"])
    assert "p.toml" in err and "costmap" in err and "--model" not in err


def test_absurd_heights_are_rejected_before_any_solve(tmp_path, capsys):
    """A constant 1e6 m map (or a 100 m cliff) is rejected against the robot's size."""
    save_terrain(HeightMap(np.full((120, 250), 1e6), 0.01, (-0.5, -0.6)), tmp_path / "high.npz")
    err = _error(capsys, ["plan", FLAT, "--terrain", tmp_path / "high.npz", "--out",
                          tmp_path / "new" / "out"])  # fmt: skip
    assert "high.npz" in err or "heights" in err
    assert "robot" in err
    assert "[3/" not in capsys.readouterr().err  # stopped before the cost map
    heights = np.zeros((120, 250))
    heights[:, 125:] = 100.0
    save_terrain(HeightMap(heights, 0.01, (-0.5, -0.6)), tmp_path / "cliff.npz")
    err = _error(capsys, ["plan", FLAT, "--terrain", tmp_path / "cliff.npz", "--out",
                          tmp_path / "new" / "out"])  # fmt: skip
    assert "span" in err
    assert not (tmp_path / "new").exists()


def test_five_leg_urdf_is_reported_by_robot_check(tmp_path, capsys):
    """``hexopt robot check`` of a hexapod URDF with one leg removed warns that the tripod
    gait cannot walk it, and ``hexopt plan`` with a tripod stops naming the gait (not "more
    level ground" from deep inside the footstep search)."""
    import xml.etree.ElementTree as ET

    robot = load_robot("snake_monster")
    root = ET.parse(robots_dir() / "snake_monster" / "snake_monster.urdf").getroot()
    leg = robot.leg_names[-1]
    doomed = {j for j in robot.leg_joints(leg)} | {robot.foot_frames[-1]}
    links = set()
    for joint in list(root.findall("joint")):
        if joint.get("name") in doomed or joint.find("child").get("link") in links:
            links.add(joint.find("child").get("link"))
            root.remove(joint)
    for joint in list(root.findall("joint")):  # joints below removed links
        if joint.find("parent").get("link") in links:
            links.add(joint.find("child").get("link"))
            root.remove(joint)
    for link in list(root.findall("link")):
        if link.get("name") in links:
            root.remove(link)
    path = tmp_path / "five.urdf"
    ET.ElementTree(root).write(path)
    assert len(load_robot(str(path)).leg_names) == 5
    main(["robot", "check", str(path)])
    out = capsys.readouterr().out
    assert "3 left and 2 right" in out and "gait type 'wave'" in out
    problem = tmp_path / "five.toml"
    text = Path(FLAT).read_text().replace('name = "snake_monster"', f'urdf = "{path}"')
    problem.write_text(text)
    err = _error(capsys, ["plan", problem, "--out", tmp_path / "new" / "out"])
    assert "gait.type" in err and "more level ground" not in err


def test_trajectory_robot_name_unknown(standing, tmp_path, capsys):
    """A trajectory naming a robot that does not exist: the unknown robot is named."""
    path = write_trajectory(tmp_path / "t.npz", replace(standing, robot="no_such_robot"))
    err = _error(capsys, ["verify", path])
    assert "no_such_robot" in err
