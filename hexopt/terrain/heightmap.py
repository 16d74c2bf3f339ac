"""The height map: terrain heights on a regular grid.

Convention: ``heights[iy, ix]`` [m] is the terrain height at the grid point
``(x, y) = (origin[0] + ix * resolution, origin[1] + iy * resolution)``; between grid points the
surface is bilinear. z is up. A query outside ``[x_min, x_max] × [y_min, y_max]`` raises
:class:`~hexopt.errors.OutOfMapError`: there is no silent zero outside the map.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import OutOfMapError, TerrainError


@dataclass(frozen=True, eq=False)
class HeightMap:
    """Terrain heights on a regular grid.

    Attributes:
        heights: ``[ny, nx]`` heights [m], finite; stored read-only as float64.
        resolution: Grid spacing [m/cell], > 0.
        origin: World ``(x, y)`` [m] of grid point ``(iy, ix) = (0, 0)``.
        name: Where the map came from (generator and parameters, or file), for reports.

    """

    heights: NDArray[np.float64]
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = ""
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        heights = np.array(self.heights, dtype=np.float64)
        if heights.ndim != 2:
            raise TerrainError(
                f"height map must be 2-D [ny, nx], got shape {heights.shape}",
                hint="pass a 2-D array of heights in metres",
            )
        if min(heights.shape) < 2:
            raise TerrainError(f"height map {heights.shape} is too small: need at least 2 × 2")
        bad = ~np.isfinite(heights)
        if bad.any():
            iy, ix = np.argwhere(bad)[0]
            raise TerrainError(
                f"height map has {int(bad.sum())} NaN or infinite heights "
                f"(first at cell iy={iy}, ix={ix})",
                hint="fill the holes (e.g. by interpolation) before using the map",
            )
        resolution = float(self.resolution)
        if not np.isfinite(resolution) or resolution <= 0.0:
            raise TerrainError(f"resolution must be a positive number of m/cell, got {resolution}")
        origin = tuple(float(v) for v in np.asarray(self.origin, dtype=float).reshape(-1))
        if len(origin) != 2 or not all(np.isfinite(origin)):
            raise TerrainError(f"origin must be a finite (x, y) pair [m], got {self.origin!r}")
        heights.setflags(write=False)
        object.__setattr__(self, "heights", heights)
        object.__setattr__(self, "resolution", resolution)
        object.__setattr__(self, "origin", origin)

    # --- geometry of the grid ----------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``: number of grid points along y and x."""
        return self.heights.shape  # type: ignore[return-value]

    @property
    def nx(self) -> int:
        """Number of grid points along x."""
        return self.heights.shape[1]

    @property
    def ny(self) -> int:
        """Number of grid points along y."""
        return self.heights.shape[0]

    @property
    def x_coords(self) -> NDArray[np.float64]:
        """World x [m] of each grid column."""
        return self.origin[0] + self.resolution * np.arange(self.nx, dtype=np.float64)

    @property
    def y_coords(self) -> NDArray[np.float64]:
        """World y [m] of each grid row."""
        return self.origin[1] + self.resolution * np.arange(self.ny, dtype=np.float64)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` [m] of the map."""
        x0, y0 = self.origin
        return (x0, x0 + (self.nx - 1) * self.resolution, y0, y0 + (self.ny - 1) * self.resolution)

    def contains(self, x: ArrayLike, y: ArrayLike, margin: float = 0.0) -> NDArray[np.bool_]:
        """Whether each ``(x, y)`` [m] lies on the map, at least ``margin`` [m] inside its edge."""
        x0, x1, y0, y1 = self.extent
        xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return (xa >= x0 + margin) & (xa <= x1 - margin) & (ya >= y0 + margin) & (ya <= y1 - margin)

    def cell_of(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Nearest grid point ``(iy, ix)`` of each ``(x, y)`` [m].

        Raises:
            OutOfMapError: a point is outside the map.

        """
        self._check_inside(x, y)
        ix = np.rint((np.asarray(x, dtype=float) - self.origin[0]) / self.resolution)
        iy = np.rint((np.asarray(y, dtype=float) - self.origin[1]) / self.resolution)
        return iy.astype(np.int64), ix.astype(np.int64)

    def position_of(self, iy: ArrayLike, ix: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """World ``(x, y)`` [m] of grid points ``(iy, ix)``."""
        return (
            self.origin[0] + self.resolution * np.asarray(ix, dtype=float),
            self.origin[1] + self.resolution * np.asarray(iy, dtype=float),
        )

    # --- the bilinear surface ----------------------------------------------------------------

    def height(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Bilinear height [m] at world ``(x, y)`` [m] (scalars or arrays of one shape).

        Raises:
            OutOfMapError: a point is outside the map.

        """
        (ix, iy, fx, fy), h = self._bilinear_cell(x, y)
        return (
            h[iy, ix] * (1 - fx) * (1 - fy)
            + h[iy, ix + 1] * fx * (1 - fy)
            + h[iy + 1, ix] * (1 - fx) * fy
            + h[iy + 1, ix + 1] * fx * fy
        )

    def gradient(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """Gradient ``(dh/dx, dh/dy)`` [m/m] of the bilinear surface at ``(x, y)`` [m]."""
        (ix, iy, fx, fy), h = self._bilinear_cell(x, y)
        r = self.resolution
        dhdx = (
            (h[iy, ix + 1] - h[iy, ix]) * (1 - fy) + (h[iy + 1, ix + 1] - h[iy + 1, ix]) * fy
        ) / r
        dhdy = (
            (h[iy + 1, ix] - h[iy, ix]) * (1 - fx) + (h[iy + 1, ix + 1] - h[iy, ix + 1]) * fx
        ) / r
        return dhdx, dhdy

    def normal(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Return the unit upward surface normal ``[..., 3]`` at ``(x, y)`` [m]."""
        dhdx, dhdy = self.gradient(x, y)
        n = np.stack([-dhdx, -dhdy, np.ones_like(dhdx)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def _check_inside(self, x: ArrayLike, y: ArrayLike) -> None:
        inside = self.contains(x, y)
        if not np.all(inside):
            xa, ya = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
            k = np.flatnonzero(~np.broadcast_to(inside, xa.shape))[0]
            raise OutOfMapError(float(xa.flat[k]), float(ya.flat[k]), self.extent)

    def _bilinear_cell(self, x: ArrayLike, y: ArrayLike) -> tuple[tuple[Any, ...], Any]:
        self._check_inside(x, y)
        u = (np.asarray(x, dtype=float) - self.origin[0]) / self.resolution
        v = (np.asarray(y, dtype=float) - self.origin[1]) / self.resolution
        ix = np.clip(np.floor(u).astype(np.int64), 0, self.nx - 2)
        iy = np.clip(np.floor(v).astype(np.int64), 0, self.ny - 2)
        return (ix, iy, u - ix, v - iy), self.heights

    # --- CasADi ------------------------------------------------------------------------------

    def casadi_interpolant(self, method: str = "bspline") -> Any:
        """Build a CasADi function ``h(x, y)`` [m] of the heights, for NLP constraints.

        ``method`` is ``"bspline"`` (C², smooth derivatives; the default for optimisation) or
        ``"linear"`` (the bilinear surface of :meth:`height`). The function is cached per method.
        Outside the map CasADi extrapolates; callers keep their points on the map.
        """
        if method not in ("bspline", "linear"):
            raise TerrainError(f"unknown interpolation method {method!r}", hint="bspline or linear")
        key = f"casadi_{method}"
        if key not in self._cache:
            import casadi

            # CasADi wants values with the first grid axis (x) varying fastest: C-order of [y, x].
            self._cache[key] = casadi.interpolant(
                f"terrain_height_{method}",
                method,
                [self.x_coords, self.y_coords],
                self.heights.ravel(order="C"),
            )
        return self._cache[key]

    def with_heights(self, heights: ArrayLike, name: str | None = None) -> HeightMap:
        """Return a map on the same grid with other heights."""
        array = np.asarray(heights, dtype=np.float64)
        return HeightMap(array, self.resolution, self.origin, self.name if name is None else name)
