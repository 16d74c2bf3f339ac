"""Returns of the two RL variants on known reward sequences."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.learning.reinforcement.returns import discounted_returns, goal_returns


def test_goal_returns_are_sums_of_later_rewards():
    """Goal-directed: G_t = r_t + r_{t+1} + ... (the last state keeps its own reward)."""
    np.testing.assert_allclose(goal_returns([1.0, 2.0, 3.0]), [6.0, 5.0, 3.0])
    np.testing.assert_allclose(goal_returns([-0.1, -0.1, 5.0]), [4.8, 4.9, 5.0])


def test_discounted_returns_weight_later_rewards_less():
    """Wander: G_t = Σ γ^(k−t) r_k; with γ = 0.5, [1, 2, 4] gives [3, 4, 4]."""
    np.testing.assert_allclose(discounted_returns([1.0, 2.0, 4.0], 0.5), [3.0, 4.0, 4.0])


def test_discount_zero_credits_each_state_with_its_own_reward():
    """γ = 0: no state is credited for a later event."""
    np.testing.assert_allclose(discounted_returns([1.0, -5.0, 2.0], 0.0), [1.0, -5.0, 2.0])


def test_late_fall_hurts_early_states_less_when_discounted():
    """A fall penalty at the end lowers the first state's goal return fully, its wander return
    only by γ^(T−1) of it."""
    rewards = [0.1] * 9 + [-5.0]
    assert goal_returns(rewards)[0] == pytest.approx(0.9 - 5.0)
    assert discounted_returns(rewards, 0.8)[0] == pytest.approx(
        sum(0.1 * 0.8**k for k in range(9)) - 5.0 * 0.8**9
    )


@pytest.mark.parametrize("gamma", [1.0, -0.1, float("nan")])
def test_bad_discount_is_refused(gamma):
    """A discount outside [0, 1) is a ConfigError."""
    with pytest.raises(ConfigError):
        discounted_returns([1.0], gamma)


def test_bad_rewards_are_refused():
    """Non-finite or 2-D rewards are a ConfigError."""
    with pytest.raises(ConfigError):
        goal_returns([1.0, float("inf")])
    with pytest.raises(ConfigError):
        goal_returns([[1.0]])
