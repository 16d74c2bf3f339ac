"""Every contact and integration setting of the MuJoCo simulation, in one frozen dataclass.

The same :class:`SimOptions` is used for every robot and every problem (replay, step
simulator, benchmarks); nothing here is tuned per problem. Friction and foot radius are not
options: they come from the robot description (μ, ``foot_radius``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hexopt.errors import ConfigError

INTEGRATORS = ("euler", "implicitfast", "rk4")
CONES = ("elliptic", "pyramidal")


@dataclass(frozen=True)
class SimOptions:
    """MuJoCo settings of a hexopt simulation.

    Attributes:
        timestep: Physics step [s] (0.5 ms: stiff ground contact of a 2.5 cm foot is resolved).
        integrator: MuJoCo integrator: ``"implicitfast"`` (default; implicit in joint damping and
            actuator velocity terms, explicit elsewhere), ``"euler"`` or ``"rk4"``.
        cone: Friction cone: ``"elliptic"`` (the exact cone the verifier checks) or
            ``"pyramidal"``.
        impratio: Ratio of frictional to normal constraint impedance [-]; > 1 makes friction
            stiffer (less creep under a steady tangential load), as MuJoCo recommends with
            elliptic cones.
        solref: Contact ``(time constant [s], damping ratio [-])``: how fast penetration is
            corrected. The time constant must be at least two timesteps.
        solimp: Contact impedance ``(d0, dwidth, width [m], midpoint, power)`` (MuJoCo's
            ``solimp``): impedance rises from d0 to dwidth over ``width`` of penetration.
        condim: Contact dimensionality: 3 = normal + sliding friction (the sphere foot may roll
            freely, like the NLP's point foot, which carries no moment).
        terrain_base: Thickness of the height field's solid base below its lowest point [m].
        max_twist: Largest allowed difference [m] between the bilinear surface hexopt plans on
            and MuJoCo's triangulated height field at a cell centre (half the cell's "twist"
            ``|h00 + h11 − h10 − h01| / 2``) in the cells the feet use (within
            ``twist_radius`` of a foothold). Where the map's own cells twist more, the height
            field samples hexopt's bilinear surface on a grid refined by the smallest integer
            factor up to ``max_refinement`` that brings the difference within ``max_twist`` (a
            cell's twist falls with the square of the factor); rougher still is refused.
        max_refinement: Largest integer factor by which the height field's grid may be finer
            than the map's (1: the map's own nodes only). The refined field still has the
            map's extent and its heights at every map node.
        twist_radius: Distance from a foothold [m] within which cells are checked: the foot
            sphere plus room for it to slide.
        height_precision: Largest allowed height quantisation [m] of the height field (MuJoCo
            stores heights as float32 fractions of the height range).
        contact_margin: Collision detection margin [m] (contacts are detected this far out;
            forces still start at zero distance).

    """

    timestep: float = 5e-4
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    impratio: float = 10.0
    solref: tuple[float, float] = (0.004, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    condim: int = 3
    terrain_base: float = 0.1
    max_twist: float = 0.01
    max_refinement: int = 2
    twist_radius: float = 0.05
    height_precision: float = 1e-5
    contact_margin: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.timestep) and 1e-5 <= self.timestep <= 1e-2):
            raise ConfigError("timestep", self.timestep, "must be in [1e-5, 1e-2] s")
        if self.integrator not in INTEGRATORS:
            raise ConfigError("integrator", self.integrator, f"one of {', '.join(INTEGRATORS)}")
        if self.cone not in CONES:
            raise ConfigError("cone", self.cone, f"must be one of {', '.join(CONES)}")
        if not (math.isfinite(self.impratio) and self.impratio >= 1.0):
            raise ConfigError("impratio", self.impratio, "must be >= 1")
        if len(self.solref) != 2 or self.solref[0] < 2 * self.timestep or self.solref[1] <= 0:
            raise ConfigError(
                "solref", self.solref, "needs (time constant >= 2 timesteps, damping ratio > 0)"
            )
        d0, dwidth, width, mid, power = self.solimp
        if not (0 < d0 < 1 and 0 < dwidth < 1 and width > 0 and 0 < mid < 1 and power >= 1):
            raise ConfigError(
                "solimp", self.solimp, "MuJoCo solimp: d0, dwidth, midpoint in (0, 1)"
            )
        if self.condim not in (1, 3, 4, 6):
            raise ConfigError("condim", self.condim, "must be 1, 3, 4 or 6")
        for name in ("terrain_base", "max_twist", "twist_radius", "height_precision"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(name, value, "must be a positive length [m]")
        if not (isinstance(self.max_refinement, int) and 1 <= self.max_refinement <= 8):
            raise ConfigError("max_refinement", self.max_refinement, "must be an integer in [1, 8]")
        if not (math.isfinite(self.contact_margin) and self.contact_margin >= 0):
            raise ConfigError("contact_margin", self.contact_margin, "must be >= 0 m")
