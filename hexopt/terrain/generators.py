"""Terrain generators: flat, slope, steps, stairs, stepping stones, gap, rubble, fractal.

Every generator takes the common keyword parameters ``length`` [m] (along +x), ``width`` [m]
(along y), ``resolution`` [m/cell] and ``origin`` (see :mod:`hexopt.terrain.grid` for the
placement: by default ``x ∈ [-0.5, length - 0.5]``, ``y`` centred on 0), plus its own, and
returns a :class:`~hexopt.terrain.HeightMap` whose ``name`` records the generator and every
parameter. The ground the robot starts on is at z = 0 and is flat around (0, 0): deterministic
terrains start their feature at ``start_x`` > 0; random ones (``seed``) keep the square
``|x|, |y| ≤ flat_start`` flat. The same parameters and seed always give the same map.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hexopt.errors import ConfigError
from hexopt.terrain.fractal import diamond_square
from hexopt.terrain.grid import (
    DEFAULT_FLAT_START,
    Grid,
    check_count,
    check_finite,
    check_non_negative,
    check_positive,
    describe,
    flatten_start,
    make_grid,
)
from hexopt.terrain.heightmap import HeightMap

Origin = Sequence[float] | None
Params = dict[str, object]


def _map(grid: Grid, heights: np.ndarray, generator: str, params: Params) -> HeightMap:
    common: Params = {"length": (grid.nx - 1) * grid.resolution}
    common |= {"width": (grid.ny - 1) * grid.resolution}
    common |= {"resolution": grid.resolution, "origin": grid.origin}
    return HeightMap(heights, grid.resolution, grid.origin, describe(generator, params | common))


def _window(grid: Grid, cx: float, cy: float, radius: float) -> tuple[slice, slice]:
    """Rows and columns of the grid points within ``radius`` [m] (square) of ``(cx, cy)``."""

    def span(centre: float, origin: float, count: int) -> slice:
        low = int(np.floor((centre - radius - origin) / grid.resolution)) - 1
        high = int(np.ceil((centre + radius - origin) / grid.resolution)) + 2
        return slice(min(max(low, 0), count), min(max(high, 0), count))

    return span(cy, grid.origin[1], grid.ny), span(cx, grid.origin[0], grid.nx)


def flat(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    height: float = 0.0,
) -> HeightMap:  # fmt: skip
    """Level ground at ``height`` [m]."""
    grid = make_grid(length, width, resolution, origin)
    height = check_finite("height", height)
    return _map(grid, np.full((grid.ny, grid.nx), height), "flat", {"height": height})


def slope(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    angle: float = 0.2, start_x: float = 0.4,
) -> HeightMap:  # fmt: skip
    """Flat up to ``start_x`` [m], then an incline of ``angle`` [rad] (> 0 uphill along +x).

    ``z = tan(angle) · max(x − start_x, 0)``; ``|angle|`` < 1.4 rad (80°).
    """
    grid = make_grid(length, width, resolution, origin)
    angle, start_x = check_finite("angle", angle), check_finite("start_x", start_x)
    if abs(angle) >= 1.4:
        raise ConfigError("angle", angle, "must be within ±1.4 rad (80°)", hint="angle is in rad")
    X, _ = grid.mesh()
    heights = np.tan(angle) * np.maximum(X - start_x, 0.0)
    return _map(grid, heights, "slope", {"angle": angle, "start_x": start_x})


def stairs(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    riser: float = 0.04, tread: float = 0.2, start_x: float = 0.5, n_steps: int = 5,
) -> HeightMap:  # fmt: skip
    """Make a staircase along +x: step ``k`` (1 … ``n_steps``) starts at ``start_x + (k−1)·tread``.

    The height after step ``k`` is ``k · riser`` [m] (negative ``riser`` goes down); after the
    last step the ground stays level at ``n_steps · riser``.
    """
    grid = make_grid(length, width, resolution, origin)
    riser, tread = check_finite("riser", riser), check_positive("tread", tread)
    start_x, n_steps = check_finite("start_x", start_x), check_count("n_steps", n_steps, 1)
    X, _ = grid.mesh()
    k = np.clip(np.floor((X - start_x) / tread) + 1.0, 0.0, n_steps)
    params: Params = {"riser": riser, "tread": tread, "start_x": start_x, "n_steps": n_steps}
    return _map(grid, riser * k, "stairs", params)


def gap(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    start_x: float = 0.6, gap_width: float = 0.15, depth: float = 0.3,
) -> HeightMap:  # fmt: skip
    """Level ground with a trench ``start_x ≤ x < start_x + gap_width`` [m], ``depth`` [m] deep."""
    grid = make_grid(length, width, resolution, origin)
    start_x, gap_width = check_finite("start_x", start_x), check_positive("gap_width", gap_width)
    depth = check_positive("depth", depth)
    X, _ = grid.mesh()
    heights = np.where((X >= start_x) & (X < start_x + gap_width), -depth, 0.0)
    params: Params = {"start_x": start_x, "gap_width": gap_width, "depth": depth}
    return _map(grid, heights, "gap", params)


def steps(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    height: float = 0.05, block_size: float = 0.15, seed: int = 0,
    flat_start: float = DEFAULT_FLAT_START,
) -> HeightMap:  # fmt: skip
    """Make a step field: square blocks of side ``block_size`` [m], heights U(0, height) [m].

    Blocks are aligned with the world axes on a lattice through (0, 0); blocks whose centre is
    in the flat start square (``|x|, |y| ≤ flat_start``) are at z = 0.
    """
    grid = make_grid(length, width, resolution, origin)
    height, block = check_positive("height", height), check_positive("block_size", block_size)
    flat_start, seed = check_non_negative("flat_start", flat_start), check_count("seed", seed)
    X, Y = grid.mesh()
    bx, by = np.floor(X / block + 0.5).astype(int), np.floor(Y / block + 0.5).astype(int)
    bx0, by0 = bx.min(), by.min()
    rng = np.random.default_rng(seed)
    levels = rng.uniform(0.0, height, (by.max() - by0 + 1, bx.max() - bx0 + 1))
    heights = levels[by - by0, bx - bx0]
    centre_x, centre_y = bx * block, by * block
    heights[(np.abs(centre_x) <= flat_start) & (np.abs(centre_y) <= flat_start)] = 0.0
    params: Params = {"height": height, "block_size": block, "seed": seed, "flat_start": flat_start}
    return _map(grid, heights, "steps", params)


def stepping_stones(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    stone_size: float = 0.1, spacing: float = 0.15, depth: float = 0.2, jitter: float = 0.02,
    height_variation: float = 0.0, seed: int = 0, flat_start: float = DEFAULT_FLAT_START,
    missing: float = 0.0,
) -> HeightMap:  # fmt: skip
    """Make square stones of side ``stone_size`` [m] on a ``spacing`` [m] lattice, gaps between.

    Stone centres sit on the lattice ``(i·spacing, j·spacing)`` shifted by a uniform random
    offset in ``±jitter`` [m]; stone tops are at z = 0 plus a uniform ``±height_variation`` [m].
    Each stone is left out with probability ``missing`` ∈ [0, 1). Between stones the ground is
    at ``−depth``; the start square ``|x|, |y| ≤ flat_start`` is a solid platform at z = 0.
    """
    grid = make_grid(length, width, resolution, origin)
    size, spacing = check_positive("stone_size", stone_size), check_positive("spacing", spacing)
    depth, jitter = check_positive("depth", depth), check_non_negative("jitter", jitter)
    variation = check_non_negative("height_variation", height_variation)
    flat_start, seed = check_non_negative("flat_start", flat_start), check_count("seed", seed)
    if size > spacing:
        raise ConfigError("stone_size", size, f"is larger than spacing={spacing}", hint="no gaps")
    missing = check_non_negative("missing", missing)
    if missing >= 1.0:
        raise ConfigError("missing", missing, "must be in [0, 1)", hint="a fraction of stones")
    X, Y = grid.mesh()
    heights = np.full(X.shape, -depth)
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = X.min(), X.max(), Y.min(), Y.max()
    for i in range(int(np.floor(x0 / spacing)) - 1, int(np.ceil(x1 / spacing)) + 2):
        for j in range(int(np.floor(y0 / spacing)) - 1, int(np.ceil(y1 / spacing)) + 2):
            cx, cy = (np.array([i, j]) * spacing + rng.uniform(-jitter, jitter, 2)).tolist()
            top = rng.uniform(-variation, variation) if variation > 0.0 else 0.0
            if missing > 0.0 and rng.uniform() < missing:
                continue
            rows, cols = _window(grid, cx, cy, size / 2.0)
            wx, wy = X[rows, cols], Y[rows, cols]
            on = (np.abs(wx - cx) <= size / 2.0) & (np.abs(wy - cy) <= size / 2.0)
            heights[rows, cols][on] = top
    heights = flatten_start(X, Y, heights, flat_start)
    params: Params = {"stone_size": size, "spacing": spacing, "depth": depth, "jitter": jitter}
    params |= {"height_variation": variation, "seed": seed, "flat_start": flat_start}
    if missing > 0.0:
        params["missing"] = missing
    return _map(grid, heights, "stepping_stones", params)


def rubble(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    n_rocks: int = 40, rock_height: float = 0.04, rock_size: float = 0.1, seed: int = 0,
    flat_start: float = DEFAULT_FLAT_START,
) -> HeightMap:  # fmt: skip
    """Random rocks on level ground: ``n_rocks`` half-ellipsoids, the surface is their maximum.

    Rock ``k`` has a uniform random centre on the map outside the start square (its footprint
    does not reach ``|x|, |y| ≤ flat_start``), random yaw, semi-axes ``rock_size / 2 · U(0.5, 1)``
    [m] each and height ``rock_height · U(0.5, 1)`` [m]:
    ``z = h_k √(1 − (u/a)² − (v/b)²)`` inside the ellipse.
    """
    grid = make_grid(length, width, resolution, origin)
    n_rocks, seed = check_count("n_rocks", n_rocks), check_count("seed", seed)
    rock_height, rock_size = (
        check_positive("rock_height", rock_height),
        check_positive("rock_size", rock_size),
    )
    flat_start = check_non_negative("flat_start", flat_start)
    X, Y = grid.mesh()
    heights = np.zeros(X.shape)
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = X.min(), X.max(), Y.min(), Y.max()
    placed, tries = 0, 0
    room = max(abs(x0), abs(x1), abs(y0), abs(y1)) - rock_size / 4.0 > flat_start
    while room and placed < n_rocks and tries < 100 * max(n_rocks, 1):
        tries += 1
        cx, cy = rng.uniform(x0, x1), rng.uniform(y0, y1)
        a, b = rock_size / 2.0 * rng.uniform(0.5, 1.0, 2)
        yaw, h = rng.uniform(0.0, np.pi), rock_height * rng.uniform(0.5, 1.0)
        if max(abs(cx), abs(cy)) - max(a, b) <= flat_start:
            continue
        rows, cols = _window(grid, cx, cy, max(a, b))
        dx, dy = X[rows, cols] - cx, Y[rows, cols] - cy
        u, v = dx * np.cos(yaw) + dy * np.sin(yaw), -dx * np.sin(yaw) + dy * np.cos(yaw)
        inside = 1.0 - (u / a) ** 2 - (v / b) ** 2
        window = heights[rows, cols]
        np.maximum(window, h * np.sqrt(np.clip(inside, 0.0, None)), out=window)
        placed += 1
    if placed < n_rocks:
        raise ConfigError(
            "n_rocks", n_rocks, f"only {placed} rocks fit outside the flat start area",
            hint="use a larger map or a smaller flat_start",
        )  # fmt: skip
    params: Params = {"n_rocks": n_rocks, "rock_height": rock_height, "rock_size": rock_size}
    params |= {"seed": seed, "flat_start": flat_start}
    return _map(grid, heights, "rubble", params)


def fractal(
    *, length: float = 3.0, width: float = 1.2, resolution: float = 0.01, origin: Origin = None,
    amplitude: float = 0.05, roughness: float = 0.5, feature_size: float = 0.3, seed: int = 0,
    flat_start: float = DEFAULT_FLAT_START,
) -> HeightMap:  # fmt: skip
    """Fractal (diamond-square) terrain, peak-to-peak ``amplitude`` [m] before flattening.

    The coarsest random lattice has a spacing of about ``feature_size`` [m] (the size of the
    largest hills); each halving of the lattice scales the random displacements by
    ``roughness`` ∈ (0, 1) (0.5 ≈ fractal dimension 2.0 smooth hills, 0.8 craggy). See
    :func:`hexopt.terrain.fractal.diamond_square`. Heights are shifted to zero mean, scaled to
    the amplitude, and blended over 0.1 m to z = 0 in the start square.
    """
    grid = make_grid(length, width, resolution, origin)
    amplitude, seed = check_positive("amplitude", amplitude), check_count("seed", seed)
    roughness, feature = (
        check_positive("roughness", roughness),
        check_positive("feature_size", feature_size),
    )
    flat_start = check_non_negative("flat_start", flat_start)
    if roughness >= 1.0:
        raise ConfigError("roughness", roughness, "must be in (0, 1)", hint="try 0.5")
    coarse_cells = max(1, int(round(feature / grid.resolution)))
    raw = diamond_square(grid.ny, grid.nx, coarse_cells, roughness, np.random.default_rng(seed))
    raw = raw - raw.mean()
    span = float(np.ptp(raw))
    heights = raw * (amplitude / span) if span > 0.0 else raw
    if flat_start > 0.0:
        X, Y = grid.mesh()
        heights = flatten_start(X, Y, heights, flat_start, blend=0.1)
    params: Params = {"amplitude": amplitude, "roughness": roughness, "feature_size": feature}
    params |= {"seed": seed, "flat_start": flat_start}
    return _map(grid, heights, "fractal", params)
