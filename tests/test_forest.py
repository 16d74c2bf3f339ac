"""Tests of the random-forest foothold models on raw patches."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.learning import load_model, save_model
from hexopt.learning.datasets import label_with_oracle, sample_cells, terrain_patches
from hexopt.learning.forest import ForestConfig, train_forest
from hexopt.terrain import make_terrain


@pytest.fixture(scope="module")
def data():
    hm = make_terrain("jacksboro")
    cells = sample_cells(hm, 400, np.random.default_rng(0))
    return terrain_patches(hm, cells, "jacksboro")


def test_classifier_learns_the_oracle_better_than_the_majority_class(data):
    """A small forest trained on 300 patches beats always answering the majority class."""
    train, test = data.subset(np.arange(300)), data.subset(np.arange(300, 400))
    model = train_forest(train, "classifier", ForestConfig(n_trees=30, min_samples_leaf=1))
    accuracy = np.mean(model.predict(test.patches) == test.labels)
    majority = max(np.mean(test.labels == 1), np.mean(test.labels == -1))
    assert accuracy > majority
    assert model.is_classifier and model.spec.kind == "raw" and model.spec.patch_size == 11


def test_regressor_predicts_the_oracle_cost(data):
    """The regressor's predicted cost correlates with the oracle cost of unseen patches."""
    train, test = data.subset(np.arange(300)), data.subset(np.arange(300, 400))
    model = train_forest(train, "regressor", ForestConfig(n_trees=30))
    predicted = model.cost(test.patches)
    assert np.all((predicted >= 0) & (predicted <= 1))
    assert np.corrcoef(predicted, test.costs)[0, 1] > 0.5


def test_same_seed_same_forest_other_seed_other_forest(data):
    """Forests are reproducible from their seed, and the seed matters."""
    small = data.subset(np.arange(150))
    a = train_forest(small, "regressor", ForestConfig(n_trees=10, seed=3)).cost(data.patches)
    b = train_forest(small, "regressor", ForestConfig(n_trees=10, seed=3)).cost(data.patches)
    c = train_forest(small, "regressor", ForestConfig(n_trees=10, seed=4)).cost(data.patches)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_growing_in_chunks_gives_the_forest_grown_at_once(data):
    """Progress chunks (warm start) do not change the forest: same predictions as one fit."""
    small = data.subset(np.arange(150))
    chunked = train_forest(small, "classifier", ForestConfig(n_trees=12, chunk=5, seed=1))
    at_once = train_forest(small, "classifier", ForestConfig(n_trees=12, chunk=12, seed=1))
    assert len(chunked.estimator.estimators_) == 12
    np.testing.assert_array_equal(chunked.cost(data.patches), at_once.cost(data.patches))


def test_node_size_five_gives_smaller_trees_than_node_size_one(data):
    """min_samples_leaf = 5 makes trees with fewer leaves than 1 (the report's two settings)."""
    leaves = {}
    for leaf in (1, 5):
        model = train_forest(data, "classifier", ForestConfig(n_trees=5, min_samples_leaf=leaf))
        leaves[leaf] = np.mean([t.get_n_leaves() for t in model.estimator.estimators_])
    assert leaves[5] < leaves[1]


def test_forest_file_round_trip(tmp_path, data):
    """A forest saved as .joblib loads with the same spec and predictions."""
    model = train_forest(data.subset(np.arange(100)), "classifier", ForestConfig(n_trees=5))
    back = load_model(save_model(model, tmp_path / "f.joblib"))
    assert back.spec == model.spec and back.info["n_trees"] == 5
    np.testing.assert_array_equal(back.cost(data.patches), model.cost(data.patches))


def test_bad_settings_and_data_are_clear_errors(data):
    """Invalid settings, one class only, or a regressor without costs are ConfigErrors."""
    with pytest.raises(ConfigError, match="max_features"):
        ForestConfig(max_features=0.0)
    with pytest.raises(ConfigError, match="n_trees"):
        ForestConfig(n_trees=0)
    good_only = data.subset(np.flatnonzero(data.labels == 1)[:20])
    with pytest.raises(ConfigError, match="good and bad"):
        train_forest(good_only, "classifier", ForestConfig(n_trees=2))
    expert = label_with_oracle(data.patches[:20], ["x"] * 20, data.cells[:20], 0.01)
    expert = type(expert)(
        expert.patches, expert.labels, np.full(20, np.nan), expert.sources, expert.cells, 0.01
    )
    with pytest.raises(ConfigError, match="continuous cost"):
        train_forest(expert, "regressor", ForestConfig(n_trees=2))
    with pytest.raises(ConfigError, match="task"):
        train_forest(data, "clustering", ForestConfig(n_trees=2))


@pytest.mark.slow
def test_report_sized_forest_trains_and_predicts(data):
    """The report's forest (1000 trees, a third of the features, node size 5) trains and works."""
    model = train_forest(data.subset(np.arange(300)), "classifier", ForestConfig())
    assert len(model.estimator.estimators_) == 1000
    test = data.subset(np.arange(300, 400))
    assert np.mean(model.predict(test.patches) == test.labels) > 0.6
