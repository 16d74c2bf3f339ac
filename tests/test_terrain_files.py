import numpy as np
import pytest
from PIL import Image

from hexopt.commands._terrain_options import open_terrain
from hexopt.errors import ConfigError, InputFileError, UnknownTerrainError
from hexopt.io.terrain_file import load_terrain, save_terrain
from hexopt.pipeline.terrain_spec import TerrainSpec
from hexopt.terrain import HeightMap, make_terrain


def test_npz_round_trip(tmp_path):
    """save_terrain then load_terrain gives back heights, resolution, origin and name."""
    hm = make_terrain("rubble", length=1.0, width=0.6, resolution=0.02, seed=2)
    path = save_terrain(hm, tmp_path / "rubble.npz")
    back = load_terrain(path)
    assert np.array_equal(back.heights, hm.heights)
    assert (back.resolution, back.origin, back.name) == (hm.resolution, hm.origin, hm.name)
    assert [p.name for p in tmp_path.iterdir()] == ["rubble.npz"]


def test_npy_needs_resolution_and_is_placed_like_generators(tmp_path):
    """A .npy needs a resolution; by default it is placed so (0, 0) is on the map."""
    heights = np.random.default_rng(0).uniform(0, 0.05, (21, 31))
    np.save(tmp_path / "h.npy", heights)
    with pytest.raises(ConfigError, match="resolution"):
        load_terrain(tmp_path / "h.npy")
    hm = load_terrain(tmp_path / "h.npy", resolution=0.02)
    assert hm.extent == pytest.approx((-0.5, 0.1, -0.2, 0.2))
    hm2 = load_terrain(tmp_path / "h.npy", resolution=0.02, origin=(1.0, 2.0))
    assert hm2.origin == (1.0, 2.0)


def test_grayscale_image_whiter_is_higher_top_row_is_far(tmp_path):
    """Image pixel values map linearly to height_range and the top image row is the largest y."""
    pixels = np.zeros((5, 8), dtype=np.uint8)
    pixels[0, :] = 255  # top row white
    Image.fromarray(pixels, mode="L").save(tmp_path / "m.png")
    hm = load_terrain(tmp_path / "m.png", resolution=0.01, height_range=(0.01, 0.06))
    assert hm.heights[-1] == pytest.approx(0.06) and hm.heights[0] == pytest.approx(0.01)
    assert hm.height(hm.extent[0], hm.extent[3]) == pytest.approx(0.06)


def test_sixteen_bit_and_gray_rgb_images(tmp_path):
    """16-bit gray uses 65535 as white; RGB with equal channels is accepted as gray."""
    Image.fromarray(np.full((4, 4), 65535, dtype=np.uint16)).save(tmp_path / "w16.png")
    assert load_terrain(tmp_path / "w16.png", resolution=0.01, height_range=(0, 0.1)).heights[
        0, 0
    ] == pytest.approx(0.1)
    grey = np.repeat(np.arange(16, dtype=np.uint8).reshape(4, 4)[..., None] * 10, 3, axis=2)
    Image.fromarray(grey, mode="RGB").save(tmp_path / "g.png")
    hm = load_terrain(tmp_path / "g.png", resolution=0.01, height_range=(0, 0.255))
    assert hm.heights[::-1] == pytest.approx(grey[..., 0] / 1000.0)


def test_colour_image_is_rejected(tmp_path):
    """A colour image is an InputFileError saying it is not grayscale."""
    rgb = np.zeros((4, 4, 3), dtype=np.uint8)
    rgb[..., 0] = 200
    Image.fromarray(rgb, mode="RGB").save(tmp_path / "c.png")
    with pytest.raises(InputFileError, match="not grayscale"):
        load_terrain(tmp_path / "c.png", resolution=0.01, height_range=(0, 0.05))


def test_image_needs_height_range(tmp_path):
    """An image without height_range is a ConfigError naming height_range."""
    Image.fromarray(np.zeros((4, 4), dtype=np.uint8)).save(tmp_path / "z.png")
    with pytest.raises(ConfigError, match="height_range"):
        load_terrain(tmp_path / "z.png", resolution=0.01)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_heights_in_a_file(tmp_path, bad):
    """NaN or infinite heights in a file give an InputFileError naming the file and the cell."""
    heights = np.zeros((6, 6))
    heights[2, 3] = bad
    np.save(tmp_path / "bad.npy", heights)
    with pytest.raises(InputFileError, match=r"bad.npy.*NaN or infinite.*iy=2, ix=3"):
        load_terrain(tmp_path / "bad.npy", resolution=0.01)


def test_missing_wrong_kind_and_conflicts(tmp_path):
    """Missing files, unknown suffixes, missing arrays and conflicting options are clear errors."""
    with pytest.raises(InputFileError, match="not found"):
        load_terrain(tmp_path / "none.npz")
    (tmp_path / "m.txt").write_text("1 2 3")
    with pytest.raises(InputFileError, match="unknown terrain file kind"):
        load_terrain(tmp_path / "m.txt")
    np.savez(tmp_path / "partial.npz", heights=np.zeros((3, 3)))
    with pytest.raises(InputFileError, match="resolution"):
        load_terrain(tmp_path / "partial.npz")
    save_terrain(HeightMap(np.zeros((3, 3)), 0.01), tmp_path / "ok.npz")
    with pytest.raises(InputFileError, match="resolution 0.01"):
        load_terrain(tmp_path / "ok.npz", resolution=0.02)


def test_save_needs_npz_and_writes_nothing_else(tmp_path):
    """Saving to a non-.npz path is an error and leaves no file."""
    with pytest.raises(ConfigError):
        save_terrain(make_terrain("flat", length=0.5, width=0.5), tmp_path / "m.npy")
    assert list(tmp_path.iterdir()) == []


def test_spec_file_form_is_relative_to_base_dir(tmp_path):
    """A file spec resolves its path from base_dir and passes resolution/height_range on."""
    (tmp_path / "maps").mkdir()
    Image.fromarray(np.full((4, 6), 255, dtype=np.uint8)).save(tmp_path / "maps" / "x.png")
    spec = {"file": "maps/x.png", "resolution": 0.01, "height_range": [0, 0.1]}
    hm = TerrainSpec(spec, base_dir=tmp_path).build()
    assert hm.shape == (4, 6) and hm.heights.max() == pytest.approx(0.1)


def test_open_terrain_by_name_or_file(tmp_path):
    """open_terrain accepts a generator name or a file, and names both in its error."""
    assert open_terrain("flat", length=1.0).nx == 101
    path = save_terrain(make_terrain("flat", length=0.5, width=0.5), tmp_path / "f.npz")
    assert open_terrain(path).shape == (51, 51)
    with pytest.raises(UnknownTerrainError, match="nowhere"):
        open_terrain("nowhere")
