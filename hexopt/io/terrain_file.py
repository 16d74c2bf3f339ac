"""Terrain files: ``.npz`` (heights, resolution, origin), ``.npy`` and grayscale images.

- ``.npz``: arrays ``heights [ny, nx]`` [m], ``resolution`` [m/cell], ``origin [2]`` [m], and
  optionally ``name``; what :func:`save_terrain` writes.
- ``.npy``: the ``[ny, nx]`` heights [m] alone; pass ``resolution``.
- image (``.png``, ``.tif``, ``.bmp``, ``.jpg``…): a grayscale top view, whiter is higher. Pass
  ``height_range=(low, high)`` [m]: black (0) maps to ``low``, full white (255, or 65535 for
  16-bit images) to ``high``, linearly. The image's top row is the far side (+y), as when you
  look at the map from above with x to the right, so rows are flipped to make ``iy`` grow with
  y. RGB images are accepted only when R = G = B everywhere; an alpha channel must be opaque.

Without ``origin`` a loaded ``.npy``/image is placed like a generated map: its cell (0, 0) at
``(-0.5, -width / 2)``, so a robot at (0, 0) stands on it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError, HexoptError, InputFileError, TerrainError
from hexopt.io.arrays import read_npy, read_npz
from hexopt.io.atomic import write_npz_atomic
from hexopt.terrain.heightmap import HeightMap

_NPZ_HINT = "a terrain .npz holds heights [ny, nx] [m], resolution [m/cell] and origin [2] [m]"
IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".bmp", ".jpg", ".jpeg", ".pgm", ".gif")


def save_terrain(heightmap: HeightMap, path: str | Path) -> Path:
    """Write ``heightmap`` to a ``.npz`` file atomically; returns the path.

    Raises:
        ConfigError: ``path`` does not end in ``.npz``.
        OutputError: the folder does not exist or is not writable.

    """
    target = Path(path)
    if target.suffix.lower() != ".npz":
        raise ConfigError("path", str(path), "a terrain is saved as .npz", hint="use FILE.npz")
    return write_npz_atomic(
        target,
        heights=heightmap.heights,
        resolution=np.float64(heightmap.resolution),
        origin=np.asarray(heightmap.origin, dtype=np.float64),
        name=np.str_(heightmap.name),
    )


def load_terrain(
    path: str | Path,
    resolution: float | None = None,
    height_range: Sequence[float] | None = None,
    origin: Sequence[float] | None = None,
) -> HeightMap:
    """Read a height map from ``.npz``, ``.npy`` or a grayscale image (see the module doc).

    Args:
        path: The file.
        resolution: [m/cell]; required for ``.npy`` and images; for ``.npz`` it must agree with
            the file's value if given.
        height_range: ``(low, high)`` [m] for images (black → low, white → high).
        origin: World ``(x, y)`` [m] of cell (0, 0); for ``.npz`` it must agree if given.

    Raises:
        InputFileError: the file is missing, unreadable, of an unknown kind, lacks an array,
            disagrees with ``resolution``/``origin``, or is an image that is not grayscale.
        ConfigError: a required ``resolution``/``height_range`` is missing or invalid.
        TerrainError: the heights are not a finite 2-D array.

    """
    file = Path(path)
    if not file.is_file():
        raise InputFileError(file, "terrain file not found", hint="check the path")
    suffix = file.suffix.lower()
    try:
        if suffix == ".npz":
            return _load_npz(file, resolution, origin)
        if suffix == ".npy":
            heights = read_npy(file, "terrain")
            return _placed(file, heights, _required_resolution(file, resolution), origin)
        if suffix in IMAGE_SUFFIXES:
            heights = _image_heights(file, height_range)
            return _placed(file, heights, _required_resolution(file, resolution), origin)
    except TerrainError as error:
        raise InputFileError(file, error.message, hint=error.hint) from error
    except HexoptError:
        raise
    except (OSError, ValueError, EOFError) as exc:
        raise InputFileError(file, f"cannot read terrain file: {exc}") from exc
    raise InputFileError(
        file, f"unknown terrain file kind {suffix!r}", hint="use .npz, .npy or a grayscale .png"
    )


def _load_npz(file: Path, resolution: float | None, origin: Sequence[float] | None) -> HeightMap:
    data = read_npz(file, "terrain")
    missing = [key for key in ("heights", "resolution") if key not in data]
    if missing:
        raise InputFileError(
            file,
            f"lacks array(s) {', '.join(missing)}",
            hint="a terrain .npz holds heights [ny, nx], resolution and origin [2]",
        )
    heights = data["heights"]
    file_resolution = _scalar(file, data["resolution"], "resolution")
    file_origin = _pair(file, data["origin"]) if "origin" in data else None
    name = str(data["name"]) if "name" in data and data["name"].ndim == 0 else ""
    if resolution is not None and not np.isclose(float(resolution), file_resolution):
        raise InputFileError(
            file,
            f"has resolution {file_resolution} m/cell, not the {resolution} asked",
            hint="drop the resolution option or resample the map",
        )
    if file_origin is None:
        return _placed(file, heights, file_resolution, origin)
    if origin is not None and not np.allclose(np.asarray(origin, float), file_origin):
        raise InputFileError(
            file, f"has origin {file_origin}, not {tuple(origin)}", hint="drop the origin option"
        )
    if not np.isfinite(file_resolution) or file_resolution <= 0.0:
        raise InputFileError(
            file, f"resolution {file_resolution} is not a positive number of m/cell", hint=_NPZ_HINT
        )
    return HeightMap(heights, file_resolution, file_origin, name or f"file({file.name})")


def _scalar(file: Path, value: NDArray, name: str) -> float:
    if value.shape not in ((), (1,)) or value.dtype.kind not in "iuf":
        raise InputFileError(
            file, f"{name} must be one number, got {value.dtype} {value.shape}", hint=_NPZ_HINT
        )
    return float(value.reshape(()))


def _pair(file: Path, values: object) -> tuple[float, float]:
    array = np.asarray(values)
    if array.size != 2 or array.dtype.kind not in "iuf":
        raise InputFileError(
            file, f"origin must be two numbers (x, y) [m], got {array.dtype} {array.shape}",
            hint=_NPZ_HINT,
        )  # fmt: skip
    x, y = array.astype(float).reshape(2)
    return float(x), float(y)


def _required_resolution(file: Path, resolution: float | None) -> float:
    if resolution is None:
        raise ConfigError(
            "resolution", None, f"is needed to load {file.name}", hint="give it in m/cell"
        )
    value = float(resolution)
    if not np.isfinite(value) or value <= 0.0:
        raise ConfigError("resolution", resolution, "must be a positive number of m/cell")
    return value


def _placed(
    file: Path, heights: NDArray, resolution: float, origin: Sequence[float] | None
) -> HeightMap:
    array = np.asarray(heights)
    if array.ndim != 2 or array.dtype.kind not in "iuf":
        raise TerrainError(
            f"heights must be a 2-D array of real numbers [m], got {array.dtype} {array.shape}",
            hint="save a [ny, nx] float array of heights in metres",
        )
    placed = (
        (-0.5, -(array.shape[0] - 1) * resolution / 2.0) if origin is None else _pair(file, origin)
    )
    return HeightMap(array, resolution, placed, f"file({file.name})")


def _image_heights(file: Path, height_range: Sequence[float] | None) -> NDArray[np.float64]:
    from PIL import Image

    if height_range is None:
        raise ConfigError(
            "height_range", None, f"is needed to load image {file.name}", hint="e.g. [0, 0.05] m"
        )
    low, high = (float(v) for v in height_range)
    if not (np.isfinite(low) and np.isfinite(high) and high > low):
        raise ConfigError(
            "height_range", height_range, "must be finite (low, high) with high > low"
        )
    with Image.open(file) as image:
        mode = image.mode
        pixels = np.asarray(image)
    scale: float | None
    full_scale = {"1": 1.0, "L": 255.0, "LA": 255.0, "P": None, "RGB": 255.0, "RGBA": 255.0}
    if mode.startswith("I;16") or mode == "I":
        scale = 65535.0
    elif mode == "F":
        raise InputFileError(
            file, "floating-point images have no white level", hint="save heights as .npy instead"
        )
    else:
        scale = full_scale.get(mode)
    if scale is None:
        raise InputFileError(
            file, f"image mode {mode!r} is not grayscale", hint="save the map as 8- or 16-bit gray"
        )
    if pixels.ndim == 3:
        colour, alpha = pixels, None
        if mode in ("LA", "RGBA"):
            colour, alpha = pixels[..., :-1], pixels[..., -1]
        if alpha is not None and np.any(alpha < 255):
            raise InputFileError(file, "image has transparent pixels", hint="save it without alpha")
        if np.any(colour != colour[..., :1]):
            raise InputFileError(
                file,
                f"image is colour ({mode}), not grayscale",
                hint="convert it to grayscale (whiter = higher) first",
            )
        pixels = colour[..., 0]
    values = pixels.astype(np.float64) / scale
    return (low + (high - low) * values)[::-1]
