"""The RL value function: state vectors and the gradient update, by hand."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.learning.reinforcement.value_function import LinearValue, state_vector


def test_state_vector_sums_feet_and_appends_bias():
    """x(s) = [closeness, Σ_feet φ, 1]; without the goal term the first entry is 0."""
    phi = np.array([[1.0, 0.0], [0.5, 2.0]])
    np.testing.assert_allclose(state_vector(-0.3, phi, True), [-0.3, 1.5, 2.0, 1.0])
    np.testing.assert_allclose(state_vector(-0.3, phi, False), [0.0, 1.5, 2.0, 1.0])


def test_update_on_a_hand_computed_episode():
    """Two states x = [1, 2, 1], [0, 1, 1] with returns 3, 1 from w = 0, α = 1: mean ‖x‖² = 4,
    gradient Xᵀ G / 2 = [1.5, 3.5, 2], so w = [0.375, 0.875, 0.5]."""
    X = np.array([[1.0, 2.0, 1.0], [0.0, 1.0, 1.0]])
    value = LinearValue.zeros(1).fitted(X, [3.0, 1.0], learning_rate=1.0)
    np.testing.assert_allclose(value.weights, [0.375, 0.875, 0.5])
    assert value.w_goal == 0.375 and value.bias == 0.5
    np.testing.assert_allclose(value.theta, [0.875])
    np.testing.assert_allclose(value.value(X), [0.375 + 1.75 + 0.5, 0.875 + 0.5])


def test_many_epochs_reach_the_least_squares_fit():
    """Gradient descent on the mean squared error converges to the least-squares weights."""
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.normal(size=(40, 3)), np.ones(40)])
    G = X @ np.array([0.5, -1.0, 2.0, 0.3]) + 0.01 * rng.normal(size=40)
    fitted = LinearValue.zeros(2).fitted(X, G, learning_rate=0.9, epochs=3000)
    np.testing.assert_allclose(fitted.weights, np.linalg.lstsq(X, G, rcond=None)[0], atol=1e-6)


def test_weights_are_immutable_and_update_returns_a_new_value():
    """fitted() leaves the old value function as it was."""
    value = LinearValue.zeros(1)
    value.fitted(np.ones((1, 3)), [1.0], 0.5)
    np.testing.assert_array_equal(value.weights, np.zeros(3))
    with pytest.raises(ValueError):
        value.weights[0] = 1.0


@pytest.mark.parametrize("rate", [0.0, 2.0, float("nan")])
def test_bad_learning_rate_is_refused(rate):
    """The normalised step must lie in (0, 2)."""
    with pytest.raises(ConfigError):
        LinearValue.zeros(1).fitted(np.ones((1, 3)), [1.0], rate)


def test_shape_mismatch_is_refused():
    """States of the wrong width are a ConfigError."""
    with pytest.raises(ConfigError):
        LinearValue.zeros(2).fitted(np.ones((2, 3)), [1.0, 2.0], 0.5)


def test_free_mask_moves_only_the_chosen_weights():
    """With free = [w_goal, b] only, θ keeps its value and the step is normalised by the free
    components: x = [1, 5, 1], G = 2, θ = 1 fixed → residual −3, mean ‖x_free‖² = 2, α = 1:
    w_goal = b = −1.5."""
    value = LinearValue(np.array([0.0, 1.0, 0.0]))
    moved = value.fitted([[1.0, 5.0, 1.0]], [2.0], 1.0, free=[True, False, True])
    np.testing.assert_allclose(moved.weights, [-1.5, 1.0, -1.5])


def test_terrain_update_on_hand_computed_footholds():
    """Footholds φ = 0, 2 with returns −1, 1: centred φ = ∓1, G = ∓1, mean ‖φ̃‖² = 1; one step
    at α = 0.5 from θ = 0 gives θ = 0.5; w_goal and b are kept."""
    value = LinearValue(np.array([0.7, 0.0, -0.2]))
    moved = value.terrain_fitted([[0.0], [2.0]], [-1.0, 1.0], 0.5, 1)
    np.testing.assert_allclose(moved.weights, [0.7, 0.5, -0.2])


def test_terrain_update_converges_to_least_squares_with_an_intercept():
    """Many steps reach the least-squares slope of the returns on the features (any offset
    of the returns goes into the intercept, not θ)."""
    rng = np.random.default_rng(1)
    Phi = rng.normal(size=(60, 3))
    G = Phi @ np.array([1.0, -0.5, 0.2]) + 4.0 + 0.01 * rng.normal(size=60)
    fitted = LinearValue.zeros(3).terrain_fitted(Phi, G, 0.9, 3000)
    A = np.column_stack([Phi, np.ones(60)])
    np.testing.assert_allclose(fitted.theta, np.linalg.lstsq(A, G, rcond=None)[0][:3], atol=1e-6)
