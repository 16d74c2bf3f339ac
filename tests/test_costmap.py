"""Tests of the foothold cost map: grid, validity, models, file round trip, errors."""

import numpy as np
import pytest

from hexopt.errors import InputFileError, ModelMismatchError, OutOfMapError, TerrainError
from hexopt.learning import CostMap, compute_costmap, load_default_model
from hexopt.learning.oracle import evaluate_patches
from hexopt.terrain import HeightMap, make_terrain


@pytest.fixture(scope="module")
def dem():
    return make_terrain("jacksboro")


def test_default_costmap_is_on_the_terrain_grid_and_in_range(dem):
    """The cost map has the terrain's grid, costs in [0, 1], 1.0 exactly where invalid."""
    cm = compute_costmap(dem)
    assert cm.cost.shape == dem.shape and cm.valid.shape == dem.shape
    assert cm.terrain is dem
    assert np.all((cm.cost >= 0) & (cm.cost <= 1))
    assert np.all(cm.cost[~cm.valid] == 1.0)
    assert cm.model_name == load_default_model().name
    # Invalid exactly within half a patch (15 cells for the robust features) of the edge.
    k = load_default_model().spec.patch_size // 2
    assert not cm.valid[:k].any() and not cm.valid[:, -k:].any() and cm.valid[k:-k, k:-k].all()


def test_default_costmap_equals_the_model_on_extracted_patches(dem):
    """The cost map of the default (robust) model is the model's cost of each cell's patch."""
    from hexopt.features import extract_patches

    model = load_default_model()
    cm = compute_costmap(dem, model)
    cells = np.array([[15, 15], [50, 50], [84, 84], [20, 70]])
    direct = model.cost(extract_patches(dem, cells, model.spec.patch_spec()))
    np.testing.assert_allclose(cm.cost[cells[:, 0], cells[:, 1]], direct, atol=1e-9)


def test_linear_costmap_equals_the_model_on_extracted_patches(dem):
    """For the seed's template features, the banded feature-map path equals single patches."""
    from hexopt.features import extract_patches
    from hexopt.learning.datasets import template_patches
    from hexopt.learning.training import train_l1_model

    model = train_l1_model(template_patches("115"), features="templates")
    cm = compute_costmap(dem, model)
    cells = np.array([[5, 5], [50, 50], [94, 94], [20, 70]])
    direct = model.cost(extract_patches(dem, cells, model.spec.patch_spec()))
    np.testing.assert_allclose(cm.cost[cells[:, 0], cells[:, 1]], direct, atol=1e-5)


def test_oracle_costmap_equals_the_oracle_on_patches():
    """model='oracle' puts the oracle's cost of each cell's patch on that cell."""
    hm = make_terrain("rubble", length=0.6, width=0.5, n_rocks=10)
    cm = compute_costmap(hm, "oracle")
    from hexopt.features import PatchSpec, extract_patches

    cells = np.argwhere(cm.valid)[::37]
    patches = extract_patches(hm, cells, PatchSpec(size=31))
    expected = evaluate_patches(patches, hm.resolution).cost
    np.testing.assert_allclose(cm.cost[cells[:, 0], cells[:, 1]], expected, rtol=1e-12)
    assert cm.model_name == "oracle"


def test_default_model_ranks_flat_ground_above_a_stepping_stone_gap():
    """On stepping stones the default model finds stone tops cheaper than the pits between."""
    hm = make_terrain("stepping_stones", length=1.2, width=0.6)
    cm = compute_costmap(hm)
    oracle = compute_costmap(hm, "oracle")
    v = cm.valid
    good = v & (oracle.cost < 0.3)
    bad = v & (oracle.cost > 0.8)
    assert cm.cost[good].mean() < cm.cost[bad].mean()


def test_cost_at_uses_the_nearest_cell_and_rejects_points_off_the_map(dem):
    """cost_at(x, y) returns the nearest cell's cost; off-map points raise OutOfMapError."""
    cm = compute_costmap(dem)
    iy, ix = 40, 61
    x, y = dem.position_of(iy, ix)
    r = dem.resolution
    assert cm.cost_at(x + 0.4 * r, y - 0.4 * r) == cm.cost[iy, ix]
    np.testing.assert_array_equal(cm.cost_at(np.array([x, x]), np.array([y, y])), cm.cost[iy, ix])
    with pytest.raises(OutOfMapError):
        cm.cost_at(dem.extent[1] + 1.0, 0.0)


def test_costmap_file_round_trip(tmp_path, dem):
    """save then load gives the same costs, validity, terrain grid and model name."""
    cm = compute_costmap(dem)
    path = cm.save(tmp_path / "costmap.npz")
    back = CostMap.load(path)
    np.testing.assert_array_equal(back.cost, cm.cost)
    np.testing.assert_array_equal(back.valid, cm.valid)
    np.testing.assert_array_equal(back.terrain.heights, dem.heights)
    assert back.terrain.resolution == dem.resolution and back.terrain.origin == dem.origin
    assert back.model_name == cm.model_name
    with np.load(path) as data:
        assert {"cost", "valid", "heights", "resolution", "origin", "model_name"} <= set(data)


def test_resolution_mismatch_and_bad_inputs_are_clear_errors(tmp_path):
    """Another resolution, a map smaller than a patch, or a missing model file are errors."""
    coarse = make_terrain("flat", length=1.0, width=1.0, resolution=0.02)
    with pytest.raises(ModelMismatchError, match="0.02"):
        compute_costmap(coarse)
    with pytest.raises(TerrainError, match="smaller"):
        compute_costmap(HeightMap(np.zeros((8, 8)), 0.01))
    with pytest.raises(InputFileError, match="not found"):
        compute_costmap(make_terrain("flat", length=0.3, width=0.3), tmp_path / "none.json")
    with pytest.raises(InputFileError):
        CostMap.load(tmp_path / "missing.npz")
