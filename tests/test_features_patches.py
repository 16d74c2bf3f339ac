import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexopt.errors import ConfigError, TerrainError
from hexopt.features import PatchSpec, extract_patch, extract_patches, patch_valid_mask
from hexopt.terrain import HeightMap


def plane_map(a=0.3, b=-0.2, c=0.7, shape=(20, 25), res=0.01):
    iy, ix = np.mgrid[0 : shape[0], 0 : shape[1]]
    return HeightMap(c + res * (a * ix + b * iy), res)


@given(st.integers(5, 14), st.integers(5, 19))
def test_patch_orientation_on_a_plane(iy, ix):
    """patch[r, c] is the height at (iy-5+r, ix-5+c) minus the centre: rows y, columns x."""
    patch = extract_patch(plane_map(), iy, ix)
    r, c = np.mgrid[-5:6, -5:6]
    assert patch == pytest.approx(0.01 * (0.3 * c - 0.2 * r), abs=1e-12)
    assert patch[5, 5] == 0.0


def test_absolute_patches_keep_heights():
    """With relative_to_centre=False the patch holds the heights themselves."""
    hm = plane_map()
    patch = extract_patch(hm, 7, 9, PatchSpec(relative_to_centre=False))
    assert np.array_equal(patch, hm.heights[2:13, 4:15])


def test_many_patches_equal_single_ones():
    """extract_patches stacks extract_patch for each cell."""
    hm = HeightMap(np.random.default_rng(1).normal(0, 0.01, (30, 40)), 0.01)
    cells = np.array([[5, 5], [24, 34], [10, 20]])
    stack = extract_patches(hm, cells, PatchSpec(size=7))
    for cell, patch in zip(cells, stack, strict=True):
        assert np.array_equal(patch, extract_patch(hm, *cell, PatchSpec(size=7)))


def test_valid_mask_is_where_patches_exist():
    """patch_valid_mask is True exactly where extract_patch succeeds."""
    hm = plane_map(shape=(14, 16))
    spec = PatchSpec(size=9)
    mask = patch_valid_mask(hm, spec)
    assert mask.sum() == (14 - 8) * (16 - 8)
    for iy in range(14):
        for ix in range(16):
            if mask[iy, ix]:
                extract_patch(hm, iy, ix, spec)
            else:
                with pytest.raises(TerrainError):
                    extract_patch(hm, iy, ix, spec)


def test_edge_and_small_map_errors_name_the_problem():
    """A cell near the edge and a map smaller than a patch are TerrainErrors saying so."""
    with pytest.raises(TerrainError, match=r"first \(iy=2, ix=10\)"):
        extract_patches(plane_map(), np.array([[10, 10], [2, 10]]))
    with pytest.raises(TerrainError, match="smaller than a 11 × 11 patch"):
        extract_patch(HeightMap(np.zeros((8, 30)), 0.01), 4, 15)


@pytest.mark.parametrize("size", [4, 1, 2.5, True])
def test_patch_spec_validation(size):
    """PatchSpec sizes must be odd integers >= 3."""
    with pytest.raises(ConfigError):
        PatchSpec(size=size)


def test_cells_must_be_integer_pairs():
    """Cells given as floats or in the wrong shape are ConfigErrors."""
    with pytest.raises(ConfigError):
        extract_patches(plane_map(), np.array([[5.0, 6.0]]))
    with pytest.raises(ConfigError):
        extract_patches(plane_map(), np.array([5, 6]))
