"""The grid every generated terrain lives on, parameter checks, and the flat start area.

Placement convention shared by all generators: a map of ``length`` [m] along +x and ``width``
[m] along y has ``round(length / resolution) + 1`` by ``round(width / resolution) + 1`` grid
points; by default its origin is ``(-0.5, -width / 2)``, so it covers
``x ∈ [-0.5, length - 0.5]``, ``y ∈ [-width / 2, width / 2]`` and a robot starting at
``(0, 0)`` stands on it, 0.5 m from the back edge.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError

#: Largest grid a generator builds (cells); 5e7 float64 heights are 400 MB.
MAX_CELLS = 50_000_000

#: Default half side [m] of the flat square around (0, 0) on random terrains.
DEFAULT_FLAT_START = 0.35


def check_positive(name: str, value: float) -> float:
    """``value`` as a float, or a :class:`ConfigError` if it is not finite and > 0."""
    number = float(value)
    if not np.isfinite(number) or number <= 0.0:
        raise ConfigError(name, value, "must be a finite number > 0")
    return number


def check_non_negative(name: str, value: float) -> float:
    """``value`` as a float, or a :class:`ConfigError` if it is not finite and ≥ 0."""
    number = float(value)
    if not np.isfinite(number) or number < 0.0:
        raise ConfigError(name, value, "must be a finite number >= 0")
    return number


def check_finite(name: str, value: float) -> float:
    """``value`` as a float, or a :class:`ConfigError` if it is not finite."""
    number = float(value)
    if not np.isfinite(number):
        raise ConfigError(name, value, "must be a finite number")
    return number


def check_count(name: str, value: int, minimum: int = 0) -> int:
    """``value`` as an int ≥ ``minimum``, or a :class:`ConfigError`."""
    if isinstance(value, bool) or int(value) != value or int(value) < minimum:
        raise ConfigError(name, value, f"must be an integer >= {minimum}")
    return int(value)


@dataclass(frozen=True)
class Grid:
    """A regular grid of ``ny × nx`` points, spacing ``resolution`` [m], origin ``(x0, y0)`` [m].

    Attributes:
        nx: Grid points along x.
        ny: Grid points along y.
        resolution: Spacing [m/cell].
        origin: World ``(x, y)`` [m] of point ``(0, 0)``.

    """

    nx: int
    ny: int
    resolution: float
    origin: tuple[float, float]

    @property
    def x(self) -> NDArray[np.float64]:
        """World x [m] of each column, ``[nx]``."""
        return self.origin[0] + self.resolution * np.arange(self.nx, dtype=np.float64)

    @property
    def y(self) -> NDArray[np.float64]:
        """World y [m] of each row, ``[ny]``."""
        return self.origin[1] + self.resolution * np.arange(self.ny, dtype=np.float64)

    def mesh(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(X, Y)`` [m], each ``[ny, nx]``."""
        return np.meshgrid(self.x, self.y)


def make_grid(
    length: float, width: float, resolution: float, origin: Sequence[float] | None
) -> Grid:
    """Build the grid of a ``length × width`` [m] map at ``resolution`` [m/cell].

    Args:
        length: Extent along +x [m].
        width: Extent along y [m].
        resolution: Grid spacing [m/cell].
        origin: World ``(x, y)`` [m] of cell (0, 0); ``None`` for ``(-0.5, -width / 2)``.

    Raises:
        ConfigError: a size is not positive, the map has fewer than 2 × 2 points or more than
            :data:`MAX_CELLS`, or the origin is not a finite pair.

    """
    length = check_positive("length", length)
    width = check_positive("width", width)
    resolution = check_positive("resolution", resolution)
    nx = int(round(length / resolution)) + 1
    ny = int(round(width / resolution)) + 1
    if nx < 2 or ny < 2:
        raise ConfigError(
            "resolution",
            resolution,
            f"gives a {ny} × {nx} grid for a {length} × {width} m map",
            hint="use a finer resolution or a larger map (at least 2 × 2 points)",
        )
    if nx * ny > MAX_CELLS:
        raise ConfigError(
            "resolution",
            resolution,
            f"gives {nx * ny:,} cells for a {length} × {width} m map (limit {MAX_CELLS:,})",
            hint="use a coarser resolution or a smaller map",
        )
    if origin is None:
        origin_xy = (-0.5, -(ny - 1) * resolution / 2.0)
    else:
        values = np.asarray(origin, dtype=float).reshape(-1)
        if values.size != 2 or not np.all(np.isfinite(values)):
            raise ConfigError("origin", origin, "must be a finite (x, y) pair [m]")
        origin_xy = (float(values[0]), float(values[1]))
    return Grid(nx=nx, ny=ny, resolution=resolution, origin=origin_xy)


def smoothstep(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """C¹ ramp from 0 (t ≤ 0) to 1 (t ≥ 1): ``3t² − 2t³``."""
    s = np.clip(t, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def flatten_start(
    X: NDArray[np.float64],
    Y: NDArray[np.float64],
    heights: NDArray[np.float64],
    half_side: float,
    level: float = 0.0,
    blend: float = 0.0,
) -> NDArray[np.float64]:
    """Heights with the square ``|x|, |y| ≤ half_side`` [m] set to ``level`` [m].

    With ``blend`` > 0 [m] the terrain returns to its own heights over a C¹ ramp of that width
    outside the square (for smooth terrain); with ``blend`` = 0 the edge is sharp (for blocks).
    ``half_side`` = 0 leaves the heights unchanged.
    """
    if half_side <= 0.0:
        return heights
    distance = np.maximum(np.abs(X), np.abs(Y)) - half_side
    if blend > 0.0:
        weight = smoothstep(distance / blend)
    else:
        weight = (distance > 0.0).astype(float)
    return level + weight * (heights - level)


def describe(generator: str, params: Mapping[str, object]) -> str:
    """``generator(key=value, ...)``: the name a generated map records."""
    text = ", ".join(f"{key}={_short(value)}" for key, value in params.items())
    return f"{generator}({text})"


def _short(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple | list):
        return "(" + ", ".join(_short(v) for v in value) + ")"
    return repr(value)
