r"""The terrain-template bank: 64 height/slope and 51 concavity/convexity templates.

A template is a ``size × size`` patch of heights [m] **relative to its centre cell** (so its
centre is 0), compared with a terrain patch ``c`` by the Gaussian kernel
``x = exp(-h Σ_i (t_i − c_i)²)``. Shapes are defined on the patch's cell grid: ``(dx, dy)`` is
the offset of a cell from the centre [cells], ``r = √(dx² + dy²)``, and ``u_θ = dx cos θ +
dy sin θ`` is the coordinate along the azimuth θ (0 = +x, 90° = +y).

**Scale.** Heights are chosen for the report's maps: about 0.01 m/cell (``resolution_hint``)
and heights in [0, 0.05] m, so template heights are 1–4 cm and the slopes' heights are their
gradient times 0.01 m/cell. With ``h = 50`` m⁻² the kernel then separates them: a 2 cm step
over half a patch is ``Σ (t − c)² ≈ 0.024`` m² from a flat patch, i.e. ``x ≈ exp(−1.2)``;
with ``h = 1`` it is ``exp(−0.024) ≈ 0.98``. Between the templates themselves the median
feature is 0.04 at ``h = 50`` (10–90 %: 2e-5 … 0.52) but 0.94 at ``h = 1`` (0.80 … 0.99): at
``h = 1`` the features barely vary, the report's weaker setting.

**The 64 height/slope templates** (``kind`` in ``slope``, ``step_up``, ``step_down``):

- 32 planes through the centre: ``t = g · 0.01 · u_θ``, gradients ``g`` ∈ {0.15, 0.3, 0.6,
  1.0} m/m (8.5°, 16.7°, 31°, 45°) × 8 azimuths θ ∈ {0°, 45°, …, 315°} (uphill towards θ).
- 32 step edges: cells with ``u_θ > 2.5`` are raised (``step_up``) or lowered (``step_down``)
  by ``H`` ∈ {0.01, 0.03} m, the rest level with the centre: the foot stands 2.5 cells from the
  edge of a step, 8 azimuths × 2 signs × 2 heights.

**The 51 concavity/convexity templates** (25 concave, 25 convex, 1 flat):

- ``bowl`` (9): ``t = d · min(r / R, 1)²``, a paraboloid the foot sits at the bottom of,
  radii ``R`` ∈ {3, 5, 8} cells × depths ``d`` ∈ {0.01, 0.02, 0.04} m; ``dome`` (9): ``−bowl``.
- ``hole`` (4): the cells with ``r ≤ w`` level with the centre, all others ``+d`` (the foot is
  in a pit of radius ``w`` ∈ {1, 2} cells, ``d`` ∈ {0.02, 0.04} m deep); ``bump`` (4): ``−hole``
  (the foot is on a small peak).
- ``valley`` (12): cells with ``|u_{θ+90°}| ≤ w / 2`` (a band of width ``w`` through the centre
  along θ) level, the others ``+d``; θ ∈ {0°, 45°, 90°, 135°} × ``(w, d)`` ∈ {(1, 0.02),
  (1, 0.04), (3, 0.03)} (cells, m); ``ridge`` (12): ``−valley``.
- ``flat`` (1): all zero.

``template_bank("115")`` is all of them (64 then 51); ``template_bank("51")`` is the
concavity/convexity set alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError

#: Resolution [m/cell] the template heights are designed for.
RESOLUTION_HINT = 0.01

SLOPE_GRADIENTS = (0.15, 0.3, 0.6, 1.0)
AZIMUTHS_DEG = tuple(range(0, 360, 45))
STEP_HEIGHTS = (0.01, 0.03)
STEP_EDGE = 2.5
BOWL_RADII = (3.0, 5.0, 8.0)
BOWL_DEPTHS = (0.01, 0.02, 0.04)
HOLE_RADII = (1.0, 2.0)
HOLE_DEPTHS = (0.02, 0.04)
RIDGE_AZIMUTHS_DEG = (0, 45, 90, 135)
RIDGE_SHAPES = ((1.0, 0.02), (1.0, 0.04), (3.0, 0.03))

BANK_NAMES = ("115", "51")


@dataclass(frozen=True, eq=False)
class TemplateBank:
    """A set of terrain templates.

    Attributes:
        templates: ``[n, size, size]`` heights [m] relative to the centre cell (read-only).
        names: One unique name per template, e.g. ``"slope_g0.3_az045"``.
        kinds: The family of each template (``slope``, ``step_up``, ``bowl``, …).
        size: Patch side [cells].
        resolution_hint: Map resolution [m/cell] the heights were designed for.
        name: The bank's name (``"115"``, ``"51"`` or user-chosen), recorded by models.

    """

    templates: NDArray[np.float64]
    names: tuple[str, ...]
    kinds: tuple[str, ...]
    size: int
    resolution_hint: float = RESOLUTION_HINT
    name: str = "custom"

    def __post_init__(self) -> None:
        templates = np.array(self.templates, dtype=np.float64)
        n = len(self.names)
        if templates.shape != (n, self.size, self.size):
            raise ConfigError(
                "templates",
                templates.shape,
                f"must be [n, size, size] = [{n}, {self.size}, {self.size}]",
                hint="one template per name, each size × size",
            )
        if len(self.kinds) != n or len(set(self.names)) != n:
            raise ConfigError("names", n, "names must be unique and match kinds in number")
        if not np.all(np.isfinite(templates)):
            raise ConfigError("templates", "non-finite", "templates must be finite heights [m]")
        templates.setflags(write=False)
        object.__setattr__(self, "templates", templates)
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "kinds", tuple(self.kinds))

    def __len__(self) -> int:
        return len(self.names)

    @property
    def flat(self) -> NDArray[np.float64]:
        """Templates as rows ``[n, size²]`` (C order of the patch)."""
        return self.templates.reshape(len(self), -1)

    def signature(self) -> dict[str, object]:
        """Return what a model must record to be used with the same features."""
        return {
            "bank": self.name,
            "size": self.size,
            "n_templates": len(self),
            "resolution_hint": self.resolution_hint,
            "checksum": float(np.round(np.abs(self.templates).sum(), 9)),
        }


def _offsets(size: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    k = np.arange(size, dtype=float) - size // 2
    dx, dy = np.meshgrid(k, k)
    return dx, dy


def _along(dx: NDArray, dy: NDArray, azimuth_deg: float) -> NDArray[np.float64]:
    theta = np.deg2rad(azimuth_deg)
    return dx * np.cos(theta) + dy * np.sin(theta)


def height_slope_templates(size: int = 11) -> list[tuple[str, str, NDArray[np.float64]]]:
    """Build the 64 height/slope templates as ``(name, kind, [size, size])`` (module doc)."""
    dx, dy = _offsets(size)
    out = []
    for g in SLOPE_GRADIENTS:
        for az in AZIMUTHS_DEG:
            out.append(
                (f"slope_g{g}_az{az:03d}", "slope", g * RESOLUTION_HINT * _along(dx, dy, az))
            )
    for height in STEP_HEIGHTS:
        for sign, kind in ((1.0, "step_up"), (-1.0, "step_down")):
            for az in AZIMUTHS_DEG:
                t = np.where(_along(dx, dy, az) > STEP_EDGE, sign * height, 0.0)
                out.append((f"{kind}_{height}_az{az:03d}", kind, t))
    return out


def concavity_templates(size: int = 11) -> list[tuple[str, str, NDArray[np.float64]]]:
    """Build the 51 concavity/convexity templates as ``(name, kind, [size, size])``."""
    dx, dy = _offsets(size)
    r = np.hypot(dx, dy)
    concave = []
    for radius in BOWL_RADII:
        for depth in BOWL_DEPTHS:
            bowl = depth * np.minimum(r / radius, 1.0) ** 2
            concave.append(
                (f"bowl_R{radius:g}_d{depth}", "bowl", f"dome_R{radius:g}_d{depth}", bowl)
            )
    for radius in HOLE_RADII:
        for depth in HOLE_DEPTHS:
            hole = np.where(r <= radius, 0.0, depth)
            concave.append(
                (f"hole_w{radius:g}_d{depth}", "hole", f"bump_w{radius:g}_d{depth}", hole)
            )
    for az in RIDGE_AZIMUTHS_DEG:
        across = _along(dx, dy, az + 90)
        for width, depth in RIDGE_SHAPES:
            valley = np.where(np.abs(across) <= width / 2.0, 0.0, depth)
            names = (
                f"valley_az{az:03d}_w{width:g}_d{depth}",
                f"ridge_az{az:03d}_w{width:g}_d{depth}",
            )
            concave.append((names[0], "valley", names[1], valley))
    mirror = {"bowl": "dome", "hole": "bump", "valley": "ridge"}
    out = [(name, kind, t) for name, kind, _, t in concave]
    out += [(twin, mirror[kind], -t) for _, kind, twin, t in concave]
    out.append(("flat", "flat", np.zeros((size, size))))
    return out


def template_bank(name: str = "115", size: int = 11) -> TemplateBank:
    """Build a template bank: ``"115"`` (64 height/slope + 51) or ``"51"`` (concavity only).

    Args:
        name: ``"115"`` or ``"51"``.
        size: Patch side [cells], odd (shapes are defined in cells; see the module doc).

    Raises:
        ConfigError: unknown bank name or bad size.

    """
    if str(name) not in BANK_NAMES:
        raise ConfigError("bank", name, "unknown template bank", hint="use '115' or '51'")
    if isinstance(size, bool) or int(size) != size or size < 3 or size % 2 == 0:
        raise ConfigError("size", size, "template size must be an odd integer >= 3")
    entries = concavity_templates(size)
    if str(name) == "115":
        entries = height_slope_templates(size) + entries
    names, kinds, arrays = zip(*entries, strict=True)
    return TemplateBank(np.stack(arrays), names, kinds, int(size), RESOLUTION_HINT, str(name))
