"""The RL learner: seeded runs reproduce, resume from checkpoints, and write a usable model."""

import csv

import numpy as np
import pytest

from hexopt.errors import ConfigError, InputFileError
from hexopt.learning.costmap import compute_costmap
from hexopt.learning.model_io import load_model
from hexopt.learning.reinforcement import LearnerConfig, learn
from hexopt.learning.reinforcement.episodes import EpisodeConfig
from hexopt.learning.reinforcement.extraction import calibrate
from hexopt.terrain import generators

SHORT = EpisodeConfig(max_steps=3)


def _config(**kw):
    return LearnerConfig(episodes=2, families=("rubble", "stones"), episode=SHORT, **kw)


@pytest.mark.slow
def test_seeded_run_reproduces(tmp_path):
    """Two runs with the same seed learn the same weights and the same curve."""
    a, _ = learn(_config(seed=3), tmp_path / "a", progress=False)
    b, _ = learn(_config(seed=3), tmp_path / "b", progress=False)
    np.testing.assert_array_equal(a.value.weights, b.value.weights)
    assert a.rows == b.rows
    assert not np.allclose(a.value.weights, 0.0)  # it learned something from the returns


def test_run_writes_model_curve_and_resumes(tmp_path):
    """A run writes model.json (loadable, usable by compute_costmap), curve.csv and curve.png;
    running again with more episodes continues from the checkpoint."""
    state, model_path = learn(_config(), tmp_path, progress=False)
    assert (tmp_path / "curve.png").stat().st_size > 0
    with open(tmp_path / "curve.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert [int(r["episode"]) for r in rows] == [0, 1]
    model = load_model(model_path)
    assert model.info["episodes"] == 2 and model.info["variant"] == "wander"
    cm = compute_costmap(generators.flat(length=0.4, width=0.4), model)
    assert np.all((cm.cost >= 0) & (cm.cost <= 1))
    more = LearnerConfig(episodes=3, families=("rubble", "stones"), episode=SHORT)
    resumed, _ = learn(more, tmp_path, progress=False)
    assert resumed.rows[:2] == state.rows and len(resumed.rows) == 3


def test_checkpoint_of_other_settings_is_refused(tmp_path):
    """Continuing a folder with other settings is an InputFileError, not a silent restart."""
    learn(_config(), tmp_path, progress=False)
    with pytest.raises(InputFileError):
        learn(_config(seed=9), tmp_path, progress=False)


def test_calibration_orders_held_feet_above_slipped_ones():
    """Feet with a higher terrain value held more often: the fitted scale is positive and the
    cost crosses 0.5 between the two groups; with no slipped foot nothing is fitted."""
    u = np.r_[np.linspace(-2, -1, 20), np.linspace(1, 2, 20)]
    held = u > 0
    scale, offset = calibrate(u, held)
    assert scale > 0
    assert scale * -1.0 + offset < 0 < scale * 1.0 + offset
    assert calibrate(u, np.ones_like(u, bool)) == (0.0, 0.0)


def test_bad_settings_are_refused():
    """Unknown families, variants and non-positive episode counts are ConfigErrors."""
    with pytest.raises(ConfigError):
        LearnerConfig(families=("moon",))
    with pytest.raises(ConfigError):
        LearnerConfig(variant="sprint")
    with pytest.raises(ConfigError):
        LearnerConfig(episodes=0)


def test_extracted_model_is_the_value_in_raw_features():
    """The model file's cost on raw features equals σ(−(scale · θᵀ(φ − mean)/std + offset)),
    the learner's own cost on standardised features."""
    from scipy.special import expit

    from hexopt.learning.model import FeatureSpec
    from hexopt.learning.reinforcement.extraction import extract_model
    from hexopt.learning.reinforcement.value_function import LinearValue

    rng = np.random.default_rng(1)
    n = 115
    value = LinearValue(rng.normal(size=n + 2))
    mean, std = rng.uniform(0.2, 0.9, n), rng.uniform(0.1, 0.4, n)
    spec = FeatureSpec.templates("115", 1.0, 0.01)
    model = extract_model(value, spec, (mean, std), 2.5, -0.3, "rl-test", {})
    phi = rng.uniform(0, 1, (7, n))
    expected = expit(-(2.5 * value.terrain_value((phi - mean) / std) - 0.3))
    np.testing.assert_allclose(model.cost_from_inputs(phi), expected, rtol=1e-12)


def test_cli_refuses_an_unknown_family_before_writing(tmp_path, capsys):
    """`hexopt learn rl --terrains moon` exits non-zero with one hexopt error line and writes
    no output folder."""
    from hexopt.cli import main

    out = tmp_path / "run"
    assert main(["learn", "rl", "--terrains", "moon", "--out", str(out)]) != 0
    err = capsys.readouterr().err
    assert "hexopt: error" in err and "moon" in err and "Traceback" not in err
    assert not out.exists()


def test_truth_sample_takes_only_judged_safe_and_hole_cells():
    """The cells sampled for the truth calibration are the map's judged safe cells (flagged
    safe) and hole cells (flagged not), at most n of each, with their own features."""
    from hexopt.learning.reinforcement.accuracy import judged_cells
    from hexopt.learning.reinforcement.learner import truth_sample
    from hexopt.learning.reinforcement.terrain_sets import training_terrain

    ft = training_terrain("stones", 5)
    valid = np.ones(ft.heightmap.shape, bool)
    safe, hole = judged_cells(ft, valid)
    marker = np.where(safe, 1.0, np.where(hole, -1.0, 0.0))
    features = np.stack([marker, np.zeros_like(marker)], axis=2)
    phi, is_safe = truth_sample(ft, features, 50, np.random.default_rng(0))
    assert is_safe.sum() == 50 and (~is_safe).sum() == 50
    assert np.all(phi[is_safe, 0] == 1.0) and np.all(phi[~is_safe, 0] == -1.0)


def test_final_calibration_follows_the_chosen_data():
    """'truth' puts the 0.5 line below 95 % of the sampled safe cells' values and above every
    hole's (here); 'held' keeps the learning loop's held-feet fit."""
    from hexopt.learning.reinforcement.learner import LearnerState, final_calibration
    from hexopt.learning.reinforcement.value_function import LinearValue

    value = LinearValue(np.array([0.0, 1.0, 0.0]))  # u = the single feature
    state = LearnerState(value, scale=0.7, offset=0.1)
    state.truth_features = [np.array([u]) for u in np.r_[np.linspace(1, 2, 10), -np.ones(10)]]
    state.truth_safe = [True] * 10 + [False] * 10
    scale, offset = final_calibration(LearnerConfig(calibration="truth"), state)
    safe_u = np.linspace(1, 2, 10)
    accepted = scale * safe_u + offset > 0  # cost σ(−(a u + c)) < 0.5
    assert scale > 0 and scale * -1.0 + offset < 0
    assert accepted.sum() == 9  # the lowest safe value lies at the 5 % quantile's line or below
    assert final_calibration(LearnerConfig(calibration="held"), state) == (0.7, 0.1)
    with pytest.raises(ConfigError):
        LearnerConfig(calibration="held-out")


def test_foot_credit_learns_theta_from_the_feet_and_the_bias_from_the_states():
    """credit='foot': θ follows the footholds' own returns (the foot on φ = 1 failed, the one
    on φ = −1 held: θ < 0), fitted from zero each episode (a previous θ is forgotten); the
    state returns move only the bias in wander (w_goal stays 0); credit='state' fits all of w
    to the state returns instead."""
    from hexopt.learning.reinforcement.episodes import EpisodeRecord
    from hexopt.learning.reinforcement.learner import LearnerState, update
    from hexopt.learning.reinforcement.rewards import FootCredit
    from hexopt.learning.reinforcement.value_function import LinearValue

    def record():
        credit = FootCredit(0.5, returns=[0.0, -1.0])
        states = [np.array([0.0, 5.0, 1.0])]  # the state return would push θ up
        return EpisodeRecord(states, [3.0], [np.array([-1.0]), np.array([1.0])], [True, False],
                             credit)  # fmt: skip

    foot = LearnerState(LinearValue(np.array([0.0, 7.0, 0.0])))
    update(foot, LearnerConfig(credit="foot"), record())
    assert foot.value.theta[0] == pytest.approx(-0.5)  # the least-squares slope
    assert foot.value.w_goal == 0.0 and foot.value.bias > 0
    assert foot.foot_returns == [0.0, -1.0]
    state = LearnerState(LinearValue.zeros(1))
    update(state, LearnerConfig(credit="state"), record())
    assert state.value.theta[0] > 0
    with pytest.raises(ConfigError):
        LearnerConfig(credit="leg")
