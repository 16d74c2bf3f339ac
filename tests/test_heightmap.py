import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexopt.errors import OutOfMapError, TerrainError
from hexopt.terrain import HeightMap


def plane(a=0.1, b=-0.2, c=0.3, shape=(20, 30), res=0.02, origin=(0.5, -0.1)):
    ny, nx = shape
    x = origin[0] + res * np.arange(nx)
    y = origin[1] + res * np.arange(ny)
    X, Y = np.meshgrid(x, y)
    return HeightMap(a * X + b * Y + c, res, origin)


@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_bilinear_is_exact_on_a_plane(u, v):
    """Bilinear interpolation reproduces a plane, its gradient and its normal everywhere."""
    hm = plane()
    x0, x1, y0, y1 = hm.extent
    x, y = x0 + u * (x1 - x0), y0 + v * (y1 - y0)
    assert hm.height(x, y) == pytest.approx(0.1 * x - 0.2 * y + 0.3, abs=1e-12)
    gx, gy = hm.gradient(x, y)
    assert (gx, gy) == (pytest.approx(0.1), pytest.approx(-0.2))
    n = hm.normal(x, y)
    assert n == pytest.approx(np.array([-0.1, 0.2, 1.0]) / np.sqrt(1.05))


def test_casadi_interpolants_match_numpy():
    """The linear CasADi interpolant is the bilinear surface; the B-spline is exact on a plane."""
    rng = np.random.default_rng(0)
    hm = HeightMap(rng.uniform(0, 0.05, (15, 12)), 0.01)
    lin, spl = hm.casadi_interpolant("linear"), plane().casadi_interpolant()
    for x, y in rng.uniform(0.0, 0.1, (20, 2)):
        assert float(lin([x, y])) == pytest.approx(float(hm.height(x, y)), abs=1e-12)
    assert float(spl([0.6, 0.1])) == pytest.approx(0.1 * 0.6 - 0.2 * 0.1 + 0.3, abs=1e-9)


def test_outside_is_an_error_not_zero():
    """Queries off the map raise OutOfMapError naming the point and the extent."""
    with pytest.raises(OutOfMapError, match="outside"):
        plane().height(100.0, 0.0)


@pytest.mark.parametrize(
    "heights, res",
    [(np.full((5, 5), np.nan), 0.01), (np.zeros((5, 5)), 0.0), (np.zeros(5), 0.01)],
)
def test_bad_maps_are_rejected(heights, res):
    """NaN heights, non-positive resolution and 1-D arrays are TerrainErrors."""
    with pytest.raises(TerrainError):
        HeightMap(heights, res)


def test_heights_are_read_only():
    """A HeightMap cannot be changed after construction."""
    with pytest.raises(ValueError):
        plane().heights[0, 0] = 1.0
