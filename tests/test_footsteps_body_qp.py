import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexopt.footsteps.body_qp import com_xy, feet_in_base, refine_body_pose, rotation_zyx
from hexopt.footsteps.support import stability_margin
from hexopt.footsteps.walker import LegGeometry

TRIPOD_A = np.array([True, False, True, False, True, False])


@pytest.fixture(scope="module")
def geom(robot):
    return LegGeometry.from_robot(robot)


def standing_feet(geom, slope=0.0, shift=(0.0, 0.0)):
    feet = geom.nominal_feet.copy()
    feet[:, 2] = slope * feet[:, 0]
    feet[:, :2] += shift
    return feet


def test_rotation_is_zyx():
    """rotation_zyx is Rz(yaw) Ry(pitch) Rx(roll), orthonormal; feet_in_base inverts it."""
    R = rotation_zyx(0.1, -0.2, 0.3)
    assert R @ R.T == pytest.approx(np.eye(3))
    assert R[:, 0] @ [0, 0, 1] == pytest.approx(-np.sin(-0.2))
    p = np.array([[0.3, -0.2, 0.1]])
    world = p @ R.T + [1, 2, 3]
    assert feet_in_base(world, np.array([1, 2, 3]), np.array([0.1, -0.2, 0.3])) == pytest.approx(p)


def test_flat_ground_keeps_the_body_level(geom):
    """On flat ground, with feet at their nominal spots, the QP keeps the body level at the
    nominal height over the feet."""
    feet = standing_feet(geom)
    pose = refine_body_pose(geom, feet, TRIPOD_A, ~TRIPOD_A, np.array([0.01, 0.0, 0.2]), 0.0, 0.02)
    assert pose.status == "solved" and pose.scale == 1.0
    assert pose.rpy[:2] == pytest.approx([0, 0], abs=1e-3)
    assert pose.position[2] == pytest.approx(geom.body_height, abs=2e-3)


def test_body_levels_to_a_slope(geom):
    """On footholds on a 0.15 rad incline the body pitches nose-up toward the incline."""
    slope = np.tan(0.15)
    feet = standing_feet(geom, slope=slope)
    pose = refine_body_pose(
        geom, feet, np.ones(6, bool), np.ones(6, bool), np.array([0, 0, geom.body_height]), 0.0,
        0.02,
    )  # fmt: skip
    assert pose.scale > 0
    assert -0.15 - 0.03 < pose.rpy[1] < -0.15 / 2


@settings(max_examples=30)
@given(st.floats(-0.03, 0.03), st.floats(-0.03, 0.03), st.floats(-0.2, 0.2), st.floats(-0.01, 0.01))
def test_accepted_pose_is_always_feasible(robot, geom, dx, dy, slope, dz):
    """Whatever the QP returns keeps every foot reachable by the robot's IK and the centre of
    mass inside both support polygons by the margin."""
    feet = standing_feet(geom, slope=slope, shift=(dx, dy))
    start = np.array([0.0, 0.0, geom.body_height + dz])
    pose = refine_body_pose(geom, feet, TRIPOD_A, ~TRIPOD_A, start, 0.0, 0.02)
    if pose.scale == 0.0:
        return  # the search pose itself was kept
    local = feet_in_base(feet, pose.position, pose.rpy)
    for k, leg in enumerate(geom.leg_names):
        assert robot.leg_ik(leg, local[k]).reachable
    com = com_xy(geom, feet, pose.position, pose.rpy)
    for stance in (TRIPOD_A, ~TRIPOD_A):
        assert stability_margin(feet, stance, com) >= 0.02 - 1e-6


def test_com_model_follows_the_legs(robot, geom):
    """The linear CoM model matches Pinocchio's CoM within 2 mm when a tripod steps 10 cm."""
    feet = geom.nominal_feet.copy()
    feet[TRIPOD_A, 0] += 0.10
    q = np.array(robot.standing_configuration(), dtype=float)
    for leg, target in zip(geom.leg_names, feet):
        q[robot.leg_q_indices(leg)] = robot.leg_ik(leg, target).q
    exact = np.asarray(robot.com(q)) - q[:3]
    shift = exact - geom.com_offset
    assert shift[0] > 0.01  # the legs' mass moves the CoM noticeably
    assert geom.com_in_base(feet) == pytest.approx(exact, abs=2e-3)
