"""The terrains of the RL learner: what it trains on, what it tunes on, what it is tested on.

Every terrain is a procedural family of :mod:`hexopt.terrain.families` (its ranges, its exact
``safe`` / ``hole`` truth), drawn by a family name and a seed. Three disjoint seed ranges:

- **training** (:func:`training_terrain`): the episodes' terrains, seeds in ``[0, 2³¹)``
  drawn by the learner from ``default_rng([seed, episode])``, over the family's whole range;
- **tuning** (:func:`tuning_terrain`): seeds from :data:`TUNING_SEED` — where the cost's
  calibration is chosen (:mod:`.calibration`) and the experiment's forest is trained;
- **held-out** (:func:`held_out_terrain`): seeds from :data:`HELD_OUT_SEED` — only ever
  measured, never used to choose anything.

Tuning and held-out maps of ``stones`` and ``trench`` are drawn in issue 12's target ranges
(:data:`TARGET_SIZES`: stones of side ≥ 9 cm, trenches ≤ 12 cm wide; the other parameters
over the family's range); the other families over their whole range. Both tuning and
held-out seeds lie above every training seed, so no map is in two sets.
"""

from __future__ import annotations

import numpy as np

from hexopt.errors import ConfigError
from hexopt.terrain.families import FAMILIES, FamilyTerrain, make_family

#: First seed of the tuning maps (above every training seed, below every held-out one).
TUNING_SEED = 2**31 + 100_000
#: First seed of the held-out maps.
HELD_OUT_SEED = 2**31 + 900_000
#: Issue 12's target ranges of the tuning and held-out maps: family → (parameter, low, high).
TARGET_SIZES: dict[str, tuple[str, float, float]] = {
    "stones": ("stone_size", 0.09, 0.16),
    "trench": ("gap_width", 0.04, 0.12),
}


def check_families(names: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Return ``names`` if every one is a family of :mod:`hexopt.terrain.families`.

    Raises:
        ConfigError: an unknown or empty list of families.

    """
    unknown = [n for n in names if n not in FAMILIES]
    if unknown or not names:
        raise ConfigError(
            "terrains", ",".join(names), f"families must be among {', '.join(FAMILIES)}"
        )
    return tuple(names)


def training_terrain(family: str, seed: int, resolution: float = 0.01) -> FamilyTerrain:
    """A training map: ``family`` over its whole range, drawn with ``seed`` (< 2³¹).

    Raises:
        ConfigError: unknown family, or a seed outside the training range.

    """
    check_families([family])
    if not 0 <= seed < 2**31:
        raise ConfigError("seed", seed, "training seeds lie in [0, 2**31)")
    return make_family(family, int(seed), resolution=resolution)


def _target_terrain(family: str, seed: int, resolution: float) -> FamilyTerrain:
    check_families([family])
    pinned = {}
    if family in TARGET_SIZES:
        name, low, high = TARGET_SIZES[family]
        pinned[name] = float(np.random.default_rng([seed, 12]).uniform(low, high))
    return make_family(family, int(seed), resolution=resolution, **pinned)


def tuning_terrain(family: str, k: int, resolution: float = 0.01) -> FamilyTerrain:
    """The ``k``-th tuning map of ``family`` (target ranges for stones and trenches)."""
    return _target_terrain(family, TUNING_SEED + int(k), resolution)


def held_out_terrain(family: str, k: int, resolution: float = 0.01) -> FamilyTerrain:
    """The ``k``-th held-out map of ``family`` (target ranges for stones and trenches)."""
    return _target_terrain(family, HELD_OUT_SEED + int(k), resolution)
