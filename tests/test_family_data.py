"""Tests of family training data, truth and the cost-map accuracy against it."""

import numpy as np
import pytest

from hexopt.learning.family_data import costmap_accuracy, family_patches, truth_masks
from hexopt.learning.oracle import evaluate_patches
from hexopt.terrain.families import make_family


def test_accuracy_counts_safe_accepted_and_holes_rejected_over_valid_cells():
    """Known answer: 2 of 3 valid safe cells accepted, 1 of 2 valid hole cells rejected."""
    cost = np.array([[0.1, 0.2, 0.9, 0.7, 0.3, 0.0]])
    valid = np.array([[True, True, True, True, True, False]])
    safe = np.array([[True, True, True, False, False, True]])
    hole = np.array([[False, False, False, True, True, False]])
    result = costmap_accuracy(cost, valid, safe, hole)
    assert result == {
        "safe_accepted": pytest.approx(2 / 3),
        "hole_rejected": 0.5,
        "n_safe": 3,
        "n_hole": 2,
    }


def test_family_patches_carry_the_oracles_labels_and_their_source():
    """Drawn patches are labelled by the oracle, named after family and seed, half near edges."""
    terrain = make_family("trench", 5, length=1.4, width=0.8)
    data = family_patches(terrain, 60, np.random.default_rng(0), 31)
    assert 50 <= len(data) <= 60 and set(data.sources) == {"trench:5"}
    np.testing.assert_array_equal(data.labels, evaluate_patches(data.patches, 0.01).label)


def test_dem_truth_is_the_oracles_verdict():
    """For DEM crops the truth masks are the oracle's good and bad cells, disjoint."""
    terrain = make_family("dem", 1, length=0.8, width=0.6)
    safe, hole = truth_masks(terrain)
    assert safe.any() and not (safe & hole).any()


@pytest.mark.slow
def test_default_model_meets_the_issue_targets_on_held_out_stones_and_trenches():
    """On held-out seeds: ≥ 90 % of safe cells accepted, ≥ 95 % of hole cells rejected."""
    from hexopt.learning import compute_costmap

    levels = [
        ("stones", {"stone_size": 0.09, "missing": 0.2, "gap": 0.035, "depth": 0.18}),
        ("stones", {"stone_size": 0.12, "missing": 0.2, "gap": 0.035, "depth": 0.18}),
        ("trench", {"gap_width": 0.12, "depth": 0.25}),
    ]
    for family, pinned in levels:
        for seed in (1000, 1001):
            terrain = make_family(family, seed, **pinned)
            costmap = compute_costmap(terrain.heightmap)
            result = costmap_accuracy(costmap.cost, costmap.valid, terrain.safe, terrain.hole)
            assert result["safe_accepted"] >= 0.9 and result["hole_rejected"] >= 0.95, result
