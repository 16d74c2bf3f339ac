"""Tests of the robust template features (clipped heights, two scales, shape statistics)."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.features import patch_features, template_bank
from hexopt.features.robust import N_STATISTICS, robust_features, robust_patch_size

BANK = template_bank("115")
SIDE = robust_patch_size(11, 3)
_C = (np.arange(SIDE) - SIDE // 2) * 0.01
Y, X = np.meshgrid(_C, _C, indexing="ij")


def test_shape_is_two_scales_of_templates_plus_statistics():
    """31 × 31 patches give 2 × 115 kernel features and the statistics."""
    assert SIDE == 31
    out = robust_features(np.zeros((4, SIDE, SIDE)), BANK, 50.0)
    assert out.shape == (4, 2 * len(BANK) + N_STATISTICS)


def test_large_drop_does_not_saturate_the_features():
    """On a 20 cm drop every seed feature is ~0; the robust kernels still respond."""
    drop = np.where(X > 0.03, -0.20, 0.0)
    centre = drop[10:21, 10:21]
    assert patch_features(centre[None], BANK, 50.0).max() < 1e-6
    robust = robust_features(drop, BANK, 50.0)[0, : 2 * len(BANK)]
    assert robust.max() > 0.1


def test_a_stone_top_and_a_trench_floor_get_different_statistics():
    """Walled within 10 cm is high on a trench floor, not on a stone's top or a riser's foot."""
    stone = np.where((np.abs(X) < 0.05) & (np.abs(Y) < 0.05), 0.0, -0.2)
    trench = np.where(np.abs(X) < 0.06, -0.25, 0.0)
    riser = np.where(X > 0.04, 0.06, 0.0)
    stats = robust_features(np.stack([stone, trench, riser]), BANK, 50.0)[:, -N_STATISTICS:]
    walled = stats[:, -2]
    assert walled[1] > 1.0 and walled[0] <= 0 and walled[2] <= 0


def test_features_ignore_the_absolute_height():
    """Adding a constant height changes no feature."""
    patch = np.random.default_rng(1).normal(0, 0.01, (3, SIDE, SIDE))
    np.testing.assert_allclose(
        robust_features(patch + 0.7, BANK, 50.0), robust_features(patch, BANK, 50.0), atol=1e-9
    )


def test_wrong_patch_size_and_bad_settings_are_config_errors():
    """An 11 × 11 patch, a non-positive clip or stride are refused with a clear message."""
    with pytest.raises(ConfigError, match="31, 31"):
        robust_features(np.zeros((2, 11, 11)), BANK, 50.0)
    with pytest.raises(ConfigError, match="clip"):
        robust_features(np.zeros((1, SIDE, SIDE)), BANK, 50.0, clip=0.0)
    with pytest.raises(ConfigError, match="stride"):
        robust_features(np.zeros((1, SIDE, SIDE)), BANK, 50.0, stride=0)


def test_feature_map_equals_the_features_of_each_cells_patch():
    """robust_feature_map gives, at every interior cell, robust_features of its 31 × 31 patch."""
    from hexopt.features import PatchSpec, extract_patches
    from hexopt.features.robust import robust_feature_map
    from hexopt.terrain import make_terrain

    hm = make_terrain("stepping_stones", length=0.5, width=0.4, stone_size=0.09, spacing=0.12)
    full = robust_feature_map(hm.heights, BANK, 50.0)
    cells = np.argwhere(np.ones(hm.shape, bool))[::53]
    cells = cells[
        (cells >= 15).all(axis=1) & (cells[:, 0] < hm.ny - 15) & (cells[:, 1] < hm.nx - 15)
    ]
    direct = robust_features(extract_patches(hm, cells, PatchSpec(size=SIDE)), BANK, 50.0)
    np.testing.assert_allclose(full[cells[:, 0], cells[:, 1]], direct, atol=1e-12)
