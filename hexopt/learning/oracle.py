r"""The expert oracle: can the robot's foot stand with its centre at this cell?

The founding report had a human expert label 11 × 11 patches good (+1) or bad (−1). The oracle
replaces the expert by a deterministic, documented rule about the robot's **foot**: a rigid
sphere of radius ``r`` with Coulomb friction ``μ`` (both from the robot description, see
:func:`robot_oracle_config`), commanded to land with its centre above the patch's centre cell
but landing anywhere within the **placement error** ``e`` of it (default 1 cm, configurable:
``OracleConfig(placement_error=...)``). Heights between grid points are bilinear (as in
:class:`~hexopt.terrain.HeightMap`); the patch is oversampled bilinearly first.

The foot is judged at the commanded placement and at 8 placements a distance ``e`` around it.
At each, the sphere is lowered onto the terrain and rests at the lowest height where it touches,

.. math:: z_c = \max_k \; h_k + \sqrt{r^2 - d_k^2},

over the surface points ``k`` within horizontal distance ``d_k < r``. The contact normal ``n``
is the mean of the unit normals ``(c - p_k) / r`` of the points touching within
``contact_tolerance``, weighted by ``1 − gap_k / contact_tolerance``. Three risks follow, each
dimensionless with 1 at the good/bad boundary:

1. **Slip** (slopes, edges, domes). The foot must hold a force inclined by up to
   ``β = atan(lateral_load_ratio)`` from the vertical (walking loads); with a normal at angle
   ``θ`` from the vertical it stays put if ``tan(θ + β) ≤ μ / friction_safety``. A perturbed
   placement whose normal leans back towards the commanded one is self-centring (the foot
   slides there) and does not count. Risk: the worst ``tan(θ + β) / (μ / friction_safety)``.
2. **Unsupported** (stone edges, slits between stones, peaks). Under the foot's core (points
   within ``r / 2`` of each placement) the ground must stay within ``support_depth`` of the
   foot's sole, the plane through the contact point ``c − r n`` normal to ``n``: a foot whose
   core hangs over a drop is on an edge, bridges a slit narrower than the foot, or balances on
   a peak. Risk: the largest drop below the sole over all placements, per ``support_depth``. A
   foot centred a distance ``s`` inside a stone edge is unsupported when
   ``s < e + r / 2`` (≈ 2.3 cm for the Snake Monster), so a stone edge within the margin is bad
   while a plateau wider than ``2 (e + r / 2)`` has good cells.
3. **Rim** (floors of holes and trenches the leg cannot reach). The leg comes down to the foot
   inside a cone about the vertical through the sphere's centre, of half-angle
   ``shank_angle`` and radius ``r`` at the centre: ground higher than
   ``z_c + (d − r) / tan(shank_angle)`` at horizontal distance ``d`` (up to
   ``clearance_radius``) is in the way. The ground around is cut into 8 sectors of 45°; the
   floor of a hole or trench is walled in on two opposite sides, so the risk is the largest
   intrusion found in both of two opposite sectors, per ``rim_tolerance``. A wall on one side
   only (the foot of a stair riser) leaves the leg a way in and does not count. The rule sees
   as far as the patch reaches: 31 × 31 patches at 1 cm (the default model's) see walls up to
   15 cm away (trenches up to 30 cm wide, the pit of a missing stone), 11 × 11 ones only up
   to 5 cm (trenches up to about 10 cm).

The risk is ``R = max(slip, unsupported, rim)``; the label is bad (−1) iff ``R > 1``; the
continuous cost is ``R² / (1 + R²)`` in [0, 1), which is 0.5 exactly at the boundary, so
``cost > 0.5 ⇔ bad``. Absolute or relative patch heights give the same answer.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError, TerrainError

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

SNAKE_MONSTER_FOOT_RADIUS = 0.0254  # [m], Snake Monster's spherical foot
SNAKE_MONSTER_MU = 0.9  # rubber foot on rock
N_SECTORS = 8  # sectors of the rim test (opposite pairs: s and s + 4)


@dataclass(frozen=True)
class OracleConfig:
    """Parameters of the foothold oracle (lengths in metres, angles in radians).

    Attributes:
        foot_radius: Radius of the spherical foot [m] (robot description).
        mu: Coulomb friction coefficient of foot on terrain (robot description).
        friction_safety: Divisor of ``mu`` giving the usable friction (> 1 leaves a margin).
        lateral_load_ratio: Largest lateral/vertical ratio of the foot force while walking.
        placement_error: Distance [m] from the commanded foothold within which the foot may
            land (the 8 perturbed placements); 0 judges the commanded placement only.
        contact_tolerance: Points within this height [m] of touching count as contacts.
        support_depth: Largest drop [m] of the ground below the foot's sole under its core.
        shank_angle: Half-angle [rad] from the vertical of the cone the leg comes down in.
        rim_tolerance: Intrusion [m] of the ground into that cone, on two opposite sides, at
            which the foot is in a hole the leg cannot reach.
        clearance_radius: How far [m] from the foot the rim test looks (within the patch).
        oversample: Bilinear oversampling factor of the patch (1 = grid points only).

    """

    foot_radius: float = SNAKE_MONSTER_FOOT_RADIUS
    mu: float = SNAKE_MONSTER_MU
    friction_safety: float = 1.5
    lateral_load_ratio: float = 0.25
    placement_error: float = 0.01
    contact_tolerance: float = 0.001
    support_depth: float = 0.01
    shank_angle: float = 0.87
    rim_tolerance: float = 0.01
    clearance_radius: float = 0.15
    oversample: int = 3

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not np.isfinite(value):
                raise ConfigError(f.name, value, "must be a finite number")
        positive = ("foot_radius", "mu", "contact_tolerance", "support_depth", "rim_tolerance")
        for name in (*positive, "clearance_radius"):
            if getattr(self, name) <= 0:
                raise ConfigError(name, getattr(self, name), "must be > 0")
        if not 0 < self.shank_angle < np.pi / 2:
            raise ConfigError("shank_angle", self.shank_angle, "must be in (0, π/2) rad")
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

    @property
    def max_slope(self) -> float:
        """Steepest plane [rad] a foot stands on: ``atan(usable_mu) − atan(lateral_load_ratio)``."""
        return float(np.arctan(self.usable_mu) - np.arctan(self.lateral_load_ratio))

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


def robot_oracle_config(robot: Robot | str = "snake_monster", **overrides: float) -> OracleConfig:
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
        unsupported: Support risk (1 = ground ``support_depth`` below the sole).
        rim: Rim risk (1 = ground ``rim_tolerance`` inside the leg's cone on opposite sides).

    """

    cost: NDArray[np.float64]
    label: NDArray[np.int64]
    slip: NDArray[np.float64]
    unsupported: NDArray[np.float64]
    rim: NDArray[np.float64]


@dataclass(frozen=True)
class _Geometry:
    """Precomputed sample points of the oversampled patch (coordinates [m] from the centre)."""

    upsample: NDArray[np.float64]  # [m, s] bilinear interpolation matrix
    xs: NDArray[np.float64]  # [m*m] x of each oversampled point
    ys: NDArray[np.float64]
    placements: NDArray[np.float64]  # [P, 2]
    discs: tuple[tuple[NDArray[np.int64], NDArray[np.float64]], ...]  # per placement: idx, d²
    cores: tuple[NDArray[np.int64], ...]  # per placement: points within r/2
    rim_sectors: tuple[NDArray[np.int64], ...]  # per sector: grid cells with r < d ≤ clearance
    rim_rise: tuple[NDArray[np.float64], ...]  # per sector: cone height above the centre there


def _upsample_matrix(size: int, factor: int) -> NDArray[np.float64]:
    m = (size - 1) * factor + 1
    t = np.arange(m) / factor
    i0 = np.clip(np.floor(t).astype(int), 0, size - 2)
    frac = t - i0
    matrix = np.zeros((m, size))
    matrix[np.arange(m), i0] = 1.0 - frac
    matrix[np.arange(m), i0 + 1] += frac
    return matrix


def _contact_side(size: int, resolution: float, config: OracleConfig) -> int:
    """Side [cells] of the centre crop holding every point the foot can touch."""
    reach = int(np.ceil((config.foot_radius + config.placement_error) / resolution)) + 1
    return min(size, 2 * reach + 1)


@lru_cache(maxsize=16)
def _geometry(size: int, resolution: float, config: OracleConfig) -> _Geometry:
    factor = int(config.oversample)
    upsample = _upsample_matrix(_contact_side(size, resolution, config), factor)
    m = upsample.shape[0]
    step = resolution / factor
    coords = (np.arange(m) - (m - 1) / 2) * step
    ys, xs = (c.ravel() for c in np.meshgrid(coords, coords, indexing="ij"))
    r, e = config.foot_radius, config.placement_error
    angles = np.arange(8) * np.pi / 4
    ring = e * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    placements = np.vstack([[0.0, 0.0], ring]) if e > 0 else np.zeros((1, 2))
    discs, cores = [], []
    for px, py in placements:
        d2 = (xs - px) ** 2 + (ys - py) ** 2
        idx = np.flatnonzero(d2 < r * r)
        discs.append((idx, d2[idx]))
        cores.append(np.flatnonzero(d2 <= (r / 2) ** 2))
    # The rim test runs on the grid points themselves (no oversampling needed for walls).
    grid = (np.arange(size) - size // 2) * resolution
    gy, gx = (c.ravel() for c in np.meshgrid(grid, grid, indexing="ij"))
    d_grid = np.hypot(gx, gy)
    sector = np.round(np.arctan2(gy, gx) / (2 * np.pi / N_SECTORS)).astype(int) % N_SECTORS
    around = (d_grid > r) & (d_grid <= config.clearance_radius)
    sectors = tuple(np.flatnonzero(around & (sector == s)) for s in range(N_SECTORS))
    rises = tuple((d_grid[idx] - r) / np.tan(config.shank_angle) for idx in sectors)
    return _Geometry(upsample, xs, ys, placements, tuple(discs), tuple(cores), sectors, rises)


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


def _rest(
    up: np.ndarray, geo: _Geometry, p: int, r: float, tolerance: float
) -> tuple[np.ndarray, ...]:
    """Resting height ``z_c`` [n] and unnormalised contact normal of placement ``p``."""
    (px, py), (idx, d2) = geo.placements[p], geo.discs[p]
    touch = up[:, idx] + np.sqrt(r * r - d2)  # centre height if the sphere touched point k
    zc = touch.max(axis=1)
    weight = np.clip(1.0 - (zc[:, None] - touch) / tolerance, 0.0, None)
    nx = (weight * (px - geo.xs[idx])).sum(axis=1)
    ny = (weight * (py - geo.ys[idx])).sum(axis=1)
    nz = (weight * (zc[:, None] - up[:, idx])).sum(axis=1)
    return zc, nx, ny, nz


def _risk_chunk(
    patches: np.ndarray, geo: _Geometry, config: OracleConfig
) -> tuple[np.ndarray, ...]:
    n, size = patches.shape[0], patches.shape[1]
    side, c = geo.upsample.shape[1], size // 2
    crop = patches[:, c - side // 2 : c + side // 2 + 1, c - side // 2 : c + side // 2 + 1]
    up = (geo.upsample @ crop @ geo.upsample.T).reshape(n, -1)
    r = config.foot_radius
    beta = np.arctan(config.lateral_load_ratio)
    slip, drop = np.zeros(n), np.full(n, -np.inf)
    centre_height = np.zeros(n)
    for p, (px, py) in enumerate(geo.placements):
        zc, nx, ny, nz = _rest(up, geo, p, r, config.contact_tolerance)
        norm = np.sqrt(nx * nx + ny * ny + nz * nz)
        ux, uy, uz = nx / norm, ny / norm, np.maximum(nz / norm, 1e-9)
        theta = np.arctan(np.hypot(nx, ny) / np.maximum(nz, 1e-12))
        if p == 0:
            centre_height = zc
        else:
            # A perturbed foot pushed back towards the foothold slides there: self-centring.
            back = nx * px + ny * py < -0.5 * np.hypot(nx, ny) * np.hypot(px, py)
            theta = np.where(back, 0.0, theta)
        required = np.tan(np.minimum(theta + beta, np.pi / 2 - 1e-6))
        slip = np.maximum(slip, required / config.usable_mu)
        # The sole: plane through the contact point c − r·u, normal to u.
        core = geo.cores[p]
        cx, cy, cz = px - r * ux, py - r * uy, zc - r * uz
        sole = (
            cz[:, None]
            - (
                ux[:, None] * (geo.xs[core][None] - cx[:, None])
                + uy[:, None] * (geo.ys[core][None] - cy[:, None])
            )
            / uz[:, None]
        )
        drop = np.maximum(drop, (sole - up[:, core]).max(axis=1))
    unsupported = np.clip(drop, 0.0, None) / config.support_depth
    flat = patches.reshape(n, -1)
    per_sector = np.full((n, N_SECTORS), -np.inf)
    for s, (idx, rise) in enumerate(zip(geo.rim_sectors, geo.rim_rise)):
        if idx.size:
            per_sector[:, s] = (flat[:, idx] - rise[None]).max(axis=1) - centre_height
    half = N_SECTORS // 2
    walled = np.minimum(per_sector[:, :half], per_sector[:, half:]).max(axis=1)
    rim = np.clip(walled, 0.0, None) / config.rim_tolerance
    return slip, unsupported, rim


def evaluate_patches(
    patches: ArrayLike,
    resolution: float,
    config: OracleConfig | None = None,
    *,
    chunk: int = 512,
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
    centre = array.shape[1] // 2
    array = array - array[:, centre : centre + 1, centre : centre + 1]
    parts = [
        _risk_chunk(array[i : i + chunk], geo, config) for i in range(0, array.shape[0], chunk)
    ]
    slip, unsupported, rim = (np.concatenate(p) for p in zip(*parts))
    risk = np.maximum(np.maximum(slip, unsupported), rim)
    cost = risk**2 / (1.0 + risk**2)
    label = np.where(risk > 1.0, -1, 1).astype(np.int64)
    return OracleResult(cost, label, slip, unsupported, rim)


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
