"""``hexopt robot info`` and ``hexopt robot check`` report what a user needs, with exit codes."""

from __future__ import annotations

import json

import pytest
from test_robot_errors import leg_urdf

from hexopt.cli import main
from hexopt.robot.check import check_robot
from hexopt.robot.description import example_robot_data_dir


@pytest.mark.parametrize("name", ["snake_monster", "solo12", "anymal", "hyq"])
def test_info_prints_dof_mass_legs_limits(name, capsys):
    """`robot info NAME` exits 0 and prints DoF, mass, every leg and joint, and the statics."""
    assert main(["robot", "info", name]) == 0
    out = capsys.readouterr().out
    assert "nq=" in out and "mass" in out and "nominal body height" in out
    assert "static torques" in out and "NOT FEASIBLE" not in out


def test_info_json_matches_robot(tmp_path, capsys):
    """`robot info --json` writes the same facts as the Robot API, tripods included."""
    from hexopt.robot import load_robot

    path = tmp_path / "info.json"
    assert main(["robot", "info", "snake_monster", "--json", str(path)]) == 0
    info = json.loads(path.read_text())
    robot = load_robot("snake_monster")
    assert info["nj"] == robot.nj and info["mass_kg"] == pytest.approx(robot.mass)
    assert [leg["name"] for leg in info["legs"]] == list(robot.leg_names)
    assert [j["name"] for j in info["joints"]] == list(robot.joint_names)
    assert set(info["static_stance"]) == {"all feet", "tripod 1", "tripod 2"}
    tripod = info["static_stance"]["tripod 1"]
    assert len(tripod["legs"]) == 3 and tripod["feasible"]
    assert sum(tripod["forces_N"]) == pytest.approx(robot.mass * 9.81, rel=1e-3)


def test_info_on_bare_urdf(capsys):
    """`robot info` takes a URDF path; legs are discovered from its *_FOOT frames."""
    urdf = example_robot_data_dir() / "anymal_b_simple_description/robots/anymal.urdf"
    assert main(["robot", "info", str(urdf)]) == 0
    assert "LF_FOOT" in capsys.readouterr().out


def test_check_good_robot_has_nothing_missing(capsys):
    """`robot check` on the shipped hexapod finds nothing missing and exits 0."""
    assert main(["robot", "check", "snake_monster"]) == 0
    out = capsys.readouterr().out
    assert "0 missing" in out and "analytic IK" in out


def test_check_reports_missing_feet(tmp_path, capsys):
    """A URDF without foot frames: `robot check` names what is missing and exits 1."""
    path = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 0 1")] * 3, legs=("a_toe", "b_toe"))
    assert main(["robot", "check", str(path)]) == 1
    assert "no foot frames" in capsys.readouterr().out


def test_check_reports_unsolvable_leg():
    """The 8-DoF Solo (2 joints per leg) is reported: its legs' IK is not solvable."""
    urdf = example_robot_data_dir() / "solo_description/robots/solo.urdf"
    findings = check_robot(urdf)
    assert [f.level for f in findings] == ["missing"]
    assert "not solvable" in findings[0].message


def test_check_warns_about_placeholders_and_centred_feet():
    """Solo-12's bare URDF has placeholder limits; HyQ's feet are sphere centres: warnings."""
    robots = example_robot_data_dir()
    solo = check_robot(robots / "solo_description/robots/solo12.urdf")
    assert any(f.level == "warning" and "placeholder" in f.message for f in solo)
    hyq = check_robot(robots / "hyq_description/robots/hyq_no_sensors.urdf")
    assert any(f.level == "warning" and "sphere_center" in f.message for f in hyq)
    assert not any(f.level == "missing" for f in solo + hyq)


def test_check_missing_file_exits_nonzero(tmp_path, capsys):
    """`robot check` on a missing file reports it and exits 1 (no traceback)."""
    assert main(["robot", "check", str(tmp_path / "nope.urdf")]) == 1
    assert "not found" in capsys.readouterr().out


def test_info_unknown_robot_is_one_line_error(capsys):
    """`robot info` with an unknown name: one error line with the known robots, exit 2."""
    assert main(["robot", "info", "robodog"]) == 2
    err = capsys.readouterr().err
    assert "unknown robot" in err and "snake_monster" in err
