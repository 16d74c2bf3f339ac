"""The foothold cost map: a model's cost at every cell of a height map.

``cost[iy, ix]`` ∈ [0, 1] (1 = worst) is the cost of placing a foot at grid point ``(iy, ix)``
of the terrain (same grid, same origin). Cells within half a patch of the map edge have no
whole patch: they are invalid (``valid`` False) and cost 1.0. File format (``costmap.npz``):
``cost [ny, nx]``, ``valid [ny, nx]``, ``heights [ny, nx]``, ``resolution``, ``origin [2]``,
``model_name``, written atomically.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError, InputFileError
from hexopt.io.atomic import write_npz_atomic
from hexopt.learning.model import FootholdModel, L1LogisticModel, oracle_model
from hexopt.learning.model_io import SHIPPED_MODELS, load_default_model, load_model
from hexopt.learning.oracle import OracleConfig
from hexopt.progress import progress_bar
from hexopt.terrain.heightmap import HeightMap

INVALID_COST = 1.0
PROGRESS_CELLS = 1_000_000  # maps at least this large show a progress bar


@dataclass(frozen=True, eq=False)
class CostMap:
    """Foothold costs on the grid of a height map.

    Attributes:
        terrain: The height map the costs belong to.
        cost: ``[ny, nx]`` cost in [0, 1] (1 = worst), 1.0 where not ``valid``.
        valid: ``[ny, nx]`` cells with a whole patch around them.
        model_name: The model that made the costs.

    """

    terrain: HeightMap
    cost: NDArray[np.float64]
    valid: NDArray[np.bool_]
    model_name: str

    def __post_init__(self) -> None:
        cost = np.array(self.cost, dtype=np.float64)
        valid = np.array(self.valid, dtype=bool)
        if cost.shape != self.terrain.shape or valid.shape != self.terrain.shape:
            raise ConfigError(
                "cost/valid",
                (cost.shape, valid.shape),
                f"must have the terrain's shape {self.terrain.shape}",
            )
        if not np.all(np.isfinite(cost)) or cost.min() < 0 or cost.max() > 1:
            raise ConfigError("cost", "out of range", "costs must be finite and in [0, 1]")
        cost.setflags(write=False)
        valid.setflags(write=False)
        object.__setattr__(self, "cost", cost)
        object.__setattr__(self, "valid", valid)

    def cost_at(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Cost at world ``(x, y)`` [m], from the nearest cell (scalars or arrays).

        Raises:
            OutOfMapError: a point is outside the map.

        """
        iy, ix = self.terrain.cell_of(x, y)
        return self.cost[iy, ix]

    def valid_at(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.bool_]:
        """Whether the nearest cell of world ``(x, y)`` [m] has a valid cost."""
        iy, ix = self.terrain.cell_of(x, y)
        return self.valid[iy, ix]

    def save(self, path: str | Path) -> Path:
        """Write ``costmap.npz`` (see the module doc) atomically."""
        return write_npz_atomic(
            path,
            cost=self.cost,
            valid=self.valid,
            heights=self.terrain.heights,
            resolution=np.float64(self.terrain.resolution),
            origin=np.asarray(self.terrain.origin, dtype=np.float64),
            model_name=np.str_(self.model_name),
            terrain_name=np.str_(self.terrain.name),
        )

    @classmethod
    def load(cls, path: str | Path) -> CostMap:
        """Read a file written by :meth:`save`.

        Raises:
            InputFileError: missing file or missing arrays.

        """
        source = Path(path)
        if not source.is_file():
            raise InputFileError(source, "cost map file not found")
        try:
            with np.load(source, allow_pickle=False) as data:
                terrain = HeightMap(
                    data["heights"],
                    float(data["resolution"]),
                    tuple(data["origin"]),
                    str(data["terrain_name"]) if "terrain_name" in data else "",
                )
                return cls(terrain, data["cost"], data["valid"], str(data["model_name"]))
        except (KeyError, ValueError, OSError) as exc:
            raise InputFileError(source, f"not a hexopt cost map: {exc}") from exc


def resolve_model(
    model: FootholdModel | str | Path | None,
    heightmap: HeightMap,
    oracle_config: OracleConfig | None = None,
) -> FootholdModel:
    """``None``/``"default"``, ``"oracle"``, a shipped name (``"rl"``), or a model path.

    A shipped name is a key of :data:`~hexopt.learning.model_io.SHIPPED_MODELS`.
    """
    if model is None or (isinstance(model, str) and model == "default"):
        return load_default_model()
    if isinstance(model, str) and model == "oracle":
        return oracle_model(heightmap.resolution, oracle_config)
    if isinstance(model, str) and model in SHIPPED_MODELS:
        return load_model(SHIPPED_MODELS[model])
    if isinstance(model, str | Path):
        return load_model(model)
    if isinstance(model, FootholdModel):
        return model
    raise ConfigError("model", model, "expected None, 'oracle', a model file or a FootholdModel")


def _linear_costs(
    model: L1LogisticModel, heightmap: HeightMap, out: NDArray, progress: Any
) -> None:
    from hexopt.features import feature_bands

    spec = model.spec
    bands = feature_bands(
        heightmap, spec.template_bank(), spec.bandwidth, spec.patch_spec(), progress=progress
    )
    for rows, block in bands:
        out[rows] = model.cost_from_inputs(block.astype(np.float64))


def _robust_costs(model: L1LogisticModel, heightmap: HeightMap, out: NDArray) -> None:
    """Costs of a robust-feature L1-LR, from feature maps of bands of rows (with a halo)."""
    from hexopt.features.robust import robust_feature_map

    spec = model.spec
    bank, half = spec.template_bank(), spec.patch_size // 2
    heights, (ny, nx) = heightmap.heights, heightmap.shape
    rows = max(1, 100_000 // nx)
    for r0 in range(0, ny, rows):
        r1 = min(ny, r0 + rows)
        lo, hi = max(0, r0 - half), min(ny, r1 + half)
        features = robust_feature_map(
            heights[lo:hi], bank, spec.bandwidth, float(spec.clip), int(spec.stride),  # type: ignore[arg-type]
            heightmap.resolution,
        )  # fmt: skip
        block = features[r0 - lo : r0 - lo + (r1 - r0)]
        out[r0:r1] = model.cost_from_inputs(block.reshape(-1, block.shape[-1])).reshape(r1 - r0, nx)


def _patch_costs(
    model: FootholdModel, heightmap: HeightMap, valid: NDArray, out: NDArray, progress: bool
) -> None:
    from hexopt.features import extract_patches

    spec = model.spec.patch_spec()
    rows = np.flatnonzero(valid.any(axis=1))
    cols = np.flatnonzero(valid.any(axis=0))
    band = max(1, 20_000 // max(1, cols.size))
    starts = range(0, rows.size, band)
    for start in progress_bar(
        starts, desc=f"cost map ({model.name})", disable=not progress, unit="band"
    ):
        band_rows = rows[start : start + band]
        iy, ix = np.meshgrid(band_rows, cols, indexing="ij")
        cells = np.stack([iy.ravel(), ix.ravel()], axis=1)
        costs = model.cost(extract_patches(heightmap, cells, spec))
        out[iy.ravel(), ix.ravel()] = costs


def compute_costmap(
    heightmap: HeightMap,
    model: FootholdModel | str | Path | None = None,
    *,
    progress: bool | None = None,
    oracle_config: OracleConfig | None = None,
) -> CostMap:
    """Return the foothold cost of every cell of ``heightmap``.

    Args:
        heightmap: The terrain.
        model: ``None`` (the shipped default L1-LR), ``"oracle"`` (the oracle's cost), a
            :class:`FootholdModel`, or the path of a model file.
        progress: Show a progress bar (default: for maps of at least a million cells).
        oracle_config: Oracle settings for ``model="oracle"`` (default: Snake Monster's foot;
            :func:`~hexopt.learning.oracle.robot_oracle_config` reads another robot's).

    Returns:
        The cost map (invalid cells cost 1.0).

    Raises:
        ModelMismatchError: the map's resolution is not the model's training resolution.
        TerrainError: the map is smaller than a patch.
        InputFileError: a model file is missing or unreadable.

    """
    from hexopt.features import patch_valid_mask
    from hexopt.features.patches import check_map_fits

    resolved = resolve_model(model, heightmap, oracle_config)
    resolved.check_terrain(heightmap)
    spec = resolved.spec.patch_spec()
    check_map_fits(heightmap, spec)
    valid = patch_valid_mask(heightmap, spec)
    show = heightmap.ny * heightmap.nx >= PROGRESS_CELLS if progress is None else progress
    cost = np.full(heightmap.shape, INVALID_COST)
    if isinstance(resolved, L1LogisticModel) and resolved.spec.kind == "templates":
        _linear_costs(resolved, heightmap, cost, show)
    elif isinstance(resolved, L1LogisticModel) and resolved.spec.kind == "robust":
        _robust_costs(resolved, heightmap, cost)
    else:
        _patch_costs(resolved, heightmap, valid, cost, show)
    cost[~valid] = INVALID_COST
    return CostMap(heightmap, np.clip(cost, 0.0, 1.0), valid, resolved.name)
