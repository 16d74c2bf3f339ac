"""RL episodes: exploration can put a foot anywhere, and every landed foot gets a return."""

import numpy as np
import pytest

from hexopt.learning.reinforcement.cell_features import cell_features, feature_count
from hexopt.learning.reinforcement.episodes import Episode, EpisodeConfig
from hexopt.learning.reinforcement.learner import value_features
from hexopt.learning.reinforcement.rewards import RewardConfig
from hexopt.learning.reinforcement.value_function import LinearValue
from hexopt.terrain import generators


@pytest.fixture(scope="module")
def episode():
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait import GaitOptions, make_gait
    from hexopt.robot import load_robot
    from hexopt.sim.stepping import SteppingEnv

    robot = load_robot("snake_monster")
    ground = generators.gap(
        length=1.6, width=1.2, origin=(-0.5, -0.6), start_x=0.3, gap_width=0.3, depth=0.2
    )
    features = cell_features(ground, value_features(ground.resolution))
    cost = np.where(ground.heights < -0.1, 1.0, 0.0)  # the cost already knows the pit
    return Episode(
        ground, features, cost, LinearValue.zeros(feature_count(value_features(0.01))),
        SteppingEnv(robot, ground), LegGeometry.from_robot(robot),
        make_gait(GaitOptions(), robot.leg_names, robot.hip_positions),
        RewardConfig("wander"), EpisodeConfig(epsilon=1.0, max_steps=2), np.random.default_rng(0),
    )  # fmt: skip


def test_exploration_draws_among_all_valid_cells(episode):
    """The exploring draw is among every valid cell away from the map edge — the pit floor and
    its rim included — not only the search's candidates (one cell per 3 cm block at most)."""
    valid = np.isfinite(episode.features).all(axis=2)
    points = episode.explorable
    assert len(points) > 5 * len(episode.search.cands)
    assert len(points) > 0.8 * valid.sum()
    assert (points[:, 2] < -0.1).any() and (points[:, 2] > -0.01).any()
    iy, ix = episode.terrain.cell_of(points[:, 0], points[:, 1])
    assert valid[iy, ix].all()


def test_every_landed_foot_gets_a_return_in_zero_one(episode):
    """Stepping an episode to its end gives one per-foothold return per landed foot, each the
    0/1 'held' reward of its landing (foot_gamma = 0), equal to the recorded held flag."""
    while (command := episode.command()) is not None:
        episode.record(episode.env.step(command))
    rec = episode.record_
    assert len(rec.foot_credit.returns) == len(rec.foot_features) == len(rec.foot_held) > 0
    np.testing.assert_array_equal(rec.foot_credit.returns, np.asarray(rec.foot_held, float))
