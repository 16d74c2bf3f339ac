"""Procedural terrain families with randomised parameters and their exact foothold truth.

A family draws the parameters of a generator (:mod:`hexopt.terrain.generators`) or a DEM crop
from a seeded random generator, within ranges wide enough to train a foothold model on what
users meet; any parameter can be pinned (``make_family("stones", 3, stone_size=0.09)``, the
benchmark's difficulty levels). Every map starts with a level platform ``x ≤ flat_start`` (or
the square ``|x|, |y| ≤ flat_start`` of the generator) so a robot can stand at (0, 0).

Families and their ranges (lengths in metres; ``U`` uniform):

- ``stones``: square stones of side U(0.06, 0.16), gaps U(0.02, 0.06), drops U(0.10, 0.25),
  U(0, 0.4) of the stones missing, jitter U(0, 0.01), tops at ±U(0, 0.02).
- ``trench``: one trench across the path, width U(0.04, 0.20), depth U(0.15, 0.30), starting
  at x ∈ U(0.6, 1.0).
- ``stairs``: risers ±U(0.02, 0.08), treads U(0.12, 0.30).
- ``rubble``: 15–40 rocks per m², heights U(0.02, 0.08), sizes U(0.06, 0.20).
- ``slope``: an incline of ±U(0°, 25°) along x from x ∈ U(0.5, 0.7).
- ``blocks``: a field of square blocks of side U(0.08, 0.30), heights U(0, U(0.02, 0.10)).
- ``dem``: a crop of the jacksboro or topobathy DEM (3 m square at 1 cm, heights scaled to
  [0, U(0.03, 0.12)]), levelled at the start.

**Truth** (:class:`FamilyTerrain`), exact where the geometry is known:

- ``safe``: every point within ``radius`` (the foot radius plus the placement error,
  3.54 cm for the Snake Monster) of the cell lies on one plane face of the terrain no steeper
  than ``max_slope`` — tested on the grid points within ``radius + resolution`` (a true face
  edge lies within one cell of a grid point, so this never calls a cell near an edge safe).
- ``hole``: the cell is on the floor between stones or of a trench.

Cells that are neither (near edges, on rocks) are not judged. For DEM crops nothing is exact:
``reference`` is ``"oracle"``, the masks are empty, and users of the truth take the oracle's
verdicts instead (:func:`hexopt.learning.family_data.truth_masks`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.terrain import generators
from hexopt.terrain.heightmap import HeightMap

FAMILIES = ("stones", "trench", "stairs", "rubble", "slope", "blocks", "dem")
#: Foot radius plus placement error of the Snake Monster with the oracle's default margin [m].
DEFAULT_RADIUS = 0.0254 + 0.01
#: Steepest face [rad] the oracle's default foot stands on (atan(0.9 / 1.5) − atan(0.25)).
DEFAULT_MAX_SLOPE = float(np.arctan(0.6) - np.arctan(0.25))
PLANE_TOLERANCE = 1e-6  # [m] residual below which grid points lie on one plane
#: A family's hole cells of a generated map, or None for families without floors.
HoleRule = Callable[[HeightMap], NDArray[np.bool_]] | None


@dataclass(frozen=True, eq=False)
class FamilyTerrain:
    """A generated terrain of a family with its foothold truth.

    Attributes:
        family: The family's name (one of :data:`FAMILIES`).
        seed: The seed that drew the parameters and the map.
        params: The generator's parameters as drawn (or pinned).
        heightmap: The terrain.
        safe: ``[ny, nx]`` cells where a foot certainly may stand (module doc).
        hole: ``[ny, nx]`` cells on a floor the foot must not be put on.
        reference: ``"exact"`` (geometry) or ``"oracle"`` (DEM crops: the oracle's verdict).

    """

    family: str
    seed: int
    params: dict[str, Any]
    heightmap: HeightMap
    safe: NDArray[np.bool_]
    hole: NDArray[np.bool_]
    reference: str = "exact"
    info: dict[str, Any] = field(default_factory=dict)


def _pick(rng: np.random.Generator, fixed: dict[str, Any], name: str, draw: Any) -> Any:
    return fixed.pop(name) if name in fixed else draw(rng)


def _stones(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    size = float(_pick(rng, fixed, "stone_size", lambda g: g.uniform(0.06, 0.16)))
    gap = float(_pick(rng, fixed, "gap", lambda g: g.uniform(0.02, 0.06)))
    params = {
        "stone_size": size,
        "spacing": size + gap,
        "depth": float(_pick(rng, fixed, "depth", lambda g: g.uniform(0.10, 0.25))),
        "missing": float(_pick(rng, fixed, "missing", lambda g: g.uniform(0.0, 0.4))),
        "jitter": float(_pick(rng, fixed, "jitter", lambda g: g.uniform(0.0, 0.01))),
        "height_variation": float(
            _pick(rng, fixed, "height_variation", lambda g: g.uniform(0.0, 0.02))
        ),
    }

    def holes(hm: HeightMap) -> NDArray[np.bool_]:
        return hm.heights < -params["depth"] + 1e-9

    return params, holes


def _trench(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    params = {
        "gap_width": float(_pick(rng, fixed, "gap_width", lambda g: g.uniform(0.04, 0.20))),
        "depth": float(_pick(rng, fixed, "depth", lambda g: g.uniform(0.15, 0.30))),
        "start_x": float(_pick(rng, fixed, "start_x", lambda g: g.uniform(0.6, 1.0))),
    }

    def holes(hm: HeightMap) -> NDArray[np.bool_]:
        return hm.heights < -params["depth"] + 1e-9

    return params, holes


def _stairs(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    sign = rng.choice([-1.0, 1.0])
    riser = float(_pick(rng, fixed, "riser", lambda g: sign * g.uniform(0.02, 0.08)))
    params = {
        "riser": riser,
        "tread": float(_pick(rng, fixed, "tread", lambda g: g.uniform(0.12, 0.30))),
        "start_x": float(_pick(rng, fixed, "start_x", lambda g: g.uniform(0.5, 0.7))),
    }
    return params, None


def _rubble(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    params = {
        "density": float(_pick(rng, fixed, "density", lambda g: g.uniform(15.0, 40.0))),
        "rock_height": float(_pick(rng, fixed, "rock_height", lambda g: g.uniform(0.02, 0.08))),
        "rock_size": float(_pick(rng, fixed, "rock_size", lambda g: g.uniform(0.06, 0.20))),
    }
    return params, None


def _slope(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    angle = np.radians(rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 25.0))
    params = {
        "angle": float(_pick(rng, fixed, "angle", lambda g: angle)),
        "start_x": float(_pick(rng, fixed, "start_x", lambda g: g.uniform(0.5, 0.7))),
    }
    return params, None


def _blocks(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    params = {
        "height": float(_pick(rng, fixed, "height", lambda g: g.uniform(0.02, 0.10))),
        "block_size": float(_pick(rng, fixed, "block_size", lambda g: g.uniform(0.08, 0.30))),
    }
    return params, None


def _dem(rng: np.random.Generator, fixed: dict[str, Any]) -> tuple[dict[str, Any], HoleRule]:
    params = {
        "dem": str(_pick(rng, fixed, "dem", lambda g: str(g.choice(["jacksboro", "topobathy"])))),
        "max_height": float(_pick(rng, fixed, "max_height", lambda g: g.uniform(0.03, 0.12))),
        "crop_x": float(rng.uniform(0.0, 1.0)),
        "crop_y": float(rng.uniform(0.0, 1.0)),
    }
    return params, None


_DRAWS = {
    "stones": _stones,
    "trench": _trench,
    "stairs": _stairs,
    "rubble": _rubble,
    "slope": _slope,
    "blocks": _blocks,
    "dem": _dem,
}


def _build(
    family: str, params: dict[str, Any], seed: int, common: dict[str, Any], flat_start: float
) -> HeightMap:
    if family == "stones":
        return generators.stepping_stones(**common, **params, seed=seed, flat_start=flat_start)
    if family == "trench":
        return generators.gap(**common, **params)
    if family == "stairs":
        span = common["length"] - params["start_x"]
        steps = max(1, int(span / params["tread"]))
        return generators.stairs(**common, **params, n_steps=steps)
    if family == "slope":
        return generators.slope(**common, **params)
    if family == "blocks":
        return generators.steps(**common, **params, seed=seed, flat_start=flat_start)
    if family == "rubble":
        area = common["length"] * common["width"]
        n_rocks = max(1, int(round(params["density"] * area)))
        rest = {k: v for k, v in params.items() if k != "density"}
        return generators.rubble(
            **common, **rest, n_rocks=n_rocks, seed=seed, flat_start=flat_start
        )
    return _dem_crop(params, common, flat_start)


def _dem_crop(params: dict[str, Any], common: dict[str, Any], flat_start: float) -> HeightMap:
    from hexopt.terrain import dem
    from hexopt.terrain.grid import flatten_start, make_grid

    resolution = common["resolution"]
    source = getattr(dem, params["dem"])(resolution=resolution, cells=300, max_height=1.0)
    grid = make_grid(common["length"], common["width"], resolution, None)
    ny, nx = grid.ny, grid.nx
    if ny > source.ny or nx > source.nx:
        raise ConfigError("length/width", (common["length"], common["width"]), "exceed the DEM")
    y0 = int(params["crop_y"] * (source.ny - ny))
    x0 = int(params["crop_x"] * (source.nx - nx))
    crop = source.heights[y0 : y0 + ny, x0 : x0 + nx]
    crop = (crop - crop.min()) / max(float(np.ptp(crop)), 1e-12) * params["max_height"]
    X, Y = grid.mesh()
    level = float(np.median(crop[(np.abs(X) <= flat_start) & (np.abs(Y) <= flat_start)]))
    heights = flatten_start(X, Y, crop, flat_start, level=level, blend=0.1) - level
    name = f"dem_crop({params['dem']}, max_height={params['max_height']:.3f}, x0={x0}, y0={y0})"
    return HeightMap(heights, resolution, grid.origin, name)


def planar_safe_mask(
    heightmap: HeightMap, radius: float = DEFAULT_RADIUS, max_slope: float = DEFAULT_MAX_SLOPE
) -> NDArray[np.bool_]:
    """``[ny, nx]``: the grid points within ``radius + resolution`` lie on one plane, not too steep.

    The plane is least squares through those points; "on" means a residual below
    :data:`PLANE_TOLERANCE`. Cells whose disc leaves the map are not safe.
    """
    h, res = heightmap.heights, heightmap.resolution
    k = int(np.floor((radius + res) / res))
    offsets = [
        (dy, dx)
        for dy in range(-k, k + 1)
        for dx in range(-k, k + 1)
        if np.hypot(dx, dy) * res <= radius + res
    ]
    ny, nx = h.shape
    padded = np.pad(h, k, mode="edge")

    def shifted(dy: int, dx: int) -> NDArray[np.float64]:
        return padded[k + dy : k + dy + ny, k + dx : k + dx + nx]

    n = len(offsets)
    oy = np.array([o[0] for o in offsets], dtype=float) * res
    ox = np.array([o[1] for o in offsets], dtype=float) * res
    # The offsets are symmetric: least squares decouples into mean and two slopes.
    mean = sum(shifted(dy, dx) for dy, dx in offsets) / n
    gx = sum(shifted(dy, dx) * x for (dy, dx), x in zip(offsets, ox)) / float(ox @ ox)
    gy = sum(shifted(dy, dx) * y for (dy, dx), y in zip(offsets, oy)) / float(oy @ oy)
    residual = np.zeros_like(h)
    for (dy, dx), x, y in zip(offsets, ox, oy):
        np.maximum(residual, np.abs(shifted(dy, dx) - (mean + gx * x + gy * y)), out=residual)
    safe = (residual < PLANE_TOLERANCE) & (np.hypot(gx, gy) <= np.tan(max_slope))
    safe[:k], safe[ny - k :], safe[:, :k], safe[:, nx - k :] = False, False, False, False
    return safe


def make_family(
    family: str,
    seed: int,
    *,
    length: float = 2.3,
    width: float = 1.2,
    resolution: float = 0.01,
    flat_start: float = 0.45,
    radius: float = DEFAULT_RADIUS,
    max_slope: float = DEFAULT_MAX_SLOPE,
    **fixed: Any,
) -> FamilyTerrain:
    """Draw a terrain of ``family`` with ``seed`` and compute its truth (module doc).

    Args:
        family: One of :data:`FAMILIES`.
        seed: Seed of the parameter draw and of the generator.
        length: Map length along x [m] (x from −0.5 m).
        width: Map width along y [m] (centred on y = 0).
        resolution: Grid spacing [m/cell].
        flat_start: Half-side [m] of the level start area around (0, 0).
        radius: Foot radius plus placement error [m] of the ``safe`` truth.
        max_slope: Steepest face [rad] a safe cell may lie on.
        **fixed: Parameters to pin instead of drawing them (e.g. ``stone_size=0.09``).

    Raises:
        ConfigError: unknown family or parameter.

    """
    if family not in _DRAWS:
        raise ConfigError("family", family, f"unknown terrain family; known: {', '.join(FAMILIES)}")
    rng = np.random.default_rng(seed)
    pinned = dict(fixed)
    params, holes = _DRAWS[family](rng, pinned)
    if pinned:
        name = sorted(pinned)[0]
        raise ConfigError(name, pinned[name], f"is not a parameter of family {family!r}")
    common = {"length": length, "width": width, "resolution": resolution}
    heightmap = _build(family, params, int(seed), common, flat_start)
    if family == "dem":
        empty = np.zeros(heightmap.shape, bool)
        return FamilyTerrain(family, int(seed), params, heightmap, empty, empty, "oracle")
    safe = planar_safe_mask(heightmap, radius, max_slope)
    hole = holes(heightmap) if holes is not None else np.zeros(heightmap.shape, bool)
    return FamilyTerrain(family, int(seed), params, heightmap, safe & ~hole, hole)
