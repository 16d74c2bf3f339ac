"""Rewards of the RL learner: per-step rewards of the variants and the per-foot credit."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.learning.reinforcement.rewards import FootCredit, RewardConfig, foot_reward


def test_step_rewards_of_the_two_variants():
    """Goal: stability − time penalty (+ bonus at the goal); wander: stability + time bonus;
    both lose the fall penalty on a fall."""
    goal, wander = RewardConfig("goal"), RewardConfig("wander")
    assert goal.reward(-0.2, False, False) == pytest.approx(-0.3)
    assert goal.reward(0.0, False, True) == pytest.approx(4.9)
    assert wander.reward(-0.2, False, False) == pytest.approx(0.8)
    assert wander.reward(-1.0, True, False) == pytest.approx(-5.0)


def test_foot_reward_is_one_where_the_foot_held():
    """A foot earns 1 when its slip and landing error are below the tolerance and it is on the
    ground, else 0 (slipped, landed off target, or in the air)."""
    r = foot_reward(
        np.array([0.0, 0.03, 0.0, 0.0]), np.array([0.01, 0.0, 0.3, 0.0]),
        np.array([True, True, True, False]), 0.02,
    )  # fmt: skip
    np.testing.assert_allclose(r, [1.0, 0.0, 0.0, 0.0])


def test_foot_credit_discounts_rewards_while_the_foot_stands():
    """Leg 0 lands at step 0 and stands two steps (rewards −1, then −2 discounted by ½:
    −2); leg 1 lands at step 1 (−2) and swings again at step 2, closing it and opening a new
    entry (−4). Legs that never swung open no entry."""
    credit = FootCredit(0.5)
    credit.step(np.array([True, False, False]), np.array([-1.0, -9.0, -9.0]))
    credit.step(np.array([False, True, False]), np.array([-2.0, -2.0, -9.0]))
    credit.step(np.array([False, True, False]), np.array([0.0, -4.0, -9.0]))
    np.testing.assert_allclose(credit.returns, [-2.0, -2.0, -4.0])


def test_bad_reward_settings_are_refused():
    """Negative terms and a discount outside [0, 1) are ConfigErrors."""
    with pytest.raises(ConfigError):
        RewardConfig(fall_penalty=-1.0)
    with pytest.raises(ConfigError):
        RewardConfig(gamma=1.0)
    with pytest.raises(ConfigError):
        RewardConfig(foot_gamma=-0.1)
