"""Tests of the foothold oracle on hand-made patches whose answer is obvious."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexopt.errors import ConfigError, TerrainError
from hexopt.learning.oracle import (
    OracleConfig,
    evaluate_patches,
    oracle_cost,
    oracle_labels,
    robot_oracle_config,
)

RES = 0.01
_C = (np.arange(11) - 5) * RES
Y, X = np.meshgrid(_C, _C, indexing="ij")
R = np.hypot(X, Y)


def slope(deg: float) -> np.ndarray:
    return np.tan(np.radians(deg)) * X


FLAT = np.zeros((11, 11))
GOOD = {
    "flat": FLAT,
    "gentle slope 5°": slope(5.0),
    "shallow indentation": np.where(R < 0.016, -0.003, 0.0),
    "smooth bowl": -0.004 * np.clip(1 - (R / 0.04) ** 2, 0, None),
}
BAD = {
    "steep slope 30°": slope(30.0),
    "dome": 0.02 * np.exp(-((R / 0.02) ** 2)),
    "peak": np.where(R < 0.006, 0.03, 0.0),
    "narrow deep hole": np.where(R < 0.016, -0.04, 0.0),
    "step edge": np.where(X > 0, 0.05, 0.0),
    "narrow deep groove": np.where(np.abs(X) < 0.012, -0.03, 0.0),
}


@pytest.mark.parametrize("name", GOOD)
def test_obvious_good_patches_are_good(name):
    """Flat ground, gentle slopes and small indentations are good footholds."""
    assert oracle_labels(GOOD[name], RES)[0] == 1


@pytest.mark.parametrize("name", BAD)
def test_obvious_bad_patches_are_bad(name):
    """Steep slopes, domes, peaks, step edges and narrow deep holes are bad footholds."""
    assert oracle_labels(BAD[name], RES)[0] == -1


def test_each_bad_patch_fails_for_the_physical_reason():
    """Slopes slip; narrow deep holes and peaks leave the foot's core unsupported."""
    stack = np.stack([BAD["steep slope 30°"], BAD["narrow deep hole"], BAD["peak"]])
    result = evaluate_patches(stack, RES)
    assert result.slip[0] > 1 and result.unsupported[0] < 1 and result.rim[0] < 1
    assert result.unsupported[1] > 1 and result.slip[1] < 1
    assert result.unsupported[2] > 1


def test_wide_shallow_hole_does_not_trap_the_foot_but_a_narrow_deep_one_does():
    """The support risk needs a hole narrower than the foot and deeper than support_depth."""
    wide = np.where(R < 0.045, -0.03, 0.0)
    result = evaluate_patches(np.stack([wide, BAD["narrow deep hole"]]), RES)
    assert result.unsupported[0] < 1 < result.unsupported[1]


# Known answers of the issue, on 31 x 31 patches (the default model's window) of exact
# shapes sampled at 1 cm; the Snake Monster's foot (r = 2.54 cm) with the default 1 cm margin.
_W = (np.arange(31) - 15) * RES
WY, WX = np.meshgrid(_W, _W, indexing="ij")
FOOT_DIAMETER = 2 * OracleConfig().foot_radius


def _stone(size: float, drop: float = 0.2, cx: float = 0.0) -> np.ndarray:
    on = (np.abs(WX - cx) <= size / 2) & (np.abs(WY) <= size / 2)
    return np.where(on, 0.0, -drop)


KNOWN = {
    "centre of an isolated stone 2x the foot diameter": (_stone(2 * FOOT_DIAMETER), 1),
    "3 cm from a trench edge on solid ground": (np.where((WX > 0.03) & (WX < 0.15), -0.25, 0), 1),
    "flat plateau wider than the foot": (np.where(np.hypot(WX, WY) < 0.06, 0.0, -0.1), 1),
    "floor of a 12 cm trench": (np.where(np.abs(WX) < 0.06, -0.25, 0.0), -1),
    "floor of a 16 cm trench": (np.where(np.abs(WX) < 0.08, -0.25, 0.0), -1),
    "floor of a 12 cm trench, 3 cm from its wall": (
        np.where((WX > -0.03) & (WX < 0.09), -0.25, 0.0),
        -1,
    ),
    "floor of the pit of a missing stone": (
        np.where((np.abs(WX) < 0.08) & (np.abs(WY) < 0.08), -0.2, 0.0),
        -1,
    ),
    "slit of 3 cm between two stones": (np.where(np.abs(WX) < 0.015, -0.2, 0.0), -1),
    "stone edge 0.5 cm away (within the margin)": (np.where(WX < 0.005, 0.0, -0.2), -1),
    "stone edge 1 cm away (at the margin)": (np.where(WX < 0.01, 0.0, -0.2), -1),
}


@pytest.mark.parametrize("name", KNOWN)
def test_known_answers_of_the_foot(name):
    """Plateaus wider than the foot are good; hole floors, slits and edges within the margin bad."""
    patch, label = KNOWN[name]
    assert oracle_labels(patch, RES)[0] == label


def test_trench_floor_is_bad_for_the_rim_and_a_wall_on_one_side_is_not():
    """A trench floor fails the rim test; the foot of a stair riser 4 cm away passes it."""
    trench = np.where(np.abs(WX) < 0.06, -0.25, 0.0)
    riser = np.where(WX > 0.04, 0.06, 0.0)
    result = evaluate_patches(np.stack([trench, riser]), RES)
    assert result.rim[0] > 1 and result.unsupported[0] < 1
    assert result.rim[1] == 0 and result.label[1] == 1


def test_margin_is_configurable_and_widens_the_bad_band_at_edges():
    """With a larger placement error, a cell further from a stone edge becomes bad."""
    edge = np.where(WX < 0.025, 0.0, -0.2)
    assert oracle_labels(edge, RES)[0] == 1
    assert oracle_labels(edge, RES, OracleConfig(placement_error=0.02))[0] == -1


def test_a_trench_floor_wider_than_the_window_is_reachable():
    """Without walls within clearance_radius the rim test has nothing to object to."""
    trench = np.where(np.abs(WX) < 0.06, -0.25, 0.0)
    config = OracleConfig(clearance_radius=0.05)
    assert evaluate_patches(trench, RES, config).rim[0] == 0


def test_cost_is_half_exactly_at_the_label_boundary():
    """cost > 0.5 if and only if the label is bad; costs lie in [0, 1)."""
    patches = np.stack([slope(a) for a in np.linspace(0, 40, 41)])
    result = evaluate_patches(patches, RES)
    assert np.all((result.cost > 0.5) == (result.label == -1))
    assert np.all((result.cost >= 0) & (result.cost < 1))


def test_cost_grows_with_slope():
    """On planes the cost is non-decreasing in the slope angle."""
    costs = oracle_cost(np.stack([slope(a) for a in np.linspace(0, 45, 46)]), RES)
    assert np.all(np.diff(costs) >= -1e-9)


def test_more_friction_makes_more_slopes_good():
    """Raising μ never turns a good slope bad, and turns some bad slopes good."""
    patches = np.stack([slope(a) for a in np.linspace(0, 40, 41)])
    low = oracle_labels(patches, RES, OracleConfig(mu=0.6))
    high = oracle_labels(patches, RES, OracleConfig(mu=1.2))
    assert np.all(high >= low) and np.any(high > low)


@given(
    offset=st.floats(-1.0, 1.0),
    k=st.integers(0, 3),
    seed=st.integers(0, 2**16),
)
def test_oracle_is_invariant_to_height_offset_and_quarter_turns(offset, k, seed):
    """Adding a constant height or rotating the patch by 90° does not change the verdict."""
    patch = np.random.default_rng(seed).normal(0.0, 0.004, (11, 11))
    base = evaluate_patches(patch, RES)
    moved = evaluate_patches(np.rot90(patch, k) + offset, RES)
    np.testing.assert_allclose(moved.cost, base.cost, atol=1e-6)


def test_oracle_is_deterministic_and_chunking_does_not_matter():
    """The same patches give the same costs, whatever the chunk size."""
    patches = np.random.default_rng(3).normal(0.0, 0.005, (50, 11, 11))
    a = evaluate_patches(patches, RES).cost
    b = evaluate_patches(patches, RES, chunk=7).cost
    np.testing.assert_array_equal(a, b)


def test_config_defaults_match_the_robot_description():
    """The default foot radius and μ are the Snake Monster's, read from the robot description."""
    config = robot_oracle_config("snake_monster")
    assert config.foot_radius == pytest.approx(OracleConfig().foot_radius)
    assert config.mu == pytest.approx(OracleConfig().mu)


def test_another_robot_gets_its_own_foot_and_friction():
    """solo12's smaller foot and lower μ come from its description and change the verdicts."""
    solo = robot_oracle_config("solo12")
    assert solo.foot_radius < OracleConfig().foot_radius and solo.mu < OracleConfig().mu
    patches = np.stack([slope(a) for a in np.linspace(0, 30, 31)])
    assert oracle_labels(patches, RES, solo).sum() < oracle_labels(patches, RES).sum()


def test_point_feet_cannot_be_judged():
    """A robot without a foot sphere is refused with a hint."""

    class PointFeet:
        name, foot_radius, mu = "pointy", 0.0, 0.8

    with pytest.raises(ConfigError, match="point feet"):
        robot_oracle_config(PointFeet())


def test_bad_config_and_bad_patches_raise_clear_errors():
    """Invalid parameters, even-sized or NaN patches and too-small patches are hexopt errors."""
    with pytest.raises(ConfigError, match="mu"):
        OracleConfig(mu=-1.0)
    with pytest.raises(ConfigError, match="friction_safety"):
        OracleConfig(friction_safety=0.5)
    with pytest.raises(ConfigError, match="shank_angle"):
        OracleConfig(shank_angle=2.0)
    with pytest.raises(TerrainError, match="odd"):
        evaluate_patches(np.zeros((3, 10, 10)), RES)
    with pytest.raises(TerrainError, match="NaN"):
        evaluate_patches(np.full((11, 11), np.nan), RES)
    with pytest.raises(ConfigError, match="larger patch"):
        evaluate_patches(np.zeros((5, 5)), RES)
