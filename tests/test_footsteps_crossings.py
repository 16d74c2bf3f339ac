"""Crossing terrains and their exact-geometry foothold cost (hexopt.footsteps.crossings)."""

import numpy as np
import pytest
from scipy import ndimage

from hexopt.errors import ConfigError
from hexopt.footsteps.crossings import (
    START_PLATFORM,
    exact_cost,
    random_crossing,
    stone_field,
    trench,
)
from hexopt.terrain import make_terrain


def cost_at(hm, cost, x, y):
    iy, ix = hm.cell_of(np.array([x]), np.array([y]))
    return float(cost[iy[0], ix[0]])


def test_isolated_stone_is_safe_only_3cm_inside_its_edges():
    """On a lone 10 cm stone (top grid points |x - 0.2| ≤ 5 cm) a foot centre is safe at the
    centre and 3 cm inside the last top point, not 2 cm inside it; the pit floor is unsafe."""
    hm = make_terrain("flat", length=1.0, width=0.6)
    top = (np.abs(hm.x_coords[None, :] - 0.2) <= 0.05) & (np.abs(hm.y_coords[:, None]) <= 0.05)
    cost = exact_cost(hm, top, 0.03)
    assert cost_at(hm, cost, 0.2, 0.0) == 0.0
    assert cost_at(hm, cost, 0.22, 0.0) == 0.0  # 3 cm from the edge at x = 0.25
    assert cost_at(hm, cost, 0.23, 0.0) == 1.0  # 2 cm from it
    assert cost_at(hm, cost, 0.2, 0.15) == 1.0  # the floor
    assert set(np.unique(cost)) == {0.0, 1.0}


def test_trench_edges_and_floor():
    """Beside a 10 cm trench (floor grid points x = 0.60 … 0.69 m) the ground whose nearest
    floor point is 4 cm away is safe, 3 cm is not, and no cell of the floor is safe."""
    hm, top = trench(gap_width=0.1, depth=0.25, start_x=0.6)
    cost = exact_cost(hm, top, 0.03)
    assert cost_at(hm, cost, 0.56, 0.0) == 0.0 and cost_at(hm, cost, 0.57, 0.0) == 1.0
    assert cost_at(hm, cost, 0.73, 0.0) == 0.0 and cost_at(hm, cost, 0.72, 0.0) == 1.0
    floor = hm.heights < -0.1
    assert floor.any() and (cost[floor] == 1.0).all()


def test_zero_radius_is_the_top_mask_and_bad_inputs_are_rejected():
    """Radius 0 marks exactly the top faces safe; a wrong mask shape or a negative radius is
    a ConfigError."""
    hm, top = trench(gap_width=0.1, depth=0.25)
    assert np.array_equal(exact_cost(hm, top, 0.0) == 0.0, top)
    with pytest.raises(ConfigError):
        exact_cost(hm, top[:-1], 0.03)
    with pytest.raises(ConfigError):
        exact_cost(hm, top, -0.01)


def test_stone_field_removes_about_the_asked_fraction_and_keeps_the_platform():
    """With 25 % missing, between 15 % and 35 % of the stones off the platform are gone, the
    platform stays solid, the same seed gives the same field and the holes are at -depth."""
    full, top_full = stone_field(stone_size=0.1, spacing=0.13, depth=0.2, missing=0.0, seed=3)
    hm, top = stone_field(stone_size=0.1, spacing=0.13, depth=0.2, missing=0.25, seed=3)
    again, _ = stone_field(stone_size=0.1, spacing=0.13, depth=0.2, missing=0.25, seed=3)
    assert np.array_equal(hm.heights, again.heights)
    n_full, n_left = ndimage.label(top_full)[1], ndimage.label(top)[1]
    assert 0.15 <= 1 - (n_left - 1) / (n_full - 1) <= 0.35
    X, Y = np.meshgrid(hm.x_coords, hm.y_coords)
    platform = (np.abs(X) <= START_PLATFORM) & (np.abs(Y) <= START_PLATFORM)
    assert top[platform].all()
    assert set(np.unique(hm.heights)) == {0.0, -0.2}
    with pytest.raises(ConfigError):
        stone_field(stone_size=0.1, spacing=0.13, depth=0.2, missing=1.0, seed=3)


@pytest.mark.parametrize("seed", range(5))
def test_random_crossings_stay_in_the_issue_ranges(seed):
    """Drawn stone fields and trenches keep to issue 10's ranges, the start stance is safe and
    the goal is beyond the obstacle."""
    stones = random_crossing("stones", seed)
    p = stones.params
    assert 0.09 <= p["stone_size"] <= 0.10 and 0.12 <= p["spacing"] <= 0.13
    assert 0.15 <= p["depth"] <= 0.20 and 0.20 <= p["missing"] <= 0.25
    ditch = random_crossing("trench", seed)
    assert 0.04 <= ditch.params["gap_width"] <= 0.12 and ditch.params["depth"] == 0.25
    assert ditch.goal.x > ditch.params["start_x"] + ditch.params["gap_width"] + 0.4
    for crossing in (stones, ditch):
        assert cost_at(crossing.terrain, crossing.cost, 0.0, 0.0) == 0.0
    with pytest.raises(ConfigError):
        random_crossing("lava", seed)
