"""Tests of the procedural terrain families and their exact foothold truth."""

import numpy as np
import pytest
from scipy import ndimage

from hexopt.errors import ConfigError
from hexopt.terrain.families import (
    DEFAULT_RADIUS,
    FAMILIES,
    make_family,
    planar_safe_mask,
)
from hexopt.terrain.heightmap import HeightMap

SMALL = {"length": 1.4, "width": 0.8}


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_terrain_other_seed_other_terrain(family):
    """A family's map and truth are a function of the seed; another seed draws another map."""
    a, b = make_family(family, 3, **SMALL), make_family(family, 3, **SMALL)
    c = make_family(family, 4, **SMALL)
    np.testing.assert_array_equal(a.heightmap.heights, b.heightmap.heights)
    np.testing.assert_array_equal(a.safe, b.safe)
    assert a.params == b.params and a.params != c.params
    assert not (a.safe & a.hole).any()


@pytest.mark.parametrize("family", [f for f in FAMILIES if f != "dem"])
def test_start_area_is_level_ground_the_truth_calls_safe(family):
    """The robot's start around (0, 0) is level at z = 0 and safe."""
    terrain = make_family(family, 0, **SMALL)
    iy, ix = terrain.heightmap.cell_of(0.0, 0.0)
    assert terrain.heightmap.heights[iy, ix] == pytest.approx(0.0)
    assert terrain.safe[iy, ix]


def test_no_safe_cell_lies_within_the_foot_of_a_hole_or_an_edge():
    """Every safe cell of stones has no floor grid point within radius + one cell."""
    terrain = make_family("stones", 7, stone_size=0.09, missing=0.3, **SMALL)
    res = terrain.heightmap.resolution
    distance = ndimage.distance_transform_edt(~terrain.hole) * res
    assert terrain.safe.any() and terrain.hole.any()
    assert distance[terrain.safe].min() > DEFAULT_RADIUS
    depth = terrain.params["depth"]
    np.testing.assert_allclose(terrain.heightmap.heights[terrain.hole], -depth)


def test_pinned_parameters_are_used_and_unknown_ones_refused():
    """Pinned parameters replace the draw; an unknown parameter or family is a ConfigError."""
    terrain = make_family("trench", 1, gap_width=0.12, depth=0.25)
    assert terrain.params["gap_width"] == 0.12 and terrain.params["depth"] == 0.25
    floor_cols = np.flatnonzero(terrain.hole.any(axis=0))
    assert 11 <= floor_cols.size <= 13  # 12 cm at 1 cm per cell
    with pytest.raises(ConfigError, match="not a parameter"):
        make_family("trench", 1, stone_size=0.1)
    with pytest.raises(ConfigError, match="unknown terrain family"):
        make_family("lava", 1)


def test_planar_truth_accepts_gentle_planes_and_rejects_steep_ones_and_edges():
    """A 10° plane is safe inside, a 25° plane nowhere; cells near a step are not safe."""
    x = np.arange(60) * 0.01
    grid = np.tile(x, (40, 1))
    gentle = planar_safe_mask(HeightMap(np.tan(np.radians(10)) * grid, 0.01))
    steep = planar_safe_mask(HeightMap(np.tan(np.radians(25)) * grid, 0.01))
    assert gentle[10:30, 10:50].all() and not steep.any()
    step = planar_safe_mask(HeightMap(np.where(grid > 0.3, 0.05, 0.0), 0.01))
    cols = np.flatnonzero(~step[20])
    near = np.abs(x[cols] - 0.305) < DEFAULT_RADIUS + 0.01
    assert step[20, 10] and step[20, 50] and near[5:-5].all()


def test_dem_crops_defer_to_the_oracle():
    """DEM crops have no exact geometry: their reference is the oracle and the masks empty."""
    terrain = make_family("dem", 2, **SMALL)
    assert terrain.reference == "oracle" and not terrain.safe.any()
