"""Labelled patch sets: patches drawn from terrains (or templates) with their oracle verdicts.

A :class:`PatchSet` keeps, for every patch, where it came from (``source`` name and cell
``(iy, ix)``; templates have cell ``(-1, index)``) so that training and test sets can be proven
disjoint (:func:`check_disjoint`: no shared source cell *and* no identical patch).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError, HexoptError, ModelMismatchError
from hexopt.learning.oracle import OracleConfig, evaluate_patches
from hexopt.terrain.heightmap import HeightMap


@dataclass(frozen=True, eq=False)
class PatchSet:
    """``N`` patches with labels and costs.

    Attributes:
        patches: ``[N, s, s]`` heights [m] (relative to the centre cell).
        labels: ``[N]`` +1 good / −1 bad.
        costs: ``[N]`` continuous cost in [0, 1] (the oracle's; NaN for expert labels).
        sources: ``[N]`` terrain (or template bank) name of each patch.
        cells: ``[N, 2]`` ``(iy, ix)`` of each patch's centre (templates: ``(-1, index)``).
        resolution: Grid spacing [m/cell].

    """

    patches: NDArray[np.float64]
    labels: NDArray[np.int64]
    costs: NDArray[np.float64]
    sources: NDArray[np.str_]
    cells: NDArray[np.int64]
    resolution: float

    def __post_init__(self) -> None:
        n = len(self.patches)
        if not (len(self.labels) == len(self.costs) == len(self.sources) == len(self.cells) == n):
            raise ConfigError("PatchSet", n, "all arrays need one entry per patch")

    def __len__(self) -> int:
        return len(self.patches)

    @property
    def keys(self) -> set[tuple[str, int, int]]:
        """``(source, iy, ix)`` of every patch."""
        return {(str(s), int(c[0]), int(c[1])) for s, c in zip(self.sources, self.cells)}

    def subset(self, index: NDArray) -> PatchSet:
        """Return the patches at ``index``."""
        return PatchSet(
            self.patches[index],
            self.labels[index],
            self.costs[index],
            self.sources[index],
            self.cells[index],
            self.resolution,
        )

    def __add__(self, other: PatchSet) -> PatchSet:
        if not np.isclose(self.resolution, other.resolution):
            raise ModelMismatchError(
                f"patch sets at {self.resolution} and {other.resolution} m/cell cannot be mixed",
                hint="use label files and terrains of one resolution",
            )
        if self.patches.shape[1:] != other.patches.shape[1:]:
            raise ModelMismatchError(
                f"patch sets of {self.patches.shape[1:]} and {other.patches.shape[1:]} patches "
                "cannot be mixed",
                hint="use label files of one patch size",
            )
        return PatchSet(
            np.concatenate([self.patches, other.patches]),
            np.concatenate([self.labels, other.labels]),
            np.concatenate([self.costs, other.costs]),
            np.concatenate([self.sources, other.sources]),
            np.concatenate([self.cells, other.cells]),
            self.resolution,
        )


def label_with_oracle(
    patches: NDArray,
    sources: Sequence[str] | NDArray,
    cells: NDArray,
    resolution: float,
    config: OracleConfig | None = None,
) -> PatchSet:
    """Return a :class:`PatchSet` of ``patches`` with the oracle's labels and costs."""
    verdict = evaluate_patches(patches, resolution, config)
    return PatchSet(
        np.asarray(patches, dtype=np.float64),
        verdict.label,
        verdict.cost,
        np.asarray(sources, dtype=str),
        np.asarray(cells, dtype=np.int64).reshape(-1, 2),
        float(resolution),
    )


def sample_cells(
    heightmap: HeightMap,
    n: int,
    rng: np.random.Generator,
    patch_size: int = 11,
    exclude: set[tuple[int, int]] | None = None,
) -> NDArray[np.int64]:
    """Draw ``n`` distinct cells ``[n, 2]`` ``(iy, ix)`` with whole patches, uniformly.

    The draw is the first ``n`` of a seeded permutation, so a larger ``n`` with the same seed
    extends a smaller one.

    Raises:
        ConfigError: fewer than ``n`` eligible cells.

    """
    from hexopt.features import PatchSpec, patch_valid_mask

    candidates = np.argwhere(patch_valid_mask(heightmap, PatchSpec(size=patch_size)))
    if exclude:
        keep = [(int(a), int(b)) not in exclude for a, b in candidates]
        candidates = candidates[np.asarray(keep, dtype=bool)]
    if n > len(candidates):
        raise ConfigError("n", n, f"only {len(candidates)} cells of {heightmap.name!r} are left")
    # A permutation prefix: the same seed gives the same first cells whatever n (resumable).
    return candidates[rng.permutation(len(candidates))[:n]]


def terrain_patches(
    heightmap: HeightMap,
    cells: NDArray,
    source: str,
    patch_size: int = 11,
    config: OracleConfig | None = None,
) -> PatchSet:
    """Oracle-labelled patches (relative to the centre) of ``heightmap`` at ``cells``."""
    from hexopt.features import PatchSpec, extract_patches

    patches = extract_patches(heightmap, np.asarray(cells), PatchSpec(size=patch_size))
    return label_with_oracle(patches, [source] * len(cells), cells, heightmap.resolution, config)


def template_patches(
    bank_name: str, resolution: float = 0.01, config: OracleConfig | None = None
) -> PatchSet:
    """Return a bank's templates as oracle-labelled patches (the report's template training)."""
    from hexopt.features import template_bank

    bank = template_bank(bank_name)
    cells = np.stack([np.full(len(bank), -1), np.arange(len(bank))], axis=1)
    return label_with_oracle(
        bank.templates, [f"templates{bank_name}"] * len(bank), cells, resolution, config
    )


def check_disjoint(train: PatchSet, test: PatchSet) -> None:
    """Raise :class:`HexoptError` if a test patch is in the training set (by cell or by value).

    Identical patches (flat ground, say) from different cells would also leak a test answer
    into training, so equal height arrays (to 1e-12 m) count as shared too.
    """
    shared = train.keys & test.keys
    if shared:
        raise HexoptError(f"{len(shared)} test patches are in the training set, e.g. {min(shared)}")
    rounded = np.round(train.patches.reshape(len(train), -1), 12)
    seen = {row.tobytes() for row in rounded}
    clash = [
        i
        for i, row in enumerate(np.round(test.patches.reshape(len(test), -1), 12))
        if row.tobytes() in seen
    ]
    if clash:
        raise HexoptError(
            f"{len(clash)} test patches equal a training patch (first: test #{clash[0]})"
        )
