"""Reachable regions of the feet, from the robot's own inverse kinematics.

For each leg a boolean voxel grid in the **base frame** marks the foot positions the leg's IK
reaches within its joint limits (``robot.leg_ik_batch``), around the leg's nominal foothold at
the planned body height. The grid is eroded by ``erosion`` voxels so that a foot anywhere in a
voxel marked reachable — and on the straight line between two such foot positions a voxel
apart — is reachable too; the search then asks :meth:`ReachMap.contains` instead of running IK
in its inner loop. Built once per robot and body height (cached), a few hundred thousand IK
evaluations, vectorised.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from hexopt.errors import ConfigError, RobotModelError

IKBatch = Callable[[str, NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.bool_]]]


@dataclass(frozen=True, eq=False)
class ReachMap:
    """Per-leg voxel grids of reachable foot positions in the base frame.

    Attributes:
        leg_names: Leg order of the first axis of ``masks``.
        origin: ``[n_legs, 3]`` base-frame position [m] of voxel ``(0, 0, 0)`` of each grid.
        resolution: Voxel size [m].
        masks: ``[n_legs, nz, ny, nx]`` True where the foot is reachable.
        body_height: Body height above the ground [m] the grids were centred on.

    """

    leg_names: tuple[str, ...]
    origin: NDArray[np.float64]
    resolution: float
    masks: NDArray[np.bool_]
    body_height: float

    def __post_init__(self) -> None:
        masks = np.asarray(self.masks, dtype=bool)
        origin = np.asarray(self.origin, dtype=float)
        if masks.ndim != 4 or masks.shape[0] != len(self.leg_names):
            raise ConfigError("masks", masks.shape, "must be [n_legs, nz, ny, nx]")
        if origin.shape != (len(self.leg_names), 3):
            raise ConfigError("origin", origin.shape, f"must be [{len(self.leg_names)}, 3]")
        if not self.resolution > 0:
            raise ConfigError("resolution", self.resolution, "must be > 0 [m]")
        masks.setflags(write=False)
        object.__setattr__(self, "masks", masks)
        object.__setattr__(self, "origin", origin)

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nz, ny, nx)`` of every leg's grid."""
        return self.masks.shape[1:]  # type: ignore[return-value]

    def contains(self, legs: ArrayLike, points: ArrayLike) -> NDArray[np.bool_]:
        """Whether each foot position is reachable.

        Args:
            legs: Leg indices (ints), broadcastable against ``points[..., 0]``.
            points: ``[..., 3]`` foot positions [m] in the base frame.

        Returns:
            ``[...]`` True where the voxel containing the point is reachable (False off-grid).

        """
        pts = np.asarray(points, dtype=float)
        legs_a = np.asarray(legs, dtype=np.int64)
        nz, ny, nx = self.shape
        idx = np.floor((pts - self.origin[legs_a]) * (1.0 / self.resolution)).astype(np.int64)
        # Negative indices wrap to huge unsigned values, so one comparison checks both bounds.
        unsigned = idx.view(np.uint64)
        inside = (unsigned[..., 0] < nx) & (unsigned[..., 1] < ny) & (unsigned[..., 2] < nz)
        linear = idx @ np.array([1, nx, nx * ny], dtype=np.int64) + legs_a * (nx * ny * nz)
        return inside & self.masks.reshape(-1)[np.where(inside, linear, 0)]

    def voxel_centres(self, leg: int) -> NDArray[np.float64]:
        """``[nz, ny, nx, 3]`` base-frame centres [m] of one leg's voxels."""
        return _voxel_centres(self.origin[leg], self.resolution, self.shape)

    def reachable_points(self, leg: int) -> NDArray[np.float64]:
        """``[M, 3]`` base-frame centres [m] of one leg's reachable voxels."""
        return self.voxel_centres(leg)[self.masks[leg]]

    def xy_span(self, leg: int, z: float) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` [m] of the reachable slice at base-frame height z."""
        iz = int(np.floor((z - self.origin[leg, 2]) / self.resolution))
        if not 0 <= iz < self.shape[0] or not self.masks[leg, iz].any():
            return (np.nan, np.nan, np.nan, np.nan)
        iy, ix = np.nonzero(self.masks[leg, iz])
        x0, y0 = self.origin[leg, 0], self.origin[leg, 1]
        r = self.resolution
        return (
            x0 + r * ix.min(),
            x0 + r * (ix.max() + 1),
            y0 + r * iy.min(),
            y0 + r * (iy.max() + 1),
        )

    def x_length(self, leg: int, point: ArrayLike) -> float:
        """Reachable length [m] of the base-frame x line through ``point`` [m] (one leg).

        The length of the run of reachable voxels along x that contains ``point``'s voxel
        (0 if that voxel is unreachable or off the grid).
        """
        p = np.asarray(point, dtype=float)
        iz, iy, ix = np.floor((p[::-1] - self.origin[leg, ::-1]) / self.resolution).astype(int)
        nz, ny, nx = self.shape
        if not (0 <= iz < nz and 0 <= iy < ny and 0 <= ix < nx) or not self.masks[leg, iz, iy, ix]:
            return 0.0
        row = self.masks[leg, iz, iy]
        blocked = np.flatnonzero(~row)
        lo = blocked[blocked < ix].max() + 1 if (blocked < ix).any() else 0
        hi = blocked[blocked > ix].min() if (blocked > ix).any() else nx
        return float((hi - lo) * self.resolution)

    @staticmethod
    def from_ik(
        leg_names: tuple[str, ...],
        ik_batch: IKBatch,
        centres: ArrayLike,
        half_extent: tuple[float, float, float],
        resolution: float,
        body_height: float,
        erosion: int = 1,
    ) -> ReachMap:
        """Sample each leg's IK on a voxel grid around ``centres``.

        Args:
            leg_names: The legs.
            ik_batch: ``ik_batch(leg, feet_in_base [N, 3]) -> (q [N, dof], reachable [N])``.
            centres: ``[n_legs, 3]`` base-frame grid centres [m] (the nominal feet).
            half_extent: Half size ``(x, y, z)`` [m] of each grid.
            resolution: Voxel size [m].
            body_height: Body height the centres correspond to [m] (recorded).
            erosion: Voxels removed from the boundary of every reachable region.

        Raises:
            RobotModelError: a leg reaches no voxel of its grid.

        """
        centres_a = np.asarray(centres, dtype=float)
        counts = np.maximum(2, np.ceil(2 * np.asarray(half_extent) / resolution)).astype(int)
        shape = (int(counts[2]), int(counts[1]), int(counts[0]))
        masks, origins = [], []
        for k, leg in enumerate(leg_names):
            origin = centres_a[k] - counts * resolution / 2.0
            pts = _voxel_centres(origin, resolution, shape).reshape(-1, 3)
            _, reachable = ik_batch(leg, pts)
            mask = np.asarray(reachable, dtype=bool).reshape(shape)
            if erosion > 0:
                mask = ndimage.binary_erosion(mask, iterations=erosion, border_value=0)
            if not mask.any():
                raise RobotModelError(
                    leg,
                    f"no foot position within ±{half_extent} m of the nominal foothold is "
                    "reachable at this body height",
                    hint="check the body height and the joint limits",
                )
            masks.append(mask)
            origins.append(origin)
        return ReachMap(
            tuple(leg_names), np.array(origins), resolution, np.array(masks), body_height
        )


def _voxel_centres(
    origin: NDArray[np.float64], resolution: float, shape: tuple[int, int, int]
) -> NDArray[np.float64]:
    nz, ny, nx = shape
    x = origin[0] + resolution * (np.arange(nx) + 0.5)
    y = origin[1] + resolution * (np.arange(ny) + 0.5)
    z = origin[2] + resolution * (np.arange(nz) + 0.5)
    Z, Y, X = np.meshgrid(z, y, x, indexing="ij")
    return np.stack([X, Y, Z], axis=-1)
