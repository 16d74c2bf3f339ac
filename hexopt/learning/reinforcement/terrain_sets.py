"""The terrains of the RL learner: what it trains on, what it tunes on, what it is tested on.

Every terrain is a procedural family of :mod:`hexopt.terrain.families` (its ranges, its exact
``safe`` / ``hole`` truth), drawn by a family name and a seed. Three disjoint seed ranges:

- **training** (:func:`training_terrain`): the episodes' terrains, seeds in ``[0, 2³¹)``
  drawn by the learner from ``default_rng([seed, episode])``, over the family's whole range;
- **tuning** (:func:`evaluation_terrain` with ``seed_set="tuning"``): seeds from
  :data:`TUNING_SEED` — where the cost's calibration is chosen (:mod:`.calibration`) and the
  experiment's forest is trained;
- **held-out** (``seed_set="held-out"``): seeds from :data:`HELD_OUT_SEED` — only ever
  measured, never used to choose anything.

Tuning and held-out maps come in two kinds (:data:`KINDS`):

- ``"target"`` — issue 12's target, as issue 10's benchmark defines it (``hexopt bench
  terrains``' done-when levels): stones of side U(0.09, 0.16) m with 20 % missing, 3.5 cm
  gaps, 18 cm drops; trenches U(0.04, 0.12) m wide; other parameters over the family's range;
- ``"family"`` — the same sizes, every other parameter over the family's whole range
  (stones: up to 40 % missing, 2–6 cm gaps, 10–25 cm drops). A floor where stones are missing
  is wider than any foothold patch: the middle of it looks like flat ground to every patch
  cost (the oracle's too), so no patch cost rejects all of its hole cells.

Other families are drawn over their whole range in both kinds. Tuning and held-out seeds lie
above every training seed, so no map is in two sets.
"""

from __future__ import annotations

import numpy as np

from hexopt.errors import ConfigError
from hexopt.terrain.families import FAMILIES, FamilyTerrain, make_family

#: First seed of the tuning maps (above every training seed, below every held-out one).
TUNING_SEED = 2**31 + 100_000
#: First seed of the held-out maps.
HELD_OUT_SEED = 2**31 + 900_000
#: The sets of evaluation maps by name, with their first seeds.
SEED_SETS = {"tuning": TUNING_SEED, "held-out": HELD_OUT_SEED}
#: Kinds of tuning and held-out maps (module doc).
KINDS = ("target", "family")
#: Sizes drawn in both kinds: family → (parameter, low, high) [m].
TARGET_SIZES: dict[str, tuple[str, float, float]] = {
    "stones": ("stone_size", 0.09, 0.16),
    "trench": ("gap_width", 0.04, 0.12),
}
#: Parameters pinned in the ``"target"`` kind (``hexopt bench terrains``' done-when levels).
TARGET_PINNED: dict[str, dict[str, float]] = {
    "stones": {"missing": 0.2, "gap": 0.035, "depth": 0.18},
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


def evaluation_terrain(
    family: str, k: int, seed_set: str, resolution: float = 0.01, kind: str = "target"
) -> FamilyTerrain:
    """The ``k``-th map of ``family`` of ``kind`` in ``seed_set`` (module doc).

    Args:
        family: A family of :mod:`hexopt.terrain.families`.
        k: Index of the map in its set (its seed is the set's first seed + ``k``).
        seed_set: ``"tuning"`` (seeds from :data:`TUNING_SEED`) or ``"held-out"`` (from
            :data:`HELD_OUT_SEED`), :data:`SEED_SETS`.
        resolution: Grid spacing [m/cell].
        kind: ``"target"`` or ``"family"`` (:data:`KINDS`).

    Raises:
        ConfigError: unknown family, seed set or kind.

    """
    check_families([family])
    if seed_set not in SEED_SETS:
        raise ConfigError("seed_set", seed_set, f"must be one of {', '.join(SEED_SETS)}")
    if kind not in KINDS:
        raise ConfigError("kind", kind, f"must be one of {', '.join(KINDS)}")
    seed = SEED_SETS[seed_set] + int(k)
    pinned = dict(TARGET_PINNED.get(family, {})) if kind == "target" else {}
    if family in TARGET_SIZES:
        name, low, high = TARGET_SIZES[family]
        pinned[name] = float(np.random.default_rng([seed, 12]).uniform(low, high))
    return make_family(family, seed, resolution=resolution, **pinned)
