import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from hexopt.errors import ConfigError, TerrainError
from hexopt.features import (
    PatchSpec,
    extract_patch,
    feature_bands,
    feature_map,
    patch_features,
    patch_valid_mask,
    template_bank,
)
from hexopt.terrain import HeightMap, make_terrain

BANK = template_bank("115")


def oracle(patch, bank, h):
    """Direct definition x_k = exp(-h Σ (t_k - c)²), one template at a time."""
    return np.array([np.exp(-h * np.sum((t - patch) ** 2)) for t in bank.templates])


@given(
    arrays(np.float64, (13, 11), elements=st.floats(-0.05, 0.05)),
    st.sampled_from([1.0, 50.0, 400.0]),
)
def test_patch_features_match_the_definition(patch, h):
    """patch_features equals exp(-h Σ (t - c)²) computed template by template."""
    patch = patch[:11]
    assert patch_features(patch[None], BANK, h)[0] == pytest.approx(
        oracle(patch, BANK, h), abs=1e-12
    )


@given(
    arrays(
        np.float64,
        st.tuples(st.integers(11, 24), st.integers(11, 30)),
        elements=st.floats(-0.05, 0.05),
    ),
    st.booleans(),
    st.integers(1, 40),
)
def test_feature_map_matches_the_per_patch_oracle(heights, relative, tile):
    """Every valid cell of feature_map (float64, any tile) equals the per-patch definition."""
    hm = HeightMap(heights, 0.01)
    spec = PatchSpec(relative_to_centre=relative)
    F = feature_map(hm, BANK, 50.0, spec, tile=tile, dtype=np.float64)
    mask = patch_valid_mask(hm, spec)
    assert np.all(np.isnan(F[~mask]))
    for iy, ix in np.argwhere(mask)[:: max(1, mask.sum() // 15)]:
        expected = oracle(extract_patch(hm, iy, ix, spec), BANK, 50.0)
        assert F[iy, ix] == pytest.approx(expected, abs=1e-10)


def test_float32_map_is_accurate_and_shift_invariant():
    """float32 features agree with float64 to 1e-5, also on a map lifted by 500 m."""
    hm = make_terrain("rubble", length=0.8, width=0.5, seed=1)
    F64 = feature_map(hm, BANK, 50.0, dtype=np.float64)
    lifted = hm.with_heights(hm.heights + 500.0)
    F32 = feature_map(lifted, BANK, 50.0)
    assert F32.dtype == np.float32
    mask = patch_valid_mask(hm)
    assert np.abs(F32[mask] - F64[mask]).max() < 1e-5
    assert 0.0 <= F32[mask].min() and F32[mask].max() <= 1.0


def _same_features(a: np.ndarray, b: np.ndarray) -> bool:
    """Same NaN cells and values within a few float32 ulps of the [0, 1] features.

    Not bit for bit: the BLAS picks its kernels by matrix shape and thread, so the summation
    order, and the last bits, can depend on the tile size and the workers (seen on an AMD EPYC:
    5.4e-7; none on a Xeon).
    """
    same_nan = np.array_equal(np.isnan(a), np.isnan(b))
    return same_nan and np.allclose(a, b, rtol=0.0, atol=2e-6, equal_nan=True)


def test_tiles_bands_and_out_agree(tmp_path):
    """Tile size and thread count do not change the result; nor do feature_bands and out=."""
    hm = make_terrain("fractal", length=0.6, width=0.4, seed=2)
    ref = feature_map(hm, BANK, 50.0, tile=8, workers=1)
    assert _same_features(feature_map(hm, BANK, 50.0, tile=300), ref)
    assert _same_features(feature_map(hm, BANK, 50.0, tile=8, workers=3), ref)
    mm = np.lib.format.open_memmap(tmp_path / "f.npy", "w+", np.float32, ref.shape)
    feature_map(hm, BANK, 50.0, tile=16, out=mm)
    assert _same_features(mm, ref)
    rows_seen = []
    for rows, block in feature_bands(hm, BANK, 50.0, tile=16, workers=2):
        assert _same_features(block, ref[rows])
        rows_seen.extend(range(rows.start, rows.stop))
    assert rows_seen == list(range(5, hm.ny - 5))


def test_flat_terrain_matches_the_flat_template():
    """On flat ground the 'flat' feature is 1 everywhere it is defined."""
    hm = make_terrain("flat", length=0.3, width=0.3)
    F = feature_map(hm, BANK, 50.0)
    flat = BANK.names.index("flat")
    assert np.allclose(F[patch_valid_mask(hm), flat], 1.0)


def test_stair_edge_is_seen_by_step_templates():
    """2.5 cells before a 3 cm riser, the matching step-up template scores exactly 1."""
    hm = make_terrain("stairs", riser=0.03, tread=0.3, start_x=0.5, n_steps=1, resolution=0.01)
    F = feature_map(hm, BANK, 50.0, dtype=np.float64)
    iy, ix = hm.cell_of(0.47, 0.0)  # the riser is between x = 0.49 and 0.50
    k = BANK.names.index("step_up_0.03_az000")
    assert F[iy, ix, k] == pytest.approx(1.0)
    assert np.argmax(F[iy, ix]) == k


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"h": 0.0}, ConfigError, "bandwidth"),
        ({"h": float("nan")}, ConfigError, "bandwidth"),
        ({"spec": PatchSpec(size=9)}, ConfigError, "size"),
        ({"tile": 0}, ConfigError, "tile"),
        ({"dtype": np.int32}, ConfigError, "dtype"),
        ({"dtype": "no-such-type"}, ConfigError, "dtype"),
        ({"workers": 0}, ConfigError, "workers"),
        ({"out": np.empty((2, 2, 2), np.float32)}, ConfigError, "out"),
    ],
)
def test_bad_arguments(kwargs, error, match):
    """Bad bandwidth, patch size, tile, dtype or out array are ConfigErrors naming the option."""
    hm = make_terrain("flat", length=0.3, width=0.3)
    args = {"h": 50.0} | kwargs
    with pytest.raises(error, match=match):
        feature_map(hm, BANK, **args)
    if "out" not in kwargs:
        with pytest.raises(error, match=match):
            feature_bands(hm, BANK, **args)


def test_map_smaller_than_a_patch():
    """A map smaller than a patch is a TerrainError, before any work is done."""
    with pytest.raises(TerrainError, match="smaller than"):
        feature_map(HeightMap(np.zeros((20, 9)), 0.01), BANK, 50.0)
