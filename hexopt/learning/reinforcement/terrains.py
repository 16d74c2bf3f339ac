"""Random training terrains of the RL learner: a family name and a seed → a height map.

Each family draws the parameters of a generator of :mod:`hexopt.terrain.generators` from the
seed (lengths in metres, ``U`` uniform); every map has a level start square around (0, 0)
where the robot stands, and runs along +x:

- ``stones``: stones of side U(0.08, 0.14), gaps U(0.02, 0.05), drops U(0.10, 0.25);
- ``trench``: one trench from x ∈ U(0.5, 0.65), width U(0.04, 0.14), depth U(0.15, 0.30);
- ``rubble``: U(30, 80) rocks of heights U(0.02, 0.06) and sizes U(0.06, 0.15);
- ``blocks``: square blocks of side U(0.1, 0.25), heights up to U(0.02, 0.06);
- ``stairs``: risers U(0.02, 0.05), treads U(0.15, 0.3);
- ``flat``: level ground.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hexopt.errors import ConfigError
from hexopt.terrain import generators
from hexopt.terrain.heightmap import HeightMap

FAMILIES = ("stones", "trench", "rubble", "blocks", "stairs", "flat")
#: Size of every training map [m]: x from −0.5 m, y centred on 0.
LENGTH, WIDTH = 2.0, 1.2
FLAT_START = 0.45  # [m] half-side of the level start square


def check_families(names: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Return ``names`` if every one is a known family.

    Raises:
        ConfigError: an unknown or empty list of families.

    """
    unknown = [n for n in names if n not in FAMILIES]
    if unknown or not names:
        raise ConfigError(
            "terrains", ",".join(names), f"families must be among {', '.join(FAMILIES)}"
        )
    return tuple(names)


def draw_terrain(
    family: str,
    seed: int,
    resolution: float = 0.01,
    *,
    size_range: tuple[float, float] | None = None,
) -> HeightMap:
    """A random terrain of ``family`` drawn with ``seed`` (module doc).

    Args:
        family: One of :data:`FAMILIES`.
        seed: Seed of the parameters and the map.
        resolution: Grid spacing [m/cell].
        size_range: Range [m] of the stone side (``stones``) or trench width (``trench``)
            instead of the module doc's (e.g. the held-out tests' stones ≥ 9 cm).

    Raises:
        ConfigError: unknown family.

    """
    check_families([family])
    rng = np.random.default_rng(seed)
    common: dict[str, Any] = {"length": LENGTH, "width": WIDTH, "resolution": resolution}
    common["origin"] = (-0.5, -WIDTH / 2)
    start: dict[str, Any] = {"flat_start": FLAT_START}
    if family == "stones":
        size = rng.uniform(*(size_range or (0.08, 0.14)))
        return generators.stepping_stones(
            **common, **start, stone_size=size, spacing=size + rng.uniform(0.02, 0.05),
            depth=rng.uniform(0.10, 0.25), jitter=0.005, seed=int(seed),
        )  # fmt: skip
    if family == "trench":
        start_x = rng.uniform(0.5, 0.65)  # draw order: start, width, depth
        width = rng.uniform(*(size_range or (0.04, 0.14)))
        return generators.gap(
            **common, start_x=start_x, gap_width=width, depth=rng.uniform(0.15, 0.30)
        )
    if family == "rubble":
        return generators.rubble(
            **common, **start, n_rocks=int(rng.integers(30, 80)),
            rock_height=rng.uniform(0.02, 0.06), rock_size=rng.uniform(0.06, 0.15),
            seed=int(seed),
        )  # fmt: skip
    if family == "blocks":
        return generators.steps(
            **common, **start, height=rng.uniform(0.02, 0.06),
            block_size=rng.uniform(0.1, 0.25), seed=int(seed),
        )  # fmt: skip
    if family == "stairs":
        return generators.stairs(
            **common, riser=rng.uniform(0.02, 0.05), tread=rng.uniform(0.15, 0.3),
            start_x=FLAT_START, n_steps=5,
        )  # fmt: skip
    return generators.flat(**common)
