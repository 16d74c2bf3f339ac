r"""Robust template features: clipped heights at two scales, so large drops do not saturate.

The seed's features ``x = exp(−h Σ (t_i − c_i)²)`` compare a patch ``c`` of heights relative to
its centre with templates ``t`` of 1–4 cm (:mod:`hexopt.features.templates`). On a 15–20 cm drop
``Σ (t − c)²`` is ≈ 2 m² for every template, so every feature is ``exp(−100) ≈ 0`` and a model
cannot tell the top of a stone from the floor beside it. The robust variant:

1. **Clips** the patch heights relative to the centre to ``±clip`` (default 3 cm, the templates'
   scale): a drop of 20 cm looks like a drop of 3 cm, a wall like a 3 cm step up, so the
   direction of a drop survives and its depth no longer swamps the kernel.
2. **Two scales**: the ``size × size`` centre of the patch (1 cm per cell, ±5 cm: edges and
   slits under the foot) and the whole patch sampled every ``stride`` cells (±15 cm with the
   default ``stride = 3``: walls around the floor of a trench or a pit, which the fine window
   cannot see from the middle of a 12 cm trench).

3. **Shape statistics** of the patch relative to its centre, clipped to ``±STAT_CLIP`` (30 cm)
   and divided by ``STAT_SCALE`` (10 cm): the lowest and the highest height within
   ``FOOT_REACH`` of the centre (a drop or a wall under the foot); for each of the 4 axes
   through the centre (0°, 45°, 90°, 135°) the lower of the highest heights found in the two
   opposite 45° sectors along it beyond ``FOOT_REACH`` (high on both sides: the floor of a
   trench or pit, as in the oracle's rim test); and the largest of those 4 counting only cells
   within 6, 10 and 15 cm (a wall far away must be higher to be in the leg's way).

The features are ``[fine (n), coarse (n), statistics (9)]``: 239 features with the
115-template bank. A patch of this variant has ``(size − 1) · stride + 1`` cells a side
(31 × 31 for ``size = 11, stride = 3``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError
from hexopt.features.feature_map import patch_features
from hexopt.features.templates import TemplateBank

DEFAULT_CLIP = 0.03  # [m]
DEFAULT_STRIDE = 3  # coarse scale: every 3rd cell
#: Distance [m] the foot reaches from the centre: Snake Monster's radius plus the 1 cm margin.
FOOT_REACH = 0.0354
STAT_CLIP = 0.30  # [m]
STAT_SCALE = 0.10  # [m]
STAT_RADII = (0.06, 0.10, 0.15)  # [m]
N_STATISTICS = 6 + len(STAT_RADII)


def robust_patch_size(bank_size: int, stride: int) -> int:
    """Side [cells] of the patches the robust features of a ``bank_size`` bank read."""
    return (int(bank_size) - 1) * int(stride) + 1


def clipped_relative(patches: NDArray[np.float64], clip: float) -> NDArray[np.float64]:
    """Heights relative to the centre cell, clipped to ``±clip`` [m]."""
    centre = patches.shape[1] // 2
    relative = patches - patches[:, centre : centre + 1, centre : centre + 1]
    return np.clip(relative, -clip, clip)


@lru_cache(maxsize=8)
def _statistic_cells(
    side: int, resolution: float
) -> tuple[np.ndarray, tuple[tuple[np.ndarray, ...], ...]]:
    """Cells within the foot's reach; per radius band, the cells of the 8 sectors beyond it."""
    grid = (np.arange(side) - side // 2) * resolution
    gy, gx = (c.ravel() for c in np.meshgrid(grid, grid, indexing="ij"))
    distance = np.hypot(gx, gy)
    sector = np.round(np.arctan2(gy, gx) / (np.pi / 4)).astype(int) % 8
    bands = []
    for radius in (*STAT_RADII[:-1], np.inf):
        ring = (distance > FOOT_REACH) & (distance <= radius)
        bands.append(tuple(np.flatnonzero(ring & (sector == s)) for s in range(8)))
    return np.flatnonzero(distance <= FOOT_REACH), tuple(bands)


def _walled(flat: NDArray[np.float64], sectors: tuple[np.ndarray, ...]) -> NDArray[np.float64]:
    """``[N, 4]``: per axis, the lower of the highest heights of its two opposite sectors."""
    highest = np.stack(
        [flat[:, idx].max(axis=1) if idx.size else np.full(len(flat), -1.0) for idx in sectors],
        axis=1,
    )
    return np.minimum(highest[:, :4], highest[:, 4:])


def shape_statistics(patches: NDArray[np.float64], resolution: float) -> NDArray[np.float64]:
    """The statistics ``[N, 9]`` of patches ``[N, P, P]`` [m] (module doc)."""
    n = patches.shape[0]
    flat = clipped_relative(patches, STAT_CLIP).reshape(n, -1) / STAT_SCALE
    near, bands = _statistic_cells(patches.shape[1], float(resolution))
    walled = [_walled(flat, sectors) for sectors in bands]
    return np.column_stack(
        [
            flat[:, near].min(axis=1),
            flat[:, near].max(axis=1),
            walled[-1],
            *(w.max(axis=1) for w in walled),
        ]
    )


def robust_features(
    patches: ArrayLike,
    bank: TemplateBank,
    h: float,
    clip: float = DEFAULT_CLIP,
    stride: int = DEFAULT_STRIDE,
    resolution: float = 0.01,
) -> NDArray[np.float64]:
    """Robust features ``[N, 2 n + 9]`` of patches ``[N, P, P]`` [m], ``P`` the robust size.

    ``resolution`` [m/cell] places the statistics' foot reach on the grid.

    Raises:
        ConfigError: bad ``clip`` or ``stride``, or patches of the wrong size.

    """
    if not (np.isfinite(clip) and clip > 0):
        raise ConfigError("clip", clip, "must be a positive height [m]")
    if isinstance(stride, bool) or int(stride) != stride or stride < 1:
        raise ConfigError("stride", stride, "must be a positive integer [cells]")
    array = np.asarray(patches, dtype=np.float64)
    array = array[None] if array.ndim == 2 else array
    side = robust_patch_size(bank.size, stride)
    if array.ndim != 3 or array.shape[1:] != (side, side):
        raise ConfigError(
            "patches", array.shape, f"robust features of this bank read [N, {side}, {side}]"
        )
    clipped = clipped_relative(array, float(clip))
    c, k = side // 2, bank.size // 2
    fine = clipped[:, c - k : c + k + 1, c - k : c + k + 1]
    coarse = clipped[:, :: int(stride), :: int(stride)]
    kernels = [patch_features(fine, bank, h), patch_features(coarse, bank, h)]
    return np.hstack([*kernels, shape_statistics(array, resolution)])


def robust_feature_map(
    heights: NDArray[np.float64],
    bank: TemplateBank,
    h: float,
    clip: float = DEFAULT_CLIP,
    stride: int = DEFAULT_STRIDE,
    resolution: float = 0.01,
) -> NDArray[np.float64]:
    """Robust features ``[ny, nx, 2 n + 9]`` of every cell of a height map ``[ny, nx]`` [m].

    The same numbers as :func:`robust_features` on each cell's patch, computed from shifted
    copies of the map (edge-padded) without cutting ``P × P`` patches, so memory stays at a few
    copies of the map. Cells within ``P // 2`` of the edge see the padding: callers mark them
    invalid.
    """
    side = robust_patch_size(bank.size, stride)
    half, k = side // 2, bank.size // 2
    ny, nx = heights.shape
    padded = np.pad(np.asarray(heights, dtype=np.float64), half, mode="edge")

    def relative(dy: int, dx: int, limit: float) -> NDArray[np.float64]:
        shifted = padded[half + dy : half + dy + ny, half + dx : half + dx + nx]
        return np.clip(shifted - heights, -limit, limit)

    def at(index: int) -> NDArray[np.float64]:
        """Relative height of patch cell ``index`` (row-major) of every cell, ``±STAT_CLIP``."""
        return relative(int(index // side) - half, int(index % side) - half, STAT_CLIP)

    offsets = [(r - k, c - k) for r in range(bank.size) for c in range(bank.size)]
    kernels = []
    for scale in (1, int(stride)):
        rows = np.empty((ny * nx, len(offsets)))
        for j, (dy, dx) in enumerate(offsets):
            rows[:, j] = relative(dy * scale, dx * scale, float(clip)).ravel()
        kernels.append(patch_features(rows, bank, h))
    near, bands = _statistic_cells(side, float(resolution))
    low = np.full((ny, nx), np.inf)
    high = np.full((ny, nx), -np.inf)
    for index in near:
        value = at(index)
        np.minimum(low, value, out=low)
        np.maximum(high, value, out=high)
    walled = []
    for sectors in bands:
        highest = np.full((8, ny, nx), -1.0)
        for s, cells in enumerate(sectors):
            if cells.size:
                highest[s] = -np.inf
            for index in cells:
                np.maximum(highest[s], at(index), out=highest[s])
        walled.append(np.minimum(highest[:4], highest[4:]) / STAT_SCALE)  # [4, ny, nx]
    statistics = [low / STAT_SCALE, high / STAT_SCALE, *walled[-1]]
    statistics += [w.max(axis=0) for w in walled]
    stats = np.stack([s.ravel() for s in statistics], axis=1)
    return np.hstack([*kernels, stats]).reshape(ny, nx, -1)
