"""Diamond-square fractal noise (Fournier, Fussell & Carpenter 1982), vectorised per level."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def diamond_square(
    ny: int, nx: int, coarse_cells: int, roughness: float, rng: np.random.Generator
) -> NDArray[np.float64]:
    """Fractal heights on a ``[ny, nx]`` grid (unitless; scale them afterwards).

    The grid is embedded in a square of ``2^k + 1`` points. Standard-normal values are drawn on
    a coarse lattice whose spacing is the power of two nearest ``coarse_cells`` (so there is no
    hill much larger than that); then, level by level, the *diamond* step sets each square's
    centre to the mean of its 4 corners and the *square* step sets each edge midpoint to the
    mean of its 2–4 neighbours, each plus Gaussian noise whose standard deviation is multiplied
    by ``roughness`` at every halving of the lattice. The result is cropped to ``[ny, nx]``.

    Args:
        ny: Rows of the output.
        nx: Columns of the output.
        coarse_cells: Spacing of the coarsest random lattice [cells], ≥ 1.
        roughness: Noise decay per level, in (0, 1).
        rng: Random generator (the only source of randomness).

    Returns:
        ``[ny, nx]`` heights.

    """
    size = 1 << int(np.ceil(np.log2(max(ny, nx, 2) - 1)))
    step = 1 << int(np.clip(np.rint(np.log2(max(coarse_cells, 1))), 0, np.log2(size)))
    n = size + 1
    # One NaN border of step // 2 cells, allocated once: neighbours off the grid read NaN.
    border = step // 2
    padded = np.full((n + 2 * border, n + 2 * border), np.nan)
    h = padded[border : border + n, border : border + n]
    h[::step, ::step] = rng.standard_normal(h[::step, ::step].shape)
    scale = roughness
    while step > 1:
        half = step // 2
        corners = (
            h[0:-1:step, 0:-1:step]
            + h[step::step, 0:-1:step]
            + h[0:-1:step, step::step]
            + h[step::step, step::step]
        )
        corners /= 4.0
        corners += scale * rng.standard_normal(corners.shape)
        h[half::step, half::step] = corners
        del corners
        for r0, c0 in ((half, 0), (0, half)):
            total = np.zeros(h[r0::step, c0::step].shape)
            count = np.zeros(total.shape)
            for dr, dc in ((-half, 0), (half, 0), (0, -half), (0, half)):
                r, c = border + r0 + dr, border + c0 + dc
                neighbour = padded[r : r + n - r0 : step, c : c + n - c0 : step]
                known = np.isfinite(neighbour)
                total += np.where(known, neighbour, 0.0)
                count += known
            total /= count
            total += scale * rng.standard_normal(total.shape)
            h[r0::step, c0::step] = total
        scale *= roughness
        step = half
    return h[:ny, :nx].copy()
