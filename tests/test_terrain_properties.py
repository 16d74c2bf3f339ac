"""Property tests of the generators and loaders over random parameters (hypothesis)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from hexopt.io.terrain_file import load_terrain, save_terrain
from hexopt.terrain import HeightMap, make_terrain

sizes = st.tuples(st.floats(0.6, 2.0), st.floats(0.3, 1.2), st.sampled_from([0.01, 0.02, 0.025]))


@settings(max_examples=25)
@given(
    name=st.sampled_from(["steps", "stepping_stones", "rubble", "fractal"]),
    size=sizes,
    seed=st.integers(0, 2**31 - 1),
)
def test_random_terrains_are_finite_bounded_and_flat_at_start(name, size, seed):
    """Random terrains have finite heights within their parameter bounds and stand at z=0 at 0."""
    length, width, resolution = size
    hm = make_terrain(name, length=length, width=width, resolution=resolution, seed=seed)
    assert np.all(np.isfinite(hm.heights))
    bounds = {
        "steps": (0.0, 0.05),
        "stepping_stones": (-0.2, 0.0),
        "rubble": (0.0, 0.04),
        "fractal": (-0.05, 0.05),
    }[name]
    assert bounds[0] - 1e-12 <= hm.heights.min() and hm.heights.max() <= bounds[1] + 1e-12
    assert float(hm.height(0.0, 0.0)) == pytest.approx(0.0, abs=1e-12)
    assert hm.extent[0] == pytest.approx(-0.5) and hm.contains(0.0, 0.0)


@settings(max_examples=25)
@given(
    heights=st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
    resolution=st.floats(0.001, 1.0),
    origin=st.tuples(st.floats(-100, 100), st.floats(-100, 100)),
)
def test_npz_round_trip_is_exact(tmp_path_factory, heights, resolution, origin):
    """save_terrain/load_terrain keep heights, resolution and origin bit for bit."""
    hm = HeightMap(np.array(heights).reshape(2, 3), resolution, origin, "x")
    path = save_terrain(hm, tmp_path_factory.mktemp("rt") / "m.npz")
    back = load_terrain(path)
    assert np.array_equal(back.heights, hm.heights)
    assert back.resolution == hm.resolution and back.origin == hm.origin


@settings(max_examples=25)
@given(
    pixels=st.lists(st.integers(0, 255), min_size=12, max_size=12),
    low=st.floats(-1.0, 1.0),
    span=st.floats(0.001, 1.0),
)
def test_image_heights_are_affine_in_pixel_values(tmp_path_factory, pixels, low, span):
    """An 8-bit image maps pixel p to low + span · p / 255, row order flipped."""
    array = np.array(pixels, dtype=np.uint8).reshape(3, 4)
    path = tmp_path_factory.mktemp("img") / "m.png"
    Image.fromarray(array, mode="L").save(path)
    hm = load_terrain(path, resolution=0.01, height_range=(low, low + span))
    assert hm.heights == pytest.approx(low + span * array[::-1] / 255.0, abs=1e-12)
