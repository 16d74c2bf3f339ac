"""A :class:`~hexopt.terrain.HeightMap` as a MuJoCo height field, and whether it can be one.

MuJoCo's height field has one elevation sample per map node, on the same extent and resolution
(``nrow = ny`` rows along y from ``y_min``, ``ncol = nx`` columns along x from ``x_min``), stored
as float32 fractions of the height range. Between nodes MuJoCo triangulates each cell while
hexopt plans on the bilinear surface: the two agree at the nodes and differ inside a cell by
at most half the cell's twist ``|h00 + h11 − h10 − h01| / 2`` (at its centre). Where that is
more than ``SimOptions.max_twist`` near a foothold, the field samples the bilinear surface on a
grid refined by an integer factor k (still every map node, same extent): a refined cell twists
k² times less.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import TerrainError
from hexopt.sim.options import SimOptions
from hexopt.terrain.heightmap import HeightMap

MIN_RANGE = 1e-6  # [m] elevation range of a flat map (MuJoCo needs a positive size[2])


@dataclass(frozen=True)
class HeightFieldData:
    """What MuJoCo needs for a height field geom.

    Attributes:
        nrow: Samples along y.
        ncol: Samples along x.
        size: MuJoCo ``size``: ``(x half-extent, y half-extent, elevation range, base)`` [m].
        position: World position of the geom: centre of the map in x, y; lowest height in z [m].
        elevation: ``[nrow * ncol]`` fractions of the range in [0, 1], row-major, row 0 at y_min.

    """

    nrow: int
    ncol: int
    size: tuple[float, float, float, float]
    position: tuple[float, float, float]
    elevation: NDArray[np.float32]


def bilinear_twist(terrain: HeightMap) -> NDArray[np.float64]:
    """``[ny-1, nx-1]`` largest bilinear-vs-triangulated height difference in each cell [m]."""
    h = terrain.heights
    return 0.5 * np.abs(h[:-1, :-1] + h[1:, 1:] - h[:-1, 1:] - h[1:, :-1])


def check_representable(
    terrain: HeightMap, options: SimOptions, near: NDArray[np.float64] | None = None
) -> int:
    """Refuse a map MuJoCo's height field cannot represent faithfully where it matters.

    Returns:
        The grid refinement factor the height field needs: the smallest integer k in
        ``[1, options.max_refinement]`` with ``worst twist / (2 k²) <= options.max_twist``.

    Args:
        terrain: The height map.
        options: ``max_twist``, ``twist_radius`` and ``height_precision``.
        near: ``[M, 2]`` points (the footholds) [m]: only cells whose centre is within
            ``options.twist_radius`` of one are checked for twist; None → every cell.

    Raises:
        TerrainError: a cell's bilinear and triangulated surfaces differ by more than
            ``options.max_twist``, or the height range is too large for float32 samples to keep
            ``options.height_precision``.

    """
    twist = bilinear_twist(terrain)
    if near is not None:
        mask = _near_mask(terrain, np.asarray(near, dtype=float), options.twist_radius)
        twist = np.where(mask, twist, 0.0)
    worst = float(twist.max(initial=0.0))
    refinement = next(
        (k for k in range(1, options.max_refinement + 1) if worst / k**2 <= options.max_twist),
        None,
    )
    if refinement is None:
        iy, ix = np.unravel_index(int(np.argmax(twist)), twist.shape)
        x, y = terrain.position_of(iy + 0.5, ix + 0.5)
        raise TerrainError(
            f"terrain {terrain.name!r} cannot be represented as a MuJoCo height field at "
            f"{terrain.resolution * 100:g} cm: MuJoCo's triangles and hexopt's bilinear surface "
            f"differ by {worst * 100:.2f} cm at ({float(x):.3f}, {float(y):.3f}) m, "
            f"{worst / options.max_refinement**2 * 100:.2f} cm on a grid "
            f"{options.max_refinement}x finer (limit {options.max_twist * 100:g} cm, "
            "SimOptions.max_twist and max_refinement"
            + (", near a foothold)" if near is not None else ")"),
            hint="resample the height map at a finer resolution, or smooth it",
        )
    span = float(np.ptp(terrain.heights))
    quantum = span * 2.0**-24
    if quantum > options.height_precision:
        raise TerrainError(
            f"terrain {terrain.name!r} spans {span:g} m of height: MuJoCo's float32 height field "
            f"would quantise it to {quantum:.2g} m (limit {options.height_precision:g} m)",
            hint="crop the map or subtract a plane before simulating",
        )
    return refinement


def _near_mask(terrain: HeightMap, points: NDArray[np.float64], radius: float) -> NDArray[np.bool_]:
    """``[ny-1, nx-1]`` True for cells whose centre is within ``radius`` [m] of a point."""
    from scipy.spatial import cKDTree

    x = terrain.x_coords[:-1] + 0.5 * terrain.resolution
    y = terrain.y_coords[:-1] + 0.5 * terrain.resolution
    gx, gy = np.meshgrid(x, y)
    centres = np.column_stack([gx.ravel(), gy.ravel()])
    if len(points) == 0:
        return np.zeros(gx.shape, dtype=bool)
    distance, _ = cKDTree(points.reshape(-1, 2)).query(centres, k=1)
    return (distance <= radius).reshape(gx.shape)


def height_field(
    terrain: HeightMap, options: SimOptions, near: NDArray[np.float64] | None = None
) -> HeightFieldData:
    """The MuJoCo height field of ``terrain``, with the map's extent.

    Its grid is the map's, or refined by the factor :func:`check_representable` asks for, with
    the bilinear surface sampled between the map's nodes.

    Raises:
        TerrainError: see :func:`check_representable` (``near``: the footholds).

    """
    k = check_representable(terrain, options, near)
    h = np.asarray(terrain.heights, dtype=float)
    if k > 1:
        x0, _, y0, _ = terrain.extent
        xs = x0 + terrain.resolution / k * np.arange((terrain.nx - 1) * k + 1)
        ys = y0 + terrain.resolution / k * np.arange((terrain.ny - 1) * k + 1)
        xs, ys = np.minimum(xs, terrain.x_coords[-1]), np.minimum(ys, terrain.y_coords[-1])
        gx, gy = np.meshgrid(xs, ys)
        h = np.asarray(terrain.height(gx, gy), dtype=float).reshape(gx.shape)
    low = float(h.min())
    span = max(float(h.max()) - low, MIN_RANGE)
    x0, x1, y0, y1 = terrain.extent
    return HeightFieldData(
        nrow=h.shape[0],
        ncol=h.shape[1],
        size=(0.5 * (x1 - x0), 0.5 * (y1 - y0), span, options.terrain_base),
        position=(0.5 * (x0 + x1), 0.5 * (y0 + y1), low),
        elevation=((h - low) / span).astype(np.float32).ravel(order="C"),
    )
