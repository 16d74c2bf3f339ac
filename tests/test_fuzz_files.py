"""Fuzzing terrain and trajectory files: whatever the arrays, a HexoptError or a result, never
another exception (which the CLI would show as a traceback)."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from hexopt.errors import HexoptError
from hexopt.io.terrain_file import load_terrain
from hexopt.io.trajectory_file import write_trajectory
from hexopt.robot import load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.static import standing_trajectory
from hexopt.verify import verify_trajectory

SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, -1e300, np.inf, -np.inf, np.nan]
TEXT = st.text(st.characters(exclude_characters="\x00"), max_size=3)
DTYPES = [np.float64, np.float32, np.int64, np.uint8, np.bool_, np.complex128]


def _values(dtype):
    if dtype == np.bool_:
        return st.booleans()
    if np.issubdtype(dtype, np.integer):
        info = np.iinfo(dtype)
        return st.integers(int(info.min), int(info.max))
    if dtype == np.complex128:
        return st.complex_numbers(allow_nan=True, allow_infinity=True)
    return st.floats(allow_nan=True, allow_infinity=True, width=32 if dtype == np.float32 else 64)


@st.composite
def arrays(draw, max_dims=3, max_side=6):
    """Arrays of any small shape and dtype, salted with NaN, inf and extreme values."""
    kind = draw(st.sampled_from(["number", "text"]))
    shape = draw(hnp.array_shapes(min_dims=0, max_dims=max_dims, min_side=0, max_side=max_side))
    if kind == "text":
        return draw(hnp.arrays(np.dtype("<U3"), shape, elements=TEXT))
    dtype = draw(st.sampled_from(DTYPES))
    out = draw(hnp.arrays(dtype, shape, elements=_values(dtype)))
    if out.size and np.issubdtype(dtype, np.floating) and draw(st.booleans()):
        with np.errstate(over="ignore"):  # 1e300 as float32 is inf, as intended
            out.flat[draw(st.integers(0, out.size - 1))] = draw(st.sampled_from(SPECIAL))
    return out


def _no_traceback(call):
    try:
        call()
    except HexoptError as error:
        assert error.message  # one clear line
    # any other exception fails the test (and hypothesis shows the falsifying file)


@settings(max_examples=60)
@given(heights=arrays(), resolution=arrays(max_dims=1, max_side=3), origin=arrays(max_dims=1))
def test_terrain_npz_fuzz(heights, resolution, origin):
    """Random heights/resolution/origin arrays in a terrain .npz: a HeightMap or a HexoptError."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "map.npz"
        np.savez(path, heights=heights, resolution=resolution, origin=origin)
        _no_traceback(lambda: load_terrain(path))


@settings(max_examples=40)
@given(heights=arrays(), resolution=st.floats(allow_nan=True, allow_infinity=True))
def test_terrain_npy_fuzz(heights, resolution):
    """Random arrays as a terrain .npy, with any resolution: a HeightMap or a HexoptError."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "map.npy"
        np.save(path, heights)
        _no_traceback(lambda: load_terrain(path, resolution=resolution))


@settings(max_examples=40)
@given(data=st.data())
def test_damaged_terrain_bytes_fuzz(data):
    """A valid terrain file cut or overwritten at random places: loaded or a HexoptError."""
    terrain = make_terrain("flat", length=0.3, width=0.3)
    with tempfile.TemporaryDirectory() as folder:
        good = Path(folder) / "good.npz"
        np.savez(good, heights=terrain.heights, resolution=terrain.resolution, origin=(0, 0))
        raw = bytearray(good.read_bytes())
        cut = data.draw(st.integers(0, len(raw)))
        raw = raw[:cut]
        for _ in range(data.draw(st.integers(0, 3))):
            if raw:
                raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
        path = Path(folder) / "map.npz"
        path.write_bytes(bytes(raw))
        _no_traceback(lambda: load_terrain(path))


@pytest.fixture(scope="module")
def standing_arrays():
    robot = load_robot("snake_monster")
    trajectory = standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))
    with tempfile.TemporaryDirectory() as folder:
        path = write_trajectory(Path(folder) / "t.npz", trajectory)
        with np.load(path) as data:
            return robot, {key: data[key] for key in data.files}


KEYS = ["t", "q", "v", "a", "tau", "forces", "contact", "feet", "com", "footholds",
        "dense_q", "dense_forces", "dense_contact", "joint_names", "foot_names", "mu",
        "terrain_heights", "terrain_resolution", "terrain_origin", "settings"]  # fmt: skip


@settings(max_examples=40)
@given(key=st.sampled_from(KEYS), value=arrays(max_dims=3, max_side=4))
def test_trajectory_array_replaced_fuzz(standing_arrays, key, value):
    """One array of a valid trajectory file replaced by a random one: ``hexopt verify`` gives a
    report or a HexoptError."""
    robot, arrays_ = standing_arrays
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "t.npz"
        np.savez(path, **(arrays_ | {key: value}))
        _no_traceback(lambda: verify_trajectory(path, robot=robot, dense_per_interval=2))


@settings(max_examples=40)
@given(
    key=st.sampled_from(KEYS[:10]),
    scale=st.sampled_from([1e-300, 1e-8, 1e8, 1e300, -1e300]),
    index=st.integers(0, 10_000),
)
def test_trajectory_extreme_values_fuzz(standing_arrays, key, scale, index):
    """One entry of a valid trajectory scaled to an extreme (finite) value: report or error."""
    robot, arrays_ = standing_arrays
    value = np.array(arrays_[key], dtype=float if key != "contact" else bool)
    if key != "contact":
        flat = value.reshape(-1)
        flat[index % flat.size] = scale * (1.0 + abs(flat[index % flat.size]))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "t.npz"
        np.savez(path, **(arrays_ | {key: value}))
        _no_traceback(lambda: verify_trajectory(path, robot=robot, dense_per_interval=2))
