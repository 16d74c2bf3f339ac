"""Bad robot input gives one clear hexopt error; also the synthetic-URDF builder other tests use."""

from __future__ import annotations

from pathlib import Path

import pytest

from hexopt.errors import InputFileError, RobotModelError, UnknownRobotError
from hexopt.robot import load_robot

_INERTIAL = (
    '<inertial><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" '
    'iyz="0"/></inertial>'
)


def _link(name: str, mass: float = 0.2) -> str:
    return f'<link name="{name}">{_INERTIAL.format(m=mass, i=1e-3)}</link>\n'


def _joint(name: str, parent: str, child: str, xyz: str, axis: str, kind: str, rpy: str) -> str:
    limit = '<limit lower="-1.5" upper="1.5" effort="10" velocity="5"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}</joint>\n'
    )


def leg_urdf(
    path: Path,
    joints: list[tuple[str, str]],
    *,
    legs: tuple[str, ...] = ("a_foot", "b_foot"),
    foot_sphere: float | None = 0.02,
    rpy: str = "0.1 -0.2 0.3",
) -> Path:
    """Write a URDF whose legs each have ``joints`` = [(type, axis)], ending at ``legs`` frames.

    Offsets and mount rotations (``rpy`` of every joint) are generic by default (not
    axis-aligned), so the legs exercise the general code paths; the last link of each leg
    carries a collision sphere of radius ``foot_sphere``.
    """
    text = '<?xml version="1.0"?>\n<robot name="synthetic">\n' + _link("base_link", 2.0)
    for k, foot in enumerate(legs):
        parent = "base_link"
        side = 1 if k % 2 == 0 else -1
        for j, (kind, axis) in enumerate(joints):
            child = f"{foot}_l{j}"
            xyz = f"0.05 {side * 0.08} 0.0" if j == 0 else "0.03 0.01 -0.12"
            text += _joint(f"{foot}_j{j}", parent, child, xyz, axis, kind, rpy) + _link(child)
            parent = child
        sphere = (
            f'<collision><geometry><sphere radius="{foot_sphere}"/></geometry></collision>'
            if foot_sphere
            else ""
        )
        text += _joint(f"{foot}_fix", parent, foot, "0.0 0.0 -0.1", "1 0 0", "fixed", rpy)
        text += f'<link name="{foot}">{_INERTIAL.format(m=0.01, i=1e-6)}{sphere}</link>\n'
    path.write_text(text + "</robot>\n")
    return path


def test_unknown_name_lists_known_robots():
    """An unknown robot name is an UnknownRobotError naming the shipped robots."""
    with pytest.raises(UnknownRobotError) as info:
        load_robot("no_such_robot")
    assert "snake_monster" in info.value.known


def test_missing_urdf_file(tmp_path):
    """A .urdf path that does not exist is an InputFileError naming the path."""
    with pytest.raises(InputFileError) as info:
        load_robot(tmp_path / "missing.urdf")
    assert info.value.path == tmp_path / "missing.urdf"


def test_malformed_urdf(tmp_path):
    """A URDF that is not well-formed XML is an InputFileError saying it is malformed."""
    path = tmp_path / "bad.urdf"
    path.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(InputFileError, match="malformed"):
        load_robot(path)


def test_not_a_urdf(tmp_path):
    """An XML file whose root is not <robot> is rejected."""
    path = tmp_path / "other.urdf"
    path.write_text("<sdf><model/></sdf>")
    with pytest.raises(InputFileError, match="not a URDF"):
        load_robot(path)


def test_no_foot_frames(tmp_path):
    """A URDF without *_foot links is a RobotModelError that says how to name the feet."""
    path = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 0 1")] * 3, legs=("a_toe", "b_toe"))
    with pytest.raises(RobotModelError, match="no foot frames") as info:
        load_robot(path)
    assert "_foot" in info.value.hint


def test_two_joint_leg_is_not_solvable(tmp_path):
    """A leg with fewer than 3 joints cannot place a 3-D foot: a RobotModelError names it."""
    path = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 0 1"), ("revolute", "0 1 0")])
    with pytest.raises(RobotModelError, match="not solvable") as info:
        load_robot(path)
    assert "'a'" in str(info.value)


def test_continuous_joint_is_rejected(tmp_path):
    """Continuous (unbounded) joints are reported as unsupported with a fix."""
    path = leg_urdf(tmp_path / "r.urdf", [("continuous", "0 0 1")] + [("revolute", "0 1 0")] * 2)
    with pytest.raises(RobotModelError, match="unsupported") as info:
        load_robot(path)
    assert info.value.hint


def test_description_with_unknown_key(tmp_path):
    """A robot.toml with an unknown key is an InputFileError listing the allowed keys."""
    urdf = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 0 1")] * 3)
    toml = tmp_path / "robot.toml"
    toml.write_text(f'[robot]\nurdf = "{urdf.name}"\nfriction = 0.5\n')
    with pytest.raises(InputFileError, match="friction") as info:
        load_robot(toml)
    assert "mu" in info.value.hint


def test_description_naming_missing_foot(tmp_path):
    """A [[legs]] entry whose foot frame does not exist is a RobotModelError naming it."""
    urdf = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 0 1")] * 3)
    toml = tmp_path / "robot.toml"
    toml.write_text(f'[robot]\nurdf = "{urdf.name}"\n[[legs]]\nname = "x"\nfoot = "nowhere"\n')
    with pytest.raises(RobotModelError, match="nowhere"):
        load_robot(toml)


def test_cli_reports_error_in_one_line(tmp_path, capsys):
    """`hexopt robot info` on a malformed URDF prints one error line and exits non-zero."""
    from hexopt.cli import main

    path = tmp_path / "bad.urdf"
    path.write_text("<robot")
    assert main(["robot", "info", str(path)]) != 0
    err = capsys.readouterr().err
    assert err.startswith("hexopt: error:") and "Traceback" not in err


def test_planar_leg_is_not_solvable(tmp_path):
    """Three parallel joint axes move the foot in a plane only: a RobotModelError says so."""
    path = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 1 0")] * 3, rpy="0 0 0")
    with pytest.raises(RobotModelError, match="only 2 direction") as info:
        load_robot(path)
    assert "not solvable" in str(info.value)
