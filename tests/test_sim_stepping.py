"""The step simulator: a planned step on solid ground holds; a foot sent over a hole does not."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.footsteps.candidates import foothold_candidates
from hexopt.footsteps.search import FootstepSearch, Goal, SearchStats
from hexopt.footsteps.walker import LegGeometry
from hexopt.gait.options import GaitOptions
from hexopt.gait.schedule import make_gait
from hexopt.learning.reinforcement.episodes import LEARNER_PLANNER
from hexopt.sim.stepping import StepCommand, SteppingEnv, SteppingOptions, StepSimulator
from hexopt.terrain import generators


def _first_step(robot, terrain):
    geom = LegGeometry.from_robot(robot)
    gait = make_gait(GaitOptions(), robot.leg_names, robot.hip_positions)
    cost = np.zeros(terrain.shape)
    valid = np.ones(terrain.shape, bool)
    cands = foothold_candidates(terrain, cost, valid, max_cost=1.0)
    search = FootstepSearch(terrain, cost, valid, cands, geom, gait, LEARNER_PLANNER)
    goal = Goal(1.0, 0.0)
    node = search.start_node(0.0, 0.0, 0.0, goal)
    child = search.expand([node], goal, SearchStats(), 8)[0]
    command = StepCommand(
        gait.swing_mask(0), child.feet, node.body, child.body, gait.phase_durations[0],
        gait.step_height,
    )  # fmt: skip
    return node, command


def test_planned_step_on_flat_ground_holds(robot):
    """On flat ground the search's first step lands within 1 cm, slips < 1 cm, keeps every foot
    down, does not fall, and scores a stability near 0 (> −0.5)."""
    terrain = generators.flat(length=1.6, width=1.2, origin=(-0.5, -0.6))
    node, command = _first_step(robot, terrain)
    env = SteppingEnv(robot, terrain)
    env.reset(node.body, node.feet)
    outcome = env.step(command)
    assert not outcome.fell
    assert outcome.landing_error < 0.01 and outcome.slip < 0.01
    assert outcome.contacts_lost == 0 and outcome.support_margin > 0
    assert outcome.stability > -0.5
    np.testing.assert_allclose(outcome.feet[command.swing], command.feet_after[command.swing],
                               atol=0.01)  # fmt: skip


def test_foot_sent_over_a_hole_is_judged_lost(robot):
    """A swing foot aimed at z = 0 where the ground is 30 cm lower hangs in the air: the step
    loses a contact and scores the worst stability (−1)."""
    terrain = generators.gap(length=1.6, width=1.2, origin=(-0.5, -0.6), start_x=0.3,
                             gap_width=0.5, depth=0.3)  # fmt: skip
    node, command = _first_step(robot, terrain)
    front = int(np.argmax(np.where(command.swing, command.feet_after[:, 0], -np.inf)))
    feet = command.feet_after.copy()
    feet[front] = [0.45, feet[front, 1], 0.0]  # over the hole, at the level of the ground
    bad = StepCommand(command.swing, feet, command.body_before, command.body_after,
                      command.duration, command.step_height)  # fmt: skip
    env = SteppingEnv(robot, terrain)
    env.reset(node.body, node.feet)
    outcome = env.step(bad)
    assert not outcome.foot_contact[front]
    assert outcome.contacts_lost >= 1
    assert outcome.stability == -1.0


def test_step_many_matches_stepping_one_by_one(robot):
    """Two environments stepped together on threads give the same outcome as each alone."""
    terrain = generators.flat(length=1.6, width=1.2, origin=(-0.5, -0.6))
    node, command = _first_step(robot, terrain)
    sim = StepSimulator(SteppingOptions(workers=2))
    envs = [sim.make_env(robot, terrain) for _ in range(3)]
    for env in envs:
        env.reset(node.body, node.feet)
    together = sim.step_many(envs[:2], [command, command])
    alone = envs[2].step(command)
    sim.close()
    for outcome in together:
        assert outcome.stability == alone.stability
        np.testing.assert_array_equal(outcome.feet, alone.feet)


def test_bad_options_are_refused():
    """Non-positive gains or a fall height outside (0, 1) are ConfigErrors."""
    with pytest.raises(ConfigError):
        SteppingOptions(kp=0.0)
    with pytest.raises(ConfigError):
        SteppingOptions(fall_height=1.5)


def test_a_body_rolled_over_falls(robot):
    """Commanding the body to roll 0.9 rad (beyond fall_tilt 0.6 rad) is reported as a fall with
    the worst stability."""
    terrain = generators.flat(length=1.6, width=1.2, origin=(-0.5, -0.6))
    node, command = _first_step(robot, terrain)
    env = SteppingEnv(robot, terrain)
    env.reset(node.body, node.feet)
    rolled = command.body_before + [0, 0, 0, 0, 0.9, 0]
    outcome = env.step(
        StepCommand(
            command.swing,
            node.feet,
            command.body_before,
            rolled,
            command.duration,
            command.step_height,
        )  # fmt: skip
    )
    assert outcome.fell and outcome.stability == -1.0


def test_one_command_per_environment(robot):
    """step_many with a command list of the wrong length is refused."""
    terrain = generators.flat(length=1.6, width=1.2, origin=(-0.5, -0.6))
    node, command = _first_step(robot, terrain)
    sim = StepSimulator(SteppingOptions(workers=1))
    envs = [sim.make_env(robot, terrain) for _ in range(2)]
    with pytest.raises(ConfigError, match="one per environment"):
        sim.step_many(envs, [command])
    sim.close()
