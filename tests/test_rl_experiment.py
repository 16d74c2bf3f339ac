"""The RL experiment's terrain sets, accuracy measure and tables."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.learning.reinforcement.accuracy import map_accuracy, pooled
from hexopt.learning.reinforcement.experiment import (
    ACCURACY_SETS,
    FAMILIES,
    MODELS,
    markdown_table,
)
from hexopt.learning.reinforcement.terrain_sets import (
    HELD_OUT_SEED,
    TUNING_SEED,
    evaluation_terrain,
    training_terrain,
)


def test_held_out_maps_are_in_the_target_ranges_and_apart_from_training():
    """Held-out and tuning stones are ≥ 9 cm, trenches ≤ 12 cm, in both kinds; target stones
    have the benchmark's 20 % missing, 3.5 cm gaps and 18 cm drops; their seeds lie above every
    training seed (training refuses them), and the two sets differ."""
    for k in range(5):
        for kind in ("target", "family"):
            for seed_set in ("held-out", "tuning"):
                stones = evaluation_terrain("stones", k, seed_set, kind=kind)
                trench = evaluation_terrain("trench", k, seed_set, kind=kind)
                assert stones.params["stone_size"] >= 0.09
                assert trench.params["gap_width"] <= 0.12
        params = evaluation_terrain("stones", k, "held-out").params
        assert params["missing"] == 0.2 and params["depth"] == 0.18
        assert params["spacing"] - params["stone_size"] == pytest.approx(0.035)
    first = evaluation_terrain("stones", 0, "held-out")
    assert first.seed == HELD_OUT_SEED >= TUNING_SEED >= 2**31
    with pytest.raises(ConfigError):
        training_terrain("stones", HELD_OUT_SEED)
    a, b = evaluation_terrain("trench", 0, "held-out"), evaluation_terrain("trench", 0, "tuning")
    assert not np.array_equal(a.heightmap.heights, b.heightmap.heights)
    assert b.seed == TUNING_SEED
    with pytest.raises(ConfigError, match="seed_set"):
        evaluation_terrain("trench", 0, "training")


def test_the_exact_cost_meets_the_target_and_the_inverse_fails():
    """A cost of 0 on safe cells and 1 elsewhere accepts every safe cell and rejects every hole
    (AUC 1); its inverse does the opposite (AUC 0)."""
    ft = evaluation_terrain("stones", 0, "held-out")
    valid = np.ones(ft.heightmap.shape, bool)
    exact = np.where(ft.safe, 0.0, 1.0)
    good = map_accuracy(ft, exact, valid)
    bad = map_accuracy(ft, 1.0 - exact, valid)
    assert good["safe_accepted"] == 1.0 and good["holes_rejected"] == 1.0 and good["auc"] == 1.0
    assert bad["safe_accepted"] == 0.0 and bad["holes_rejected"] == 0.0 and bad["auc"] == 0.0
    both = pooled([good, bad])
    assert both["safe_accepted"] == pytest.approx(0.5) and both["maps_meeting_target"] == 1
    low, high = both["safe_accepted_wilson95"]
    assert low < 0.5 < high


def test_only_cells_beyond_the_start_platform_are_judged():
    """Safe cells on the start platform (x ≤ 0.5 m) do not count: a cost that rejects only
    them still accepts 100 % of the judged safe cells."""
    ft = evaluation_terrain("trench", 1, "held-out")
    x = ft.heightmap.x_coords[None, :].repeat(ft.heightmap.shape[0], axis=0)
    cost = np.where(ft.hole | (x <= 0.5), 1.0, 0.0)
    result = map_accuracy(ft, cost, np.ones(ft.heightmap.shape, bool))
    assert result["safe_accepted"] == 1.0 and result["holes_rejected"] == 1.0


def test_markdown_tables_list_every_model_and_family():
    """One walk row per model; each family's cell says k/n with a Wilson interval; one accuracy
    row per model and family with the pooled fractions."""
    walk = {"walks": 2, "successes": 1, "rate": 0.5, "wilson95": [0.09, 0.91]}
    acc = {
        "maps": 10, "safe_accepted": 0.9, "safe_accepted_wilson95": [0.88, 0.92],
        "holes_rejected": 0.95, "holes_rejected_wilson95": [0.94, 0.96],
        "safe_accepted_worst_map": 0.8, "holes_rejected_worst_map": 0.9,
        "maps_meeting_target": 7, "auc_mean": 0.99,
    }  # fmt: skip
    summary = {
        "table": {f"{m}/{f}": walk for m in MODELS for f in FAMILIES},
        "accuracy": {f"{m}/{f}": acc for m in MODELS for f in ACCURACY_SETS},
    }
    text = markdown_table(summary)
    assert all(f"| {m} |" in text for m in MODELS)
    assert "1/2 (9–91 %)" in text and "90.0 % (88–92 %)" in text and "7/10" in text
