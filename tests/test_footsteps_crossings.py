"""Crossing terrains and their exact-geometry foothold cost (hexopt.footsteps.crossings)."""

import numpy as np
import pytest
from scipy import ndimage

from hexopt.errors import ConfigError
from hexopt.footsteps.crossings import (
    CROSSING_RADIUS,
    START_PLATFORM,
    family_crossing,
    random_crossing,
    truth_cost,
)
from hexopt.terrain import make_terrain
from hexopt.terrain.families import planar_safe_mask


def cost_at(hm, cost, x, y):
    iy, ix = hm.cell_of(np.array([x]), np.array([y]))
    return float(cost[iy[0], ix[0]])


def test_isolated_stone_is_safe_only_3cm_inside_its_edges():
    """On a lone 10 cm stone (top grid points |x - 0.2| ≤ 5 cm) a foot centre is safe (the
    crossings' truth) at the centre and 3 cm inside the last top point, not 2 cm inside it."""
    flat = make_terrain("flat", length=1.0, width=0.6)
    top = (np.abs(flat.x_coords[None, :] - 0.2) <= 0.05) & (np.abs(flat.y_coords[:, None]) <= 0.05)
    hm = flat.with_heights(np.where(top, 0.0, -0.2))
    cost = np.where(planar_safe_mask(hm, CROSSING_RADIUS) & top, 0.0, 1.0)
    assert cost_at(hm, cost, 0.2, 0.0) == 0.0
    assert cost_at(hm, cost, 0.22, 0.0) == 0.0  # 3 cm from the edge at x = 0.25
    assert cost_at(hm, cost, 0.23, 0.0) == 1.0  # 2 cm from it
    assert set(np.unique(cost)) == {0.0, 1.0}


def test_trench_edges_and_floor():
    """Beside a 10 cm trench (floor grid points x = 0.60 … 0.69 m) the ground whose nearest
    floor point is 4 cm away is safe, 3 cm is not, and no cell of the floor is safe."""
    truth = family_crossing("trench", gap_width=0.1, depth=0.25, start_x=0.6)
    hm, cost = truth.heightmap, truth_cost(truth)
    assert cost_at(hm, cost, 0.56, 0.0) == 0.0 and cost_at(hm, cost, 0.57, 0.0) == 1.0
    assert cost_at(hm, cost, 0.73, 0.0) == 0.0 and cost_at(hm, cost, 0.72, 0.0) == 1.0
    floor = hm.heights < -0.1
    assert floor.any() and (cost[floor] == 1.0).all()


def test_only_stones_and_trenches_and_their_parameters_are_accepted():
    """A crossing of another family, or a parameter the family lacks, is a ConfigError."""
    with pytest.raises(ConfigError, match="stones or trench"):
        family_crossing("rubble")
    with pytest.raises(ConfigError, match="stone_size"):
        family_crossing("trench", stone_size=0.1)


def test_stone_field_removes_about_the_asked_fraction_and_keeps_the_platform():
    """With 25 % missing, between 15 % and 35 % of the stones off the platform are gone, the
    platform stays solid, the same seed gives the same field and the holes are at -depth."""
    stones = {"stone_size": 0.1, "gap": 0.03, "depth": 0.2}
    full = family_crossing("stones", 3, **stones, missing=0.0)
    some = family_crossing("stones", 3, **stones, missing=0.25)
    again = family_crossing("stones", 3, **stones, missing=0.25)
    hm, top = some.heightmap, ~some.hole
    assert np.array_equal(hm.heights, again.heightmap.heights)
    n_full, n_left = ndimage.label(~full.hole)[1], ndimage.label(top)[1]
    assert 0.15 <= 1 - (n_left - 1) / (n_full - 1) <= 0.35
    X, Y = np.meshgrid(hm.x_coords, hm.y_coords)
    platform = (np.abs(X) <= START_PLATFORM) & (np.abs(Y) <= START_PLATFORM)
    assert top[platform].all()
    assert set(np.unique(hm.heights)) == {0.0, -0.2}
    with pytest.raises(ConfigError):
        family_crossing("stones", 3, **stones, missing=1.0)


@pytest.mark.parametrize("seed", range(5))
def test_random_crossings_stay_in_the_issue_ranges(seed):
    """Drawn stone fields, trenches and bridged trenches keep to their ranges, the start stance
    is safe and the goal is beyond the obstacle."""
    stones = random_crossing("stones", seed)
    p = stones.params
    assert 0.09 <= p["stone_size"] <= 0.10 and 0.12 <= p["spacing"] <= 0.13
    assert 0.15 <= p["depth"] <= 0.20 and 0.20 <= p["missing"] <= 0.25
    ditch = random_crossing("trench", seed)
    assert 0.04 <= ditch.params["gap_width"] <= 0.12 and ditch.params["depth"] == 0.25
    assert ditch.goal.x > ditch.params["start_x"] + ditch.params["gap_width"] + 0.4
    detour = random_crossing("detour", seed)
    assert 0.1 <= detour.params["bridge_y"] <= 0.3 and detour.params["side"] in (-1.0, 1.0)
    for crossing in (stones, ditch, detour):
        assert cost_at(crossing.terrain, crossing.cost, 0.0, 0.0) == 0.0
    with pytest.raises(ConfigError):
        random_crossing("lava", seed)
