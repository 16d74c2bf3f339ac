"""Foothold candidates: low-cost cells of the cost map, thinned by non-maximum suppression.

The map is cut into square blocks of ``nms_radius``; each block proposes its cheapest safe cell,
and a proposal is dropped when a proposal of a neighbouring block closer than ``nms_radius`` is
cheaper (ties go to the lower cell index). What remains is spread out (about one candidate per
``nms_radius``² of safe ground, none closer than ``nms_radius`` to a cheaper one), every
candidate is a cell of cost ≤ ``max_cost`` inside the cost map's valid region (which already
keeps half a feature patch from the map edge) shrunk by ``edge_margin``, and at least
``map_margin`` from the map edge. Candidates are sorted by x so the search takes a window
with two binary searches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from hexopt.errors import ConfigError
from hexopt.terrain.heightmap import HeightMap


@dataclass(frozen=True, eq=False)
class FootholdCandidates:
    """Candidate footholds, sorted by x.

    Attributes:
        points: ``[M, 3]`` world positions [m] on the terrain surface.
        cost: ``[M]`` cost-map value (0 good … 1 bad).
        cells: ``[M, 2]`` grid indices ``(iy, ix)``.

    """

    points: NDArray[np.float64]
    cost: NDArray[np.float64]
    cells: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.cost.shape[0])

    def window(self, x_min: float, x_max: float, y_min: float, y_max: float) -> NDArray[np.int64]:
        """Return indices of candidates with ``x_min <= x <= x_max``, ``y_min <= y <= y_max``."""
        lo, hi = np.searchsorted(self.points[:, 0], [x_min, x_max], side="left")
        idx = np.arange(lo, hi)
        y = self.points[lo:hi, 1]
        return idx[(y >= y_min) & (y <= y_max)]


def check_cost_inputs(
    terrain: HeightMap, cost: ArrayLike, valid: ArrayLike | None
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Validate a cost array and valid mask against the terrain grid.

    Raises:
        ConfigError: shapes differ from the height map, or costs are not finite in [0, 1].

    """
    cost_a = np.asarray(cost, dtype=float)
    valid_a = np.ones(terrain.shape, bool) if valid is None else np.asarray(valid, dtype=bool)
    for name, arr in (("cost", cost_a), ("valid", valid_a)):
        if arr.shape != terrain.shape:
            raise ConfigError(
                name, arr.shape, f"must have the height map's shape {terrain.shape} [ny, nx]"
            )
    bad = valid_a & ~(np.isfinite(cost_a) & (cost_a >= 0.0) & (cost_a <= 1.0))
    if bad.any():
        raise ConfigError(
            "cost", int(bad.sum()), "valid cells must have finite costs in [0, 1]",
            hint="normalise the cost map or mark those cells invalid",
        )  # fmt: skip
    return cost_a, valid_a


def foothold_candidates(
    terrain: HeightMap,
    cost: ArrayLike,
    valid: ArrayLike | None = None,
    *,
    max_cost: float = 0.6,
    nms_radius: float = 0.03,
    edge_margin: float = 0.0,
    map_margin: float = 0.06,
) -> FootholdCandidates:
    """Pick spread-out low-cost cells of a cost map as foothold candidates.

    Args:
        terrain: The height map the cost map is on.
        cost: ``[ny, nx]`` foothold cost in [0, 1] per grid point.
        valid: ``[ny, nx]`` False where the cost is unknown (near the edge); default all True.
        max_cost: Cells costlier than this are never candidates.
        nms_radius: Suppression radius [m] (at least one cell).
        edge_margin: Extra distance [m] kept from invalid cells and the map edge.
        map_margin: Distance [m] always kept from the map edge (by default a bit more than
            half an 11-cell feature patch at 1 cm, so hand-made cost arrays without a valid
            mask get the same border as a learned cost map).

    Raises:
        ConfigError: bad shapes or values (see :func:`check_cost_inputs`).

    """
    cost_a, valid_a = check_cost_inputs(terrain, cost, valid)
    if not nms_radius > 0:
        raise ConfigError("nms_radius", nms_radius, "must be > 0 [m]")
    safe = valid_a.copy()
    border = max(1, int(np.ceil(map_margin / terrain.resolution)))
    safe[:border, :] = False
    safe[-border:, :] = False
    safe[:, :border] = False
    safe[:, -border:] = False
    margin_cells = int(np.ceil(edge_margin / terrain.resolution))
    if margin_cells > 0:
        safe = ndimage.binary_erosion(safe, iterations=margin_cells, border_value=0)
    safe &= cost_a <= max_cost
    k = max(1, int(round(nms_radius / terrain.resolution)))
    ny, nx = terrain.shape
    by, bx = -(-ny // k), -(-nx // k)
    score = np.full((by * k, bx * k), np.inf)
    score[:ny, :nx] = np.where(safe, cost_a, np.inf)
    blocks = score.reshape(by, k, bx, k).transpose(0, 2, 1, 3).reshape(by, bx, k * k)
    best = blocks.argmin(axis=2)
    best_score = np.take_along_axis(blocks, best[..., None], axis=2)[..., 0]
    iy = np.arange(by)[:, None] * k + best // k
    ix = np.arange(bx)[None, :] * k + best % k
    keep = np.isfinite(best_score)
    # Suppress a proposal when a cheaper one of a neighbouring block is closer than k cells.
    flat = (iy * nx + ix).astype(float)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy == 0 and dx == 0:
                continue
            n_score = shifted(best_score, dy, dx, np.inf)
            n_iy, n_ix = shifted(iy, dy, dx, -(10**9)), shifted(ix, dy, dx, -(10**9))
            close = (n_iy - iy) ** 2 + (n_ix - ix) ** 2 < k * k
            n_flat = shifted(flat, dy, dx, np.inf)
            cheaper = (n_score < best_score) | ((n_score == best_score) & (n_flat < flat))
            keep &= ~(close & cheaper & np.isfinite(n_score))
    cells = np.stack([iy[keep], ix[keep]], axis=1).astype(np.int64)
    x, y = terrain.position_of(cells[:, 0], cells[:, 1])
    z = terrain.heights[cells[:, 0], cells[:, 1]]
    order = np.argsort(x, kind="stable")
    points = np.stack([x, y, z], axis=1)[order]
    return FootholdCandidates(points, cost_a[cells[:, 0], cells[:, 1]][order], cells[order])


def best_and_furthest(
    score: NDArray[np.float64], ahead: NDArray[np.float64], k: int
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Per pose and leg, the ``k - 1`` best-scoring candidates and the one furthest ahead.

    The furthest-ahead choice keeps long steps (over a gap) in play when nearer cheap
    footholds would fill every slot.

    Args:
        score: ``[B, L, C]`` candidate scores (inf: not allowed).
        ahead: ``[B, L, C]`` how far ahead [m] each candidate is (base-frame x).
        k: Choices per pose and leg.

    Returns:
        ``[B, L, K]`` indices into the last axis and their scores.
    """
    n = score.shape[2]
    best = min(max(k - 1, 1), n)
    top = np.argpartition(score, best - 1, axis=2)[..., :best]
    if k >= 2 and n > best:
        far = np.argmax(np.where(np.isfinite(score), ahead, -np.inf), axis=2)[..., None]
        top = np.concatenate([top, far], axis=2)
    return top, np.take_along_axis(score, top, axis=2)


def shifted(a: NDArray, dy: int, dx: int, fill: float) -> NDArray:
    """``out[i, j] = a[i + dy, j + dx]`` (``fill`` outside)."""
    out = np.full(a.shape, fill, dtype=float)
    h, w = a.shape
    ys, yd = (slice(dy, h), slice(0, h - dy)) if dy >= 0 else (slice(0, h + dy), slice(-dy, h))
    xs, xd = (slice(dx, w), slice(0, w - dx)) if dx >= 0 else (slice(0, w + dx), slice(-dx, w))
    out[yd, xd] = a[ys, xs]
    return out
