"""Height patches: the ``size × size`` cells around a cell of a height map.

Patch convention: ``patch[r, c] = heights[iy − k + r, ix − k + c]`` with ``k = size // 2``, so
rows run along +y and columns along +x, like the map itself; with ``relative_to_centre`` (the
default, as in the founding report) the centre cell's height is subtracted, so a patch
describes the terrain's shape around a foothold and not its altitude. A patch needs ``k`` cells
on every side: cells closer than that to the map edge have no patch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError, TerrainError
from hexopt.terrain.heightmap import HeightMap


@dataclass(frozen=True)
class PatchSpec:
    """Which patch describes a cell.

    Attributes:
        size: Side of the square patch [cells], odd, ≥ 3 (the report used 11).
        relative_to_centre: Subtract the centre cell's height from the patch.

    """

    size: int = 11
    relative_to_centre: bool = True

    def __post_init__(self) -> None:
        size = self.size
        if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 3:
            raise ConfigError("size", size, "patch size must be an integer >= 3")
        if size % 2 == 0:
            raise ConfigError("size", size, "patch size must be odd", hint="so it has a centre")
        object.__setattr__(self, "size", int(size))
        object.__setattr__(self, "relative_to_centre", bool(self.relative_to_centre))

    @property
    def half(self) -> int:
        """Cells on each side of the centre, ``size // 2``."""
        return self.size // 2


def check_map_fits(heightmap: HeightMap, spec: PatchSpec) -> None:
    """Raise :class:`TerrainError` if the map has no cell with a whole patch around it."""
    ny, nx = heightmap.shape
    if ny < spec.size or nx < spec.size:
        raise TerrainError(
            f"height map of {ny} × {nx} cells is smaller than a {spec.size} × {spec.size} patch",
            hint="use a larger map or a smaller patch size",
        )


def patch_valid_mask(heightmap: HeightMap, spec: PatchSpec | None = None) -> NDArray[np.bool_]:
    """``[ny, nx]`` mask of the cells at least ``size // 2`` cells away from every edge."""
    spec = spec or PatchSpec()
    k = spec.half
    mask = np.zeros(heightmap.shape, dtype=bool)
    mask[k : heightmap.ny - k, k : heightmap.nx - k] = True
    return mask


def extract_patch(heightmap: HeightMap, iy: int, ix: int, spec: PatchSpec | None = None) -> NDArray:
    """Cut the ``[size, size]`` patch [m] around cell ``(iy, ix)`` (see the module doc).

    Raises:
        TerrainError: the cell is closer than ``size // 2`` cells to the edge.

    """
    return extract_patches(heightmap, np.array([[iy, ix]]), spec)[0]


def extract_patches(
    heightmap: HeightMap, cells: ArrayLike, spec: PatchSpec | None = None
) -> NDArray[np.float64]:
    """Cut the ``[N, size, size]`` patches [m] around ``cells`` ``[N, 2]`` of ``(iy, ix)``.

    Raises:
        ConfigError: ``cells`` is not an integer ``[N, 2]`` array.
        TerrainError: the map is smaller than a patch, or a cell is too close to the edge
            (the message names the first such cell).

    """
    spec = spec or PatchSpec()
    check_map_fits(heightmap, spec)
    index = np.asarray(cells)
    if index.ndim != 2 or index.shape[1] != 2 or not np.issubdtype(index.dtype, np.integer):
        raise ConfigError("cells", index.shape, "must be an integer array [N, 2] of (iy, ix)")
    k = spec.half
    iy, ix = index[:, 0], index[:, 1]
    bad = (iy < k) | (iy >= heightmap.ny - k) | (ix < k) | (ix >= heightmap.nx - k)
    if bad.any():
        j = int(np.flatnonzero(bad)[0])
        raise TerrainError(
            f"{int(bad.sum())} cell(s) lack a whole {spec.size} × {spec.size} patch; first "
            f"(iy={int(iy[j])}, ix={int(ix[j])}) on a {heightmap.ny} × {heightmap.nx} map",
            hint=f"keep cells {k} cells away from the edge (see patch_valid_mask)",
        )
    offsets = np.arange(-k, k + 1)
    rows = iy[:, None, None] + offsets[None, :, None]
    cols = ix[:, None, None] + offsets[None, None, :]
    patches = heightmap.heights[rows, cols]
    if spec.relative_to_centre:
        patches = patches - heightmap.heights[iy, ix][:, None, None]
    return patches
