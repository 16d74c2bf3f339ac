"""Swing arcs: the path the plan promises for a swing foot, and whether it clears the terrain.

Horizontal motion is linear from lift-off ``p0`` to touch-down ``p1``; the height is linear
plus a parabola ``4s(1−s)·h`` with ``h`` chosen so the apex is ``step_height`` above the higher
foothold — the arc the trajectory optimiser tracks (``hexopt.trajopt.schedule.swing_arc``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hexopt.terrain.heightmap import HeightMap


class SwingClearance:
    """Vectorised check that swing arcs clear a height map.

    The terrain, max-filtered over 3 × 3 cells, is sampled (nearest grid point) under the arc
    at most one cell apart, which bounds the bilinear surface everywhere between the samples
    (conservative); it must stay below the arc by ``clearance`` at mid-swing, scaled by the
    same parabola towards lift-off and touch-down.

    Args:
        terrain: The height map.
        max_length: Longest horizontal swing [m] (sets the number of samples).
        step_height: Apex height above the higher foothold [m].
        clearance: Required height above the terrain at mid-swing [m].
    """

    def __init__(
        self, terrain: HeightMap, max_length: float, step_height: float, clearance: float
    ) -> None:
        self.terrain = terrain
        self.step_height = float(step_height)
        self.clearance = float(clearance)
        self.tall = ndimage.maximum_filter(terrain.heights, size=3, mode="nearest")
        n = max(5, int(np.ceil(max_length / terrain.resolution)))
        self.samples = np.linspace(0.0, 1.0, n + 2)[1:-1]

    def clears(self, lift: NDArray[np.float64], land: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Whether swings from ``lift [B, L, 3]`` to each ``land [B, L, K, 3]`` clear the map.

        Returns:
            ``[B, L, K]`` True where the arc clears the terrain.
        """
        s = self.samples
        p0 = lift[:, :, None, None, :]
        p1 = land[..., None, :]
        line = p0 + s[:, None] * (p1 - p0)  # [B, L, K, S, 3]
        apex = np.maximum(p0[..., 2], p1[..., 2]) + self.step_height
        bump = 4.0 * s * (1.0 - s)
        z = line[..., 2] + (apex - 0.5 * (p0[..., 2] + p1[..., 2])) * bump
        t = self.terrain
        ix = np.clip(np.rint((line[..., 0] - t.origin[0]) / t.resolution), 0, t.nx - 1)
        iy = np.clip(np.rint((line[..., 1] - t.origin[1]) / t.resolution), 0, t.ny - 1)
        ground = self.tall[iy.astype(np.int64), ix.astype(np.int64)]
        return (ground <= z - self.clearance * bump).all(axis=-1)

    def clears_where(
        self, lift: NDArray[np.float64], land: NDArray[np.float64], need: NDArray[np.bool_]
    ) -> NDArray[np.bool_]:
        """Whether swings from ``lift [N, L, 3]`` to ``land [L, C, 3]`` clear, where ``need``.

        Returns:
            ``[N, L, C]``: the arc check where ``need [N, L, C]`` is True, False elsewhere
            (unchecked), so only the swings still in question cost anything.
        """
        node, leg, cand = np.nonzero(need)
        out = np.zeros(need.shape, bool)
        if len(node):
            arcs = self.clears(lift[node, leg][:, None], land[leg, cand][:, None, None])
            out[node, leg, cand] = arcs[:, 0, 0]
        return out
