r"""The expert oracle: a physical rule judging a height patch as a foothold for a spherical foot.

The founding report had a human expert label 11 × 11 patches good (+1) or bad (−1). The oracle
replaces the expert by a deterministic, documented rule about a rigid sphere of radius ``r``
(the robot's foot) with Coulomb friction ``μ`` resting on the patch around its centre cell.
Heights between grid points are bilinear (as in :class:`~hexopt.terrain.HeightMap`); the patch is
oversampled bilinearly before the contact geometry is computed.

The rule combines three risks, each dimensionless with 1 at the good/bad boundary:

1. **Slip** (slopes, step edges, domes and peaks). The sphere is lowered onto the terrain at the
   commanded foothold and at 8 placements a distance ``placement_error`` around it (the foot never
   lands exactly where planned). It rests at the lowest height where it touches the surface,

   .. math:: z_c = \max_k \; h_k + \sqrt{r^2 - d_k^2},

   over the surface points ``k`` within horizontal distance ``d_k < r``. The contact normal is the
   mean of the unit normals ``(c - p_k) / r`` of the points touching within ``contact_tolerance``,
   weighted by ``1 − gap_k / contact_tolerance`` (several contacts around the foot, as in a
   groove, cancel sideways; the weights make the normal continuous in the heights). A perturbed
   placement whose normal leans back towards the foothold is self-centring (the foot slides to
   the foothold) and does not count. The foot must hold a force
   inclined by up to ``β = atan(lateral_load_ratio)`` from the vertical (walking loads); with a
   normal at angle ``θ`` from the vertical it stays put if ``tan(θ + β) ≤ μ / friction_safety``.
   The slip risk is the worst ``tan(θ + β) / (μ / friction_safety)`` over the placements.
2. **Stuck** (holes narrower than the foot but deep). The surroundings of the foot are the plane
   fitted (least squares) to the patch points outside the foot's radius. Under the foot's core
   (``d ≤ r/2``) the terrain drops below that plane by ``a`` and below the resting sphere by
   ``g``; the foot bridges a hole it can wedge into when both are large. The stuck risk is
   ``min(a, g) / stuck_depth``.
3. **Peak** (standing on a bump). The sinkage ``s = r − dist(c, plane)`` is how far the sphere
   sits into the surrounding plane (0 on a plane, > 0 in an indentation, < 0 on a bump). The peak
   risk is ``−s / peak_height``.

**Small indentations are preferred**: a sinkage ``0 < s`` holds the foot sideways by geometry, so
the lateral load the friction must carry shrinks to ``β' = atan(ρ · (1 − min(s, d_i) / d_i))``
with ``d_i = indentation_depth`` (for a foot that is not stuck). The risk is
``R = max(slip, stuck, peak)``; the label is bad (−1) iff ``R > 1``; the continuous cost is
``R² / (1 + R²)`` in [0, 1), which is 0.5 exactly at the boundary, so ``cost > 0.5 ⇔ bad``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError, TerrainError

SNAKE_MONSTER_FOOT_RADIUS = 0.0254  # [m], Snake Monster's spherical foot
SNAKE_MONSTER_MU = 0.9  # rubber foot on rock


@dataclass(frozen=True)
class OracleConfig:
    """Parameters of the foothold oracle (lengths in metres).

    Attributes:
        foot_radius: Radius of the spherical foot [m].
        mu: Coulomb friction coefficient of foot on terrain.
        friction_safety: Divisor of ``mu`` giving the usable friction (> 1 leaves a margin).
        lateral_load_ratio: Largest lateral/vertical ratio of the foot force while walking.
        placement_error: Distance [m] of the 8 perturbed placements from the foothold.
        contact_tolerance: Points within this height [m] of touching count as contacts.
        stuck_depth: Depth [m] of a hole under the foot at which the foot is stuck.
        peak_height: Height [m] of the foot above its surroundings at which it is on a peak.
        indentation_depth: Sinkage [m] at which an indentation holds the foot fully sideways.
        oversample: Bilinear oversampling factor of the patch (1 = grid points only).

    """

    foot_radius: float = SNAKE_MONSTER_FOOT_RADIUS
    mu: float = SNAKE_MONSTER_MU
    friction_safety: float = 1.5
    lateral_load_ratio: float = 0.25
    placement_error: float = 0.01
    contact_tolerance: float = 0.001
    stuck_depth: float = 0.01
    peak_height: float = 0.01
    indentation_depth: float = 0.004
    oversample: int = 3

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not np.isfinite(value):
                raise ConfigError(f.name, value, "must be a finite number")
        positive = ("foot_radius", "mu", "contact_tolerance", "stuck_depth", "peak_height")
        for name in (*positive, "indentation_depth"):
            if getattr(self, name) <= 0:
                raise ConfigError(name, getattr(self, name), "must be > 0")
        if self.friction_safety < 1:
            raise ConfigError(
                "friction_safety", self.friction_safety, "must be ≥ 1", hint="1 = no margin"
            )
        if self.lateral_load_ratio < 0 or self.placement_error < 0:
            raise ConfigError(
                "lateral_load_ratio/placement_error",
                (self.lateral_load_ratio, self.placement_error),
                "must be ≥ 0",
            )
        if int(self.oversample) != self.oversample or not 1 <= self.oversample <= 8:
            raise ConfigError("oversample", self.oversample, "must be an integer in 1..8")

    @property
    def usable_mu(self) -> float:
        """Friction coefficient the rule allows itself: ``mu / friction_safety``."""
        return self.mu / self.friction_safety

    @classmethod
    def for_robot(cls, robot: object, **overrides: float) -> OracleConfig:
        """Build the config with ``foot_radius`` and ``mu`` read from a robot description.

        Args:
            robot: An object with ``foot_radius`` [m] and ``mu`` (e.g. ``hexopt.robot`` 's
                ``load_robot("snake_monster")``).
            **overrides: Other fields to set.

        """
        values: dict[str, Any] = {
            "foot_radius": float(robot.foot_radius),  # type: ignore[attr-defined]
            "mu": float(robot.mu),  # type: ignore[attr-defined]
        }
        values.update(overrides)
        return cls(**values)


def robot_oracle_config(robot: Any = "snake_monster", **overrides: float) -> OracleConfig:
    """Oracle settings with the foot radius and μ of a robot description.

    Args:
        robot: A robot name or file for :func:`hexopt.robot.load_robot`, or a loaded robot.
        **overrides: Other :class:`OracleConfig` fields.

    Raises:
        ConfigError: the robot's feet have no radius (point feet: the oracle needs a sphere).
        UnknownRobotError: no such robot.

    """
    if isinstance(robot, str):
        from hexopt.robot import load_robot

        robot = load_robot(robot)
    if not float(robot.foot_radius) > 0:
        raise ConfigError(
            "foot_radius",
            robot.foot_radius,
            f"robot {getattr(robot, 'name', robot)!r} has point feet",
            hint="give the robot a foot sphere, or pass foot_radius explicitly",
        )
    return OracleConfig.for_robot(robot, **overrides)


@dataclass(frozen=True)
class OracleResult:
    """The oracle's verdict on ``N`` patches; every array has shape ``[N]``.

    Attributes:
        cost: Continuous foothold cost in [0, 1) (0.5 at the good/bad boundary).
        label: +1 good, −1 bad.
        slip: Slip risk (1 = at the friction limit).
        stuck: Stuck risk (1 = hole of ``stuck_depth`` under the foot).
        peak: Peak risk (1 = foot ``peak_height`` above its surroundings).
        sinkage: Sinkage of the foot into the surrounding plane [m] (> 0: indentation).

    """

    cost: NDArray[np.float64]
    label: NDArray[np.int64]
    slip: NDArray[np.float64]
    stuck: NDArray[np.float64]
    peak: NDArray[np.float64]
    sinkage: NDArray[np.float64]


@dataclass(frozen=True)
class _Geometry:
    """Precomputed sample points of the oversampled patch (coordinates [m] from the centre)."""

    upsample: NDArray[np.float64]  # [m, s] bilinear interpolation matrix
    xs: NDArray[np.float64]  # [m*m] x of each oversampled point
    ys: NDArray[np.float64]
    placements: NDArray[np.float64]  # [P, 2]
    discs: tuple[tuple[NDArray[np.int64], NDArray[np.float64]], ...]  # per placement: idx, d²
    core: NDArray[np.int64]  # points with d ≤ r/2 of the nominal placement
    plane_fit: NDArray[np.float64]  # [3, n_out]: least-squares plane from outside points
    outside: NDArray[np.int64]


def _upsample_matrix(size: int, factor: int) -> NDArray[np.float64]:
    m = (size - 1) * factor + 1
    t = np.arange(m) / factor
    i0 = np.clip(np.floor(t).astype(int), 0, size - 2)
    frac = t - i0
    matrix = np.zeros((m, size))
    matrix[np.arange(m), i0] = 1.0 - frac
    matrix[np.arange(m), i0 + 1] += frac
    return matrix


@lru_cache(maxsize=16)
def _geometry(size: int, resolution: float, config: OracleConfig) -> _Geometry:
    factor = int(config.oversample)
    upsample = _upsample_matrix(size, factor)
    m = upsample.shape[0]
    step = resolution / factor
    coords = (np.arange(m) - (m - 1) / 2) * step
    ys, xs = (c.ravel() for c in np.meshgrid(coords, coords, indexing="ij"))
    r, e = config.foot_radius, config.placement_error
    angles = np.arange(8) * np.pi / 4
    ring = e * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    placements = np.vstack([[0.0, 0.0], ring]) if e > 0 else np.zeros((1, 2))
    discs = []
    for px, py in placements:
        d2 = (xs - px) ** 2 + (ys - py) ** 2
        idx = np.flatnonzero(d2 < r * r)
        discs.append((idx, d2[idx]))
    d2_centre = xs**2 + ys**2
    core = np.flatnonzero(d2_centre <= (r / 2) ** 2)
    outside = np.flatnonzero(d2_centre > r * r)
    design = np.stack([xs[outside], ys[outside], np.ones(outside.size)], axis=1)
    return _Geometry(
        upsample, xs, ys, placements, tuple(discs), core, np.linalg.pinv(design), outside
    )


def _check_patches(patches: ArrayLike, resolution: float, config: OracleConfig) -> np.ndarray:
    array = np.asarray(patches, dtype=np.float64)
    if array.ndim == 2:
        array = array[None]
    if array.ndim != 3 or array.shape[1] != array.shape[2] or array.shape[1] % 2 == 0:
        raise TerrainError(
            f"patches must be [N, s, s] with odd s, got shape {array.shape}",
            hint="extract square patches centred on a cell (hexopt.features.extract_patches)",
        )
    if not np.all(np.isfinite(array)):
        raise TerrainError("patches contain NaN or infinite heights", hint="use valid cells only")
    if not np.isfinite(resolution) or resolution <= 0:
        raise ConfigError("resolution", resolution, "must be a positive number of m/cell")
    half = (array.shape[1] - 1) / 2 * resolution
    reach = config.foot_radius + config.placement_error
    if reach >= half:
        raise ConfigError(
            "patch size",
            array.shape[1],
            f"the patch reaches {half:.4f} m from its centre but the foot reaches "
            f"{reach:.4f} m (foot_radius + placement_error)",
            hint="use a larger patch or a finer resolution",
        )
    if config.foot_radius < resolution:
        raise ConfigError(
            "resolution",
            resolution,
            f"cells are larger than the foot (radius {config.foot_radius} m): the oracle "
            "cannot resolve the contact",
            hint="resample the terrain finer",
        )
    return array


def _risk_chunk(
    patches: np.ndarray, geo: _Geometry, config: OracleConfig
) -> tuple[np.ndarray, ...]:
    n = patches.shape[0]
    up = np.einsum("ai,nij,bj->nab", geo.upsample, patches, geo.upsample).reshape(n, -1)
    r = config.foot_radius
    # Surroundings: plane z = a x + b y + c fitted to the points outside the foot.
    coef = up[:, geo.outside] @ geo.plane_fit.T  # [n, 3]
    tilt = 1.0 / np.sqrt(1.0 + coef[:, 0] ** 2 + coef[:, 1] ** 2)  # cos of the plane's slope
    slip = np.zeros(n)
    sinkage = np.zeros(n)
    stuck = np.zeros(n)
    for p, ((px, py), (idx, d2)) in enumerate(zip(geo.placements, geo.discs)):
        lift = np.sqrt(r * r - d2)  # height of the sphere centre above a touching point
        touch = up[:, idx] + lift  # [n, k] centre height if the sphere touched point k
        zc = touch.max(axis=1)
        weight = np.clip(1.0 - (zc[:, None] - touch) / config.contact_tolerance, 0.0, None)
        nx = (weight * (px - geo.xs[idx])).sum(axis=1)
        ny = (weight * (py - geo.ys[idx])).sum(axis=1)
        nz = (weight * (zc[:, None] - up[:, idx])).sum(axis=1)
        tan_theta = np.hypot(nx, ny) / np.maximum(nz, 1e-12)
        if p == 0:
            sinkage = r - (zc - coef[:, 2]) * tilt
            below_plane = (coef[:, 2:3] + geo.xs[geo.core] * coef[:, :1]) + (
                geo.ys[geo.core] * coef[:, 1:2]
            )
            depth_a = (below_plane - up[:, geo.core]).max(axis=1)
            lower = zc[:, None] - np.sqrt(r * r - geo.xs[geo.core] ** 2 - geo.ys[geo.core] ** 2)
            depth_g = (lower - up[:, geo.core]).max(axis=1)
            stuck = np.clip(np.minimum(depth_a, depth_g), 0.0, None) / config.stuck_depth
            hold = np.clip(sinkage / config.indentation_depth, 0.0, 1.0) * (stuck <= 1.0)
            beta = np.arctan(config.lateral_load_ratio * (1.0 - hold))
        theta = np.arctan(tan_theta)
        if p > 0:
            # A perturbed foot pushed back towards the foothold slides there: self-centring.
            back = nx * px + ny * py < -0.5 * np.hypot(nx, ny) * np.hypot(px, py)
            theta = np.where(back, 0.0, theta)
        required = np.tan(np.minimum(theta + beta, np.pi / 2 - 1e-6))
        slip = np.maximum(slip, required / config.usable_mu)
    peak = np.clip(-sinkage, 0.0, None) / config.peak_height
    return slip, stuck, peak, sinkage


def evaluate_patches(
    patches: ArrayLike,
    resolution: float,
    config: OracleConfig | None = None,
    *,
    chunk: int = 2048,
) -> OracleResult:
    """Judge ``N`` height patches as footholds for the spherical foot.

    Args:
        patches: ``[N, s, s]`` (or one ``[s, s]``) heights [m] around the foothold cell at the
            centre; absolute or relative heights give the same answer.
        resolution: Grid spacing of the patches [m/cell].
        config: Oracle parameters (default: :class:`OracleConfig`, Snake Monster's foot).
        chunk: Patches processed at once (bounds memory).

    Returns:
        The cost, label and the three risks of every patch.

    Raises:
        TerrainError: the patches are not square with a centre cell, or not finite.
        ConfigError: the patch is too small for the foot, or its cells larger than the foot.

    """
    config = config or OracleConfig()
    array = _check_patches(patches, float(resolution), config)
    geo = _geometry(array.shape[1], float(resolution), config)
    parts = [
        _risk_chunk(array[i : i + chunk], geo, config) for i in range(0, array.shape[0], chunk)
    ]
    slip, stuck, peak, sinkage = (np.concatenate(p) for p in zip(*parts))
    risk = np.maximum(np.maximum(slip, stuck), peak)
    cost = risk**2 / (1.0 + risk**2)
    label = np.where(risk > 1.0, -1, 1).astype(np.int64)
    return OracleResult(cost, label, slip, stuck, peak, sinkage)


def oracle_cost(
    patches: ArrayLike, resolution: float, config: OracleConfig | None = None
) -> np.ndarray:
    """Continuous oracle cost ``[N]`` in [0, 1) of ``patches``; see :func:`evaluate_patches`."""
    return evaluate_patches(patches, resolution, config).cost


def oracle_labels(
    patches: ArrayLike, resolution: float, config: OracleConfig | None = None
) -> np.ndarray:
    """Oracle labels ``[N]``: +1 good, −1 bad; see :func:`evaluate_patches`."""
    return evaluate_patches(patches, resolution, config).label
