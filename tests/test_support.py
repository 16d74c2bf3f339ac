import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial import ConvexHull

from hexopt.footsteps.support import (
    polygon_centroid,
    stability_margin,
    stability_margins,
    support_halfplanes,
)

coords = st.floats(-1.0, 1.0, allow_nan=False, width=64)
feet6 = arrays(np.float64, (6, 2), elements=coords)
points = arrays(np.float64, (2,), elements=st.floats(-1.5, 1.5, width=64))


def hull_margin(feet, p):
    """Oracle: scipy's hull equations n·x + c <= 0 inside, n unit outward."""
    hull = ConvexHull(feet)
    return float(np.min(-(hull.equations[:, :2] @ p + hull.equations[:, 2])))


def well_spread(feet):
    try:
        return ConvexHull(feet).volume > 1e-3
    except Exception:
        return False


def test_unit_square():
    """The centre of a unit square has margin 0.5; a point 0.2 outside has margin -0.2."""
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], float)
    assert stability_margin(sq, np.ones(5, bool), [0.5, 0.5]) == pytest.approx(0.5)
    assert stability_margin(sq, np.ones(5, bool), [1.2, 0.5]) == pytest.approx(-0.2)
    assert polygon_centroid(sq) == pytest.approx([0.5, 0.5])


@given(feet6, points)
def test_margin_matches_scipy_hull(feet, p):
    """The batched pair-enumeration margin equals the margin from scipy's convex hull."""
    if not well_spread(feet):
        return
    assert stability_margin(feet, np.ones(6, bool), p) == pytest.approx(
        hull_margin(feet, p), abs=1e-9
    )


@given(feet6, points, arrays(np.bool_, (6,)))
def test_stance_mask_selects_feet(feet, p, stance):
    """Masking feet out gives the margin of the hull of the remaining feet only."""
    if stance.sum() < 3 or not well_spread(feet[stance]):
        return
    assert stability_margin(feet, stance, p) == pytest.approx(
        hull_margin(feet[stance], p), abs=1e-9
    )


@given(feet6, points)
def test_halfplanes_agree_with_margin(feet, p):
    """A p <= b - m holds exactly for m = the stability margin (inside points)."""
    if not well_spread(feet):
        return
    A, b = support_halfplanes(feet)
    assert np.min(b - A @ p) == pytest.approx(stability_margin(feet, np.ones(6, bool), p), abs=1e-9)


@given(feet6)
def test_centroid_is_inside(feet):
    """The area centroid of a non-degenerate support polygon lies inside it."""
    if not well_spread(feet):
        return
    assert stability_margin(feet, np.ones(6, bool), polygon_centroid(feet)) > 0


def test_degenerate_polygons_are_not_stable():
    """Two feet, or feet on a line, give a margin <= 0 everywhere; one foot gives -inf."""
    line = np.array([[0, 0], [1, 0], [2, 0]], float)
    assert stability_margin(line, np.ones(3, bool), [1.0, 0.0]) <= 0
    assert stability_margin(line, np.ones(3, bool), [1.0, 0.3]) < 0
    assert stability_margin(line, [True, False, False], [0.0, 0.0]) == -np.inf


def test_batch_equals_loop():
    """A batch of polygons gives the same margins as one call each."""
    rng = np.random.default_rng(1)
    feet = rng.uniform(-1, 1, (20, 5, 3))
    stance = rng.uniform(size=(20, 5)) > 0.3
    pts = rng.uniform(-1, 1, (20, 2))
    batch = stability_margins(feet, stance, pts)
    single = [stability_margin(f, s, p) for f, s, p in zip(feet, stance, pts)]
    assert batch == pytest.approx(single)


def test_collinear_feet_give_one_halfplane_per_hull_edge():
    """Three stance feet on one hull edge yield that edge once: at most one row per hull edge."""
    feet = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.2, 0.3], [0.1, 0.3], [0.0, 0.3]])
    A, b = support_halfplanes(feet)
    assert len(A) == len(ConvexHull(feet).vertices) == 4
    assert np.min(b - A @ np.array([0.1, 0.15])) == pytest.approx(0.1)


def test_feet_on_one_line_give_its_two_sides():
    """Stance feet all on one line give the line's two half-planes, nothing repeated."""
    feet = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [5.0, 5.0]])
    A, b = support_halfplanes(feet, np.array([True, True, True, False]))
    assert len(A) == 2
    np.testing.assert_allclose(np.sort(A[:, 1]), [-1.0, 1.0])
