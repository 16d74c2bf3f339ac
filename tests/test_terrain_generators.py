import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexopt.errors import ConfigError, UnknownTerrainError
from hexopt.pipeline.terrain_spec import TerrainSpec
from hexopt.terrain import HeightMap, make_terrain, terrain_names
from hexopt.terrain.dem import rescale_dem
from hexopt.terrain.fractal import diamond_square

GENERATED = ["flat", "slope", "steps", "stairs", "stepping_stones", "gap", "rubble", "fractal"]
RANDOM = ["steps", "stepping_stones", "rubble", "fractal"]


def test_every_name_is_listed():
    """terrain_names lists the eight generators and the two real DEMs."""
    assert terrain_names() == [*GENERATED[:3], "stairs", "stepping_stones", "gap", "rubble"] + [
        "fractal",
        "jacksboro",
        "topobathy",
    ]


@pytest.mark.parametrize("name", GENERATED)
def test_placement_and_flat_start(name):
    """Default maps span x ∈ [-0.5, length-0.5], y centred on 0, level at z=0 near (0, 0)."""
    hm = make_terrain(name, length=2.0, width=1.0, resolution=0.02)
    assert isinstance(hm, HeightMap)
    assert hm.extent == pytest.approx((-0.5, 1.5, -0.5, 0.5))
    assert hm.shape == (51, 101)
    x, y = np.meshgrid(np.linspace(-0.2, 0.2, 9), np.linspace(-0.2, 0.2, 9))
    assert np.abs(hm.height(x, y)).max() < 1e-12
    assert hm.name.startswith(name + "(") and "resolution=0.02" in hm.name


@pytest.mark.parametrize("name", RANDOM)
def test_random_terrains_are_reproducible_and_seeded(name):
    """The same seed gives the same map; another seed gives another map."""
    a, b = make_terrain(name, seed=3), make_terrain(name, seed=3)
    c = make_terrain(name, seed=4)
    assert np.array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)
    assert "seed=3" in a.name


@given(angle=st.floats(-1.0, 1.0), start_x=st.floats(0.0, 1.0))
def test_slope_has_the_asked_gradient(angle, start_x):
    """Past start_x the slope's gradient along x is tan(angle) and zero along y."""
    hm = make_terrain("slope", angle=angle, start_x=start_x, length=2.0, resolution=0.02)
    gx, gy = hm.gradient(start_x + 0.3, 0.1)
    assert gx == pytest.approx(np.tan(angle), abs=1e-9)
    assert gy == pytest.approx(0.0, abs=1e-12)
    assert hm.height(start_x - 0.05, 0.0) == pytest.approx(0.0, abs=1e-12)


@given(
    riser=st.floats(-0.1, 0.1).filter(lambda r: abs(r) > 1e-3),
    tread=st.floats(0.1, 0.4),
    n_steps=st.integers(1, 6),
)
def test_stairs_levels(riser, tread, n_steps):
    """Mid-tread of step k is at height k·riser; the top stays at n_steps·riser."""
    hm = make_terrain("stairs", riser=riser, tread=tread, n_steps=n_steps, start_x=0.5, length=4)
    for k in range(1, n_steps + 1):
        x = 0.5 + (k - 0.5) * tread
        assert hm.height(x, 0.0) == pytest.approx(k * riser, abs=1e-9)
    assert hm.heights[:, -1] == pytest.approx(n_steps * riser)


def test_gap_is_where_asked():
    """The gap is depth deep exactly between start_x and start_x + gap_width."""
    hm = make_terrain("gap", start_x=0.6, gap_width=0.2, depth=0.3, resolution=0.01)
    x = hm.x_coords
    in_gap = (x >= 0.6) & (x < 0.8 - 1e-9)
    assert np.all(hm.heights[:, in_gap] == -0.3)
    assert np.all(hm.heights[:, ~in_gap] == 0.0)


def test_stepping_stones_tops_and_gaps():
    """Stepping stones are at z=0 and gaps at -depth; both cover a fair share of the area."""
    hm = make_terrain("stepping_stones", stone_size=0.1, spacing=0.15, depth=0.2)
    values = np.unique(hm.heights)
    assert set(values.tolist()) == {-0.2, 0.0}
    share = np.mean(hm.heights[:, hm.x_coords > 0.5] == 0.0)
    assert 0.3 < share < (0.1 / 0.15) ** 2 + 0.1


def test_rubble_and_fractal_heights_in_range():
    """Rocks stay within rock_height; fractal peak-to-peak is at most the amplitude."""
    rubble = make_terrain("rubble", rock_height=0.05, n_rocks=30)
    assert 0.02 < rubble.heights.max() <= 0.05 + 1e-12 and rubble.heights.min() == 0.0
    fractal = make_terrain("fractal", amplitude=0.08)
    assert np.ptp(fractal.heights) <= 0.08 + 1e-12
    assert np.ptp(fractal.heights) > 0.04


def test_fractal_roughness_adds_high_frequencies():
    """A rougher fractal has a larger mean cell-to-cell slope at the same amplitude."""
    smooth = make_terrain("fractal", roughness=0.3, flat_start=0.0).heights
    rough = make_terrain("fractal", roughness=0.8, flat_start=0.0).heights
    assert np.abs(np.diff(rough, axis=1)).mean() > 2 * np.abs(np.diff(smooth, axis=1)).mean()


@given(st.integers(2, 70), st.integers(2, 70), st.integers(1, 64))
def test_diamond_square_fills_any_grid(ny, nx, coarse):
    """Diamond-square returns finite values on any grid size and coarse lattice."""
    h = diamond_square(ny, nx, coarse, 0.6, np.random.default_rng(0))
    assert h.shape == (ny, nx) and np.all(np.isfinite(h))


@pytest.mark.parametrize("name", ["jacksboro", "topobathy"])
def test_real_dems_rescaled_like_the_report(name):
    """The matplotlib DEMs become 100 × 100 maps, heights spanning [0, 0.05] m, not constant."""
    hm = make_terrain(name)
    assert hm.shape == (100, 100) and hm.resolution == 0.01
    assert hm.heights.min() == pytest.approx(0.0) and hm.heights.max() == pytest.approx(0.05)
    assert np.std(hm.heights) > 0.003
    assert hm.contains(0.0, 0.0)


def test_dem_flat_start_levels_the_centre():
    """flat_start on a DEM makes the start square level."""
    hm = make_terrain("jacksboro", flat_start=0.1)
    square = hm.height(*np.meshgrid(np.linspace(-0.09, 0.09, 5), np.linspace(-0.09, 0.09, 5)))
    assert np.ptp(square) < 1e-12


def test_rescale_dem_is_affine_and_keeps_corners():
    """Rescaling a plane ramp keeps it a ramp from 0 to max_height."""
    ramp = np.add.outer(np.arange(30.0), np.zeros(40))
    out = rescale_dem(ramp, 10, 0.05)
    assert out[:, 0] == pytest.approx(np.linspace(0, 0.05, 10))


def test_unknown_name_and_parameter():
    """An unknown terrain or parameter is an error naming what is accepted."""
    with pytest.raises(UnknownTerrainError, match="unknown terrain 'lava'") as info:
        make_terrain("lava")
    assert "stairs" in info.value.hint
    with pytest.raises(ConfigError, match="rise") as info:
        make_terrain("stairs", rise=0.1)
    assert "riser" in info.value.hint


@pytest.mark.parametrize(
    "name, params",
    [
        ("stairs", {"tread": 0.0}),
        ("slope", {"angle": 2.0}),
        ("flat", {"resolution": -0.01}),
        ("flat", {"length": float("nan")}),
        ("flat", {"resolution": 1e-5}),
        ("stepping_stones", {"stone_size": 0.3, "spacing": 0.2}),
        ("fractal", {"roughness": 1.5}),
        ("rubble", {"seed": -1}),
        ("rubble", {"n_rocks": 500, "flat_start": 10.0}),
        ("gap", {"origin": (0.0,)}),
    ],
)
def test_bad_parameters_are_config_errors(name, params):
    """Out-of-range parameters raise ConfigError naming the parameter."""
    with pytest.raises(ConfigError) as info:
        make_terrain(name, **params)
    assert info.value.field in params or info.value.field == "resolution"


def test_spec_generator_form():
    """A generator spec equals make_terrain with the same parameters."""
    spec = {"generator": "stairs", "riser": 0.05, "n_steps": 3}
    assert np.array_equal(
        TerrainSpec(spec).build().heights, make_terrain("stairs", riser=0.05, n_steps=3).heights
    )


@pytest.mark.parametrize(
    "spec, match",
    [
        ({"generator": "stairs", "risers": 0.05}, "terrain.risers"),
        ({"file": "x.npz", "scale": 2}, "terrain.scale"),
        ({"riser": 0.05}, "exactly one"),
        ({"generator": "flat", "file": "x.npz"}, "exactly one"),
    ],
)
def test_spec_errors_name_the_key(spec, match):
    """Unknown keys and ambiguous specs are ConfigErrors naming the key and accepted ones."""
    with pytest.raises(ConfigError, match=match) as info:
        TerrainSpec(spec).build()
    assert "accepted" in info.value.hint or "generators" in info.value.hint
