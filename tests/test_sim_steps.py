"""The step simulator: a sensible footstep is stable, a bad one is measured as such."""

from __future__ import annotations

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.robot import load_robot
from hexopt.sim.steps import StepCommand, StepSimulator
from hexopt.terrain import make_terrain

TRIPOD = np.array([True, False, True, False, True, False])  # left front/rear, right middle


@pytest.fixture(scope="module")
def robot():
    return load_robot("snake_monster")


@pytest.fixture(scope="module")
def start(robot):
    q = robot.standing_configuration()
    return np.array([q[0], q[1], q[2], 0.0, 0.0, 0.0]), robot.foot_positions(q)


def forward_step(body, feet, swing, length=0.05):
    """The tripod ``swing`` steps ``length`` forward; the body follows by half of it."""
    moved = np.where(swing[:, None], feet + [length, 0.0, 0.0], feet)
    return StepCommand(body + [length / 2, 0, 0, 0, 0, 0], moved, swing)


@pytest.fixture(scope="module")
def simulator(robot):
    with StepSimulator(robot, make_terrain("flat", length=1.5, width=1.2), n_envs=3) as sim:
        yield sim


def test_forward_tripod_steps_are_stable(simulator, start):
    """Two 5 cm tripod steps on flat ground: no fall, feet land, stance feet hold, CoM inside."""
    body, feet = start
    simulator.reset(0, body, feet)
    for swing in (TRIPOD, ~TRIPOD):
        command = forward_step(body, feet, swing)
        result = simulator.step([command, None, None])[0]
        assert result is not None and result.reachable
        assert not result.fell and result.landed, result
        assert result.slip_max < 5e-3 and result.tilt_max < np.radians(2)
        assert result.support_margin_min > 0.03
        body, feet = command.body, command.footholds
    assert result.body_position[0] == pytest.approx(body[0], abs=0.01)


def test_a_body_rolled_over_falls(simulator, start):
    """Commanding the body to roll 0.9 rad is reported as a fall."""
    body, feet = start
    simulator.reset(1, body, feet)
    result = simulator.step([None, StepCommand(body + [0, 0, 0, 0, 0.9, 0], feet, ~TRIPOD), None])
    assert result[1] is not None and result[1].fell and not result[1].landed


def test_a_foot_put_down_in_the_air_has_not_landed(simulator, start):
    """A swing foot sent to a foothold 8 cm above the ground does not land."""
    body, feet = start
    simulator.reset(2, body, feet)
    command = forward_step(body, feet, TRIPOD)
    high = command.footholds.copy()
    high[0, 2] += 0.08
    result = simulator.step([None, None, StepCommand(command.body, high, TRIPOD)])[2]
    assert result is not None and not result.landed and not result.fell


def test_parallel_environments_match_one_alone(robot, simulator, start):
    """The same step in three environments at once gives what one environment alone gives."""
    body, feet = start
    command = forward_step(body, feet, TRIPOD)
    for env in range(3):
        simulator.reset(env, body, feet)
    together = simulator.step([command] * 3)
    with StepSimulator(robot, make_terrain("flat", length=1.5, width=1.2)) as alone:
        alone.reset(0, body, feet)
        single = alone.step([command])[0]
    for result in together:
        assert result is not None and result.slip_max == single.slip_max
        np.testing.assert_array_equal(result.feet, single.feet)


def test_one_command_per_environment(simulator, start):
    """A command list of the wrong length is refused."""
    with pytest.raises(ConfigError, match="one per environment"):
        simulator.step([None])
