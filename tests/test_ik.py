"""Leg inverse kinematics: exact, within limits, vectorised, and honest about reachability."""

from __future__ import annotations

import numpy as np
import pytest
from test_robot_errors import leg_urdf

from hexopt.errors import ConfigError, RobotModelError
from hexopt.robot import load_robot

ROBOTS = ("snake_monster", "solo12", "anymal", "hyq")


@pytest.fixture(scope="module")
def robots():
    return {name: load_robot(name) for name in ROBOTS}


def random_leg_angles(robot, leg, n, seed=0):
    """Uniform joint angles of ``leg`` inside its limits (clipped to +-3 rad)."""
    j = robot.leg_q_indices(leg) - 7
    rng = np.random.default_rng(seed)
    return rng.uniform(
        np.maximum(robot.q_lower[j], -3), np.minimum(robot.q_upper[j], 3), (n, len(j))
    )


def feet_in_base(robot, leg, angles):
    """Pinocchio foot positions (base frame) of ``leg`` at each row of ``angles``."""
    out = []
    index = robot.leg_names.index(leg)
    for row in angles:
        q = robot.neutral_with(robot.nominal_joint_angles)
        q[robot.leg_q_indices(leg)] = row
        out.append(robot.foot_positions(q)[index])
    return np.array(out)


@pytest.mark.parametrize("name", ROBOTS)
def test_analytic_ik_round_trip(robots, name):
    """Every foot position reached by in-limit angles is reported reachable, and the returned
    angles put the foot there (1e-9 m) within the limits, for every leg."""
    robot = robots[name]
    for leg in robot.leg_names:
        assert robot.ik_method(leg) == "analytic"
        targets = feet_in_base(robot, leg, random_leg_angles(robot, leg, 200))
        q, reachable = robot.leg_ik_batch(leg, targets)
        assert reachable.all()
        assert np.abs(feet_in_base(robot, leg, q) - targets).max() < 1e-9
        j = robot.leg_q_indices(leg) - 7
        assert np.all(q >= robot.q_lower[j]) and np.all(q <= robot.q_upper[j])


def test_nominal_foot_returns_nominal_angles(robots):
    """The IK of a foot's nominal position is the nominal posture (branch choice)."""
    for robot in robots.values():
        for leg, foot in zip(robot.leg_names, robot.nominal_feet_in_base):
            result = robot.leg_ik(leg, foot)
            nominal = robot.nominal_joint_angles[robot.leg_q_indices(leg) - 7]
            assert result.reachable and np.allclose(result.q, nominal, atol=1e-9)


def test_far_target_is_unreachable(robots):
    """A target 1 m beyond the hip is unreachable, with the miss distance as error."""
    robot = robots["snake_monster"]
    hip = robot.hip_positions[0]
    result = robot.leg_ik("left_front", hip + [0, 1.0, -0.1])
    assert not result.reachable and result.error > 0.5


def test_target_needing_yaw_beyond_limit_is_unreachable(robots):
    """A foot at the nominal reach but yawed 1.4 rad (limit 1.05) is geometrically reachable
    only outside the joint limits: reported unreachable."""
    robot = robots["snake_monster"]
    leg = "left_middle"
    angles = np.array([[1.4, 0.0, 0.0]])
    target = robot.hip_positions[1] + np.array([-np.sin(1.4), np.cos(1.4), 0]) * 0.265
    target[2] = -0.2104
    assert np.allclose(feet_in_base(robot, leg, angles)[0], target, atol=1e-9)
    assert not robot.leg_ik(leg, target).reachable
    assert not robot.leg_ik(leg, target, method="numerical").reachable


def test_batch_matches_single(robots):
    """leg_ik_batch returns, row by row, what leg_ik returns."""
    robot = robots["anymal"]
    leg = robot.leg_names[2]
    rng = np.random.default_rng(3)
    targets = robot.nominal_feet_in_base[2] + rng.normal(scale=0.15, size=(30, 3))
    q, reachable = robot.leg_ik_batch(leg, targets)
    for row, ok, target in zip(q, reachable, targets):
        single = robot.leg_ik(leg, target)
        assert single.reachable == ok and np.allclose(single.q, row)


def test_numerical_agrees_with_analytic(robots):
    """On in-limit and out-of-reach targets the numerical IK reaches the same verdicts, and its
    reachable answers are exact."""
    robot = robots["snake_monster"]
    leg = "right_front"
    targets = feet_in_base(robot, leg, random_leg_angles(robot, leg, 15, seed=4))
    targets = np.vstack([targets, targets[:5] * 3.0])
    analytic = robot.leg_ik_batch(leg, targets, method="analytic")[1]
    q, numerical = robot.leg_ik_batch(leg, targets, method="numerical")
    assert np.array_equal(analytic, numerical)
    assert np.abs(feet_in_base(robot, leg, q[numerical]) - targets[numerical]).max() < 1e-7


def test_numerical_ik_for_non_planar_legs(tmp_path):
    """Legs the closed form does not cover (4 joints, prismatic, skew axes) use numerical IK,
    which reaches in-limit targets exactly; asking for 'analytic' is a clear error."""
    joints = [
        ("revolute", "0.3 0.5 -0.8"),
        ("prismatic", "0 0 1"),
        ("revolute", "1 0 0"),
        ("revolute", "0.6 0 0.8"),
    ]
    robot = load_robot(leg_urdf(tmp_path / "skew.urdf", joints))
    leg = robot.leg_names[0]
    assert robot.ik_method(leg) == "numerical"
    targets = feet_in_base(robot, leg, random_leg_angles(robot, leg, 10, seed=2))
    q, reachable = robot.leg_ik_batch(leg, targets)
    assert reachable.all()
    assert np.abs(feet_in_base(robot, leg, q) - targets).max() < 1e-7
    with pytest.raises(RobotModelError, match="closed-form"):
        robot.leg_ik(leg, targets[0], method="analytic")


def test_bad_ik_arguments(robots):
    """Unknown legs, methods, wrongly shaped or non-finite targets and non-positive body
    heights are ConfigErrors."""
    robot = robots["solo12"]
    with pytest.raises(ConfigError) as info:
        robot.leg_ik("tail", np.zeros(3))
    assert "FL" in info.value.hint
    with pytest.raises(ConfigError):
        robot.leg_ik("FL", np.zeros(3), method="magic")
    with pytest.raises(ConfigError):
        robot.leg_ik_batch("FL", np.zeros((4, 2)))
    with pytest.raises(ConfigError, match="finite"):
        robot.leg_ik_batch("FL", np.full((2, 3), np.nan))
    with pytest.raises(ConfigError):
        robot.leg_ik("FL", np.zeros(2))
    with pytest.raises(ConfigError, match="positive"):
        robot.standing_configuration(-0.1)


def test_random_targets_verdicts_are_honest(robots):
    """On random targets around each nominal foothold (some out of reach): analytic 'reachable'
    answers are exact and in limits, and the numerical solver (8 starts) finds no solution
    for any target the analytic solver calls unreachable."""
    for name in ("snake_monster", "hyq"):
        robot = robots[name]
        rng = np.random.default_rng(8)
        for k, leg in enumerate(robot.leg_names[:1]):
            scale = 0.5 * robot.nominal_body_height
            targets = robot.nominal_feet_in_base[k] + rng.uniform(-scale, scale, (30, 3))
            q, reachable = robot.leg_ik_batch(leg, targets)
            assert 0 < reachable.sum() < len(targets)  # both verdicts are exercised
            assert np.abs(feet_in_base(robot, leg, q[reachable]) - targets[reachable]).max() < 1e-9
            numerical = robot.leg_ik_batch(leg, targets[~reachable], method="numerical")[1]
            assert not numerical.any()
