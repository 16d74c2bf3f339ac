"""Property tests of the template features (hypothesis)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from hexopt.features import (
    PatchSpec,
    extract_patches,
    feature_map,
    patch_features,
    patch_valid_mask,
    template_bank,
)
from hexopt.terrain import HeightMap

BANK = template_bank("51")
heights = arrays(np.float64, (16, 18), elements=st.floats(-0.05, 0.05))


@given(heights, st.floats(0.1, 100.0), st.floats(1.01, 10.0))
def test_features_in_unit_interval_and_decrease_with_h(h_map, h, factor):
    """Features lie in [0, 1] and a larger bandwidth never increases them."""
    hm = HeightMap(h_map, 0.01)
    cells = np.argwhere(patch_valid_mask(hm))
    patches = extract_patches(hm, cells)
    x1, x2 = patch_features(patches, BANK, h), patch_features(patches, BANK, h * factor)
    assert np.all((0.0 <= x1) & (x1 <= 1.0))
    assert np.all(x2 <= x1 + 1e-15)


@given(heights, st.floats(-10.0, 10.0))
def test_relative_features_ignore_a_constant_lift(h_map, lift):
    """With relative_to_centre, adding a constant to the map does not change any feature."""
    a = feature_map(HeightMap(h_map, 0.01), BANK, 50.0, dtype=np.float64)
    b = feature_map(HeightMap(h_map + lift, 0.01), BANK, 50.0, dtype=np.float64)
    assert np.allclose(a, b, atol=1e-9, equal_nan=True)


@settings(max_examples=20)
@given(heights, st.integers(0, 4), st.integers(0, 6))
def test_feature_map_is_translation_equivariant(h_map, dy, dx):
    """Cropping the map shifts its features by the same number of cells."""
    full = feature_map(HeightMap(h_map, 0.01), BANK, 50.0, dtype=np.float64)
    crop = feature_map(HeightMap(h_map[dy:, dx:], 0.01), BANK, 50.0, dtype=np.float64)
    valid = patch_valid_mask(HeightMap(h_map[dy:, dx:], 0.01))
    assert np.allclose(crop[valid], full[dy:, dx:][valid], atol=1e-12)


@given(st.sampled_from(range(len(BANK))), st.floats(0.5, 2.0))
def test_each_template_is_its_own_best_match(index, scale_h):
    """A patch equal to a template has feature 1 for it, the maximum over the bank."""
    x = patch_features(BANK.templates[index][None], BANK, 50.0 * scale_h)[0]
    assert x[index] == pytest.approx(1.0)
    assert x.max() == pytest.approx(1.0)


@given(st.integers(3, 8).map(lambda k: 2 * k + 1))
def test_other_patch_sizes_work_end_to_end(size):
    """Banks and maps of any odd patch size agree with the per-patch computation."""
    bank = template_bank("51", size=size)
    spec = PatchSpec(size=size)
    rng = np.random.default_rng(size)
    hm = HeightMap(rng.normal(0, 0.01, (size + 4, size + 6)), 0.01)
    F = feature_map(hm, bank, 50.0, spec, dtype=np.float64)
    cells = np.argwhere(patch_valid_mask(hm, spec))
    X = patch_features(extract_patches(hm, cells, spec), bank, 50.0)
    assert np.allclose(F[cells[:, 0], cells[:, 1]], X, atol=1e-10)
