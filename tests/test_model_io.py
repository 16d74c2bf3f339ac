"""Tests of model files: round trips, recorded features, mismatch errors."""

import json

import numpy as np
import pytest

from hexopt.errors import InputFileError, ModelMismatchError
from hexopt.learning import (
    FeatureSpec,
    load_default_model,
    load_model,
    oracle_model,
    save_model,
)
from hexopt.learning.datasets import label_with_oracle
from hexopt.learning.training import train_l1_model


def small_training_set(n=120, seed=0):
    rng = np.random.default_rng(seed)
    c = (np.arange(11) - 5) * 0.01
    x = np.meshgrid(c, c)[0]
    slopes = rng.uniform(0.0, 0.7, n)
    patches = slopes[:, None, None] * x[None] + rng.normal(0, 0.001, (n, 11, 11))
    patches -= patches[:, 5:6, 5:6]
    cells = np.stack([np.zeros(n, int), np.arange(n)], axis=1)
    return label_with_oracle(patches, ["synthetic"] * n, cells, 0.01)


def test_l1_model_round_trip_keeps_weights_and_feature_spec(tmp_path):
    """A saved L1-LR model loads with the same weights, spec and costs."""
    data = small_training_set()
    model = train_l1_model(data, bank_name="51", h=50.0, lam=0.05)
    path = save_model(model, tmp_path / "m.json")
    back = load_model(path)
    np.testing.assert_array_equal(back.weights, model.weights)
    assert back.intercept == model.intercept and back.spec == model.spec
    np.testing.assert_allclose(back.cost(data.patches), model.cost(data.patches))
    recorded = json.loads(path.read_text())["spec"]
    assert recorded["bank"] == "51" and recorded["h"] == 50.0
    assert recorded["patch_size"] == 11 and recorded["resolution"] == 0.01


def test_changed_template_bank_is_a_mismatch_at_load(tmp_path):
    """A model whose recorded bank checksum differs from the shipped bank cannot be loaded."""
    model = train_l1_model(small_training_set(), bank_name="51")
    path = save_model(model, tmp_path / "m.json")
    data = json.loads(path.read_text())
    data["spec"]["bank_checksum"] += 1.0
    path.write_text(json.dumps(data))
    with pytest.raises(ModelMismatchError, match="checksum"):
        load_model(path)


def test_patch_size_and_resolution_mismatch_at_use():
    """Patches of another size, or a map of another resolution, raise ModelMismatchError."""
    from hexopt.terrain import make_terrain

    model = train_l1_model(small_training_set(), bank_name="51")
    with pytest.raises(ModelMismatchError, match="11 × 11"):
        model.cost(np.zeros((2, 9, 9)))
    with pytest.raises(ModelMismatchError, match="resolution"):
        model.check_terrain(make_terrain("flat", length=0.5, width=0.5, resolution=0.005))


def test_bad_model_files_are_clear_errors(tmp_path):
    """Missing files, non-model JSON, wrong suffixes and the oracle have clear errors."""
    with pytest.raises(InputFileError, match="not found"):
        load_model(tmp_path / "nope.json")
    other = tmp_path / "other.json"
    other.write_text('{"hello": 1}')
    with pytest.raises(InputFileError, match="not a hexopt"):
        load_model(other)
    model = train_l1_model(small_training_set(), bank_name="51")
    with pytest.raises(InputFileError, match=".json"):
        save_model(model, tmp_path / "m.joblib")
    with pytest.raises(InputFileError, match="oracle"):
        save_model(oracle_model(), tmp_path / "o.json")
    assert not list(tmp_path.glob("m.*"))


def test_shipped_default_model_is_small_and_valid():
    """The default model is an L1-LR on the robust 115-template features at 0.01 m/cell."""
    model = load_default_model()
    assert model.spec == FeatureSpec.robust("115", 50.0, 0.01)
    assert model.weights.size == 2 * 115 + 9 and 0 < model.n_nonzero < model.weights.size
    assert model.info["train_accuracy"] > 0.9
    assert "trench" in model.info["sources"] and "jacksboro" in model.info["sources"]


def test_train_command_from_a_label_file_gives_a_usable_model(tmp_path):
    """Labels from `hexopt label` train an L1-LR file that `hexopt costmap --model` uses."""
    from hexopt.cli import main
    from hexopt.learning import CostMap

    labels = tmp_path / "labels.csv"
    assert main(["label", "topobathy", "--n", "60", "--out", str(labels), "--oracle"]) == 0
    model_file = tmp_path / "mine.json"
    args = ["experiments", "train", "--labels", str(labels), "--with-templates"]
    assert main([*args, "--bank", "51", "--out", str(model_file)]) == 0
    model = load_model(model_file)
    assert model.info["n_train"] == 60 + 51 and model.spec.bank == "51"
    out = tmp_path / "cm"
    assert main(["costmap", "topobathy", "--model", str(model_file), "--out", str(out)]) == 0
    assert CostMap.load(out / "costmap.npz").model_name == model.name


def test_train_command_rejects_a_wrong_suffix_and_no_data(tmp_path, capsys):
    """A forest asked into a .json file, or no training data, fails with one clear line."""
    from hexopt.cli import main

    base = ["experiments", "train", "--oracle-terrain", "jacksboro", "--n", "30"]
    assert main([*base, "--learner", "forest", "--out", str(tmp_path / "f.json")]) != 0
    assert main(["experiments", "train", "--out", str(tmp_path / "m.json")]) != 0
    err = capsys.readouterr().err
    assert ".joblib" in err and "no training data" in err
    assert not list(tmp_path.iterdir())


def test_label_files_of_two_patch_sizes_cannot_be_mixed_for_training(tmp_path, capsys):
    """Training on a 9 × 9 and an 11 × 11 label file is one clear error, and no model file."""
    from hexopt.cli import main

    for size in (9, 11):
        args = ["label", "jacksboro", "--n", "5", "--patch-size", str(size), "--oracle"]
        assert main([*args, "--out", str(tmp_path / f"l{size}.csv")]) == 0
    out = tmp_path / "m.json"
    files = [str(tmp_path / "l9.csv"), str(tmp_path / "l11.csv")]
    assert main(["experiments", "train", "--labels", *files, "--out", str(out)]) != 0
    assert "cannot be mixed" in capsys.readouterr().err and not out.exists()
