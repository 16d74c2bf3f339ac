import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexopt.errors import ConfigError
from hexopt.footsteps.candidates import foothold_candidates
from hexopt.terrain import HeightMap


def random_map(seed, shape=(60, 80), res=0.01):
    rng = np.random.default_rng(seed)
    hm = HeightMap(rng.uniform(0, 0.02, shape), res, (-0.3, -0.2))
    cost = rng.uniform(0, 1, shape)
    valid = np.zeros(shape, bool)
    valid[5:-5, 5:-5] = True
    return hm, cost, valid


@given(st.integers(0, 1000), st.sampled_from([0.02, 0.03, 0.05]), st.floats(0.2, 1.0))
def test_candidates_are_safe_and_spread(seed, radius, max_cost):
    """Every candidate is a valid cell of cost <= max_cost, and no two are closer than the
    suppression radius."""
    hm, cost, valid = random_map(seed)
    cands = foothold_candidates(hm, cost, valid, max_cost=max_cost, nms_radius=radius)
    iy, ix = cands.cells.T
    assert valid[iy, ix].all() and (cost[iy, ix] <= max_cost).all()
    assert np.allclose(cands.cost, cost[iy, ix])
    assert np.allclose(cands.points[:, 2], hm.heights[iy, ix])
    if len(cands) > 1:
        d = np.linalg.norm(cands.points[:, None, :2] - cands.points[None, :, :2], axis=-1)
        np.fill_diagonal(d, np.inf)
        assert d.min() >= radius - 1e-9
    assert np.all(np.diff(cands.points[:, 0]) >= 0)


@given(st.integers(0, 1000))
def test_candidates_cover_safe_ground(seed):
    """Every safe cell has a candidate within three suppression radii (thinning, not loss)."""
    hm, cost, valid = random_map(seed)
    radius = 0.03
    cands = foothold_candidates(hm, cost, valid, max_cost=1.0, nms_radius=radius, map_margin=0)
    safe = np.argwhere(valid)
    x, y = hm.position_of(safe[:, 0], safe[:, 1])
    d = np.hypot(x[:, None] - cands.points[None, :, 0], y[:, None] - cands.points[None, :, 1])
    assert d.min(axis=1).max() <= 3 * radius


def test_cheapest_cell_of_each_region_wins():
    """On a map that is costly except one cell per 5 cm block, exactly those cells are chosen."""
    hm = HeightMap(np.zeros((50, 50)), 0.01)
    cost = np.ones((50, 50))
    cost[2::5, 3::5] = 0.0
    cands = foothold_candidates(hm, cost, max_cost=0.5, nms_radius=0.05)
    assert {tuple(c) for c in cands.cells} <= {
        (i, j) for i in range(2, 50, 5) for j in range(3, 50, 5)
    }
    assert len(cands) >= 0.8 * len(range(2, 49, 10)) * len(range(3, 49, 10))


def test_edge_margin_and_window():
    """edge_margin keeps candidates away from the invalid border; window() selects a box."""
    hm, cost, valid = random_map(3)
    cands = foothold_candidates(hm, cost * 0, valid, nms_radius=0.02, edge_margin=0.05)
    iy, ix = cands.cells.T
    assert iy.min() >= 10 and ix.min() >= 10 and iy.max() <= 49 and ix.max() <= 69
    idx = cands.window(0.0, 0.1, 0.0, 0.1)
    inside = (cands.points[:, 0] >= 0) & (cands.points[:, 0] <= 0.1)
    inside &= (cands.points[:, 1] >= 0) & (cands.points[:, 1] <= 0.1)
    assert sorted(idx) == sorted(np.flatnonzero(inside))


def test_bad_cost_inputs():
    """Costs of the wrong shape or outside [0, 1] on valid cells are ConfigErrors."""
    hm, cost, valid = random_map(0)
    with pytest.raises(ConfigError, match="shape"):
        foothold_candidates(hm, cost[:-1], valid)
    with pytest.raises(ConfigError, match=r"\[0, 1\]"):
        foothold_candidates(hm, cost + 2.0, valid)


def test_map_margin_without_a_valid_mask():
    """Without a valid mask, candidates still keep map_margin from every map edge."""
    hm = HeightMap(np.zeros((40, 50)), 0.01)
    cands = foothold_candidates(hm, np.zeros((40, 50)), nms_radius=0.01, map_margin=0.06)
    iy, ix = cands.cells.T
    assert iy.min() >= 6 and ix.min() >= 6 and iy.max() <= 33 and ix.max() <= 43
