"""The physical parameters a trajectory is judged against, and where each one came from.

The verifier never takes them from the trajectory file alone: they come from the robot
description (friction coefficient, URDF limits) and from the problem (the ``[trajopt]`` table:
``mu``, ``min_normal_force``, ``clearance``, ``clearance_ramp``, ``com_margin``, ``tau_scale``,
``velocity_scale``), or, for a file tied to neither, from the robot and hexopt's defaults. What
the file claims is compared with them (:func:`reconcile`): a difference is reported and the
stricter of the two is used, so a file can tighten a check but never loosen it.

The defaults are those of :class:`hexopt.trajopt.options.TrajoptOptions` (a test keeps them
equal; this package does not import the optimiser).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from hexopt.errors import ConfigError

#: ``[trajopt]`` defaults of the physical settings (equal to TrajoptOptions' defaults).
DEFAULTS: dict[str, float] = {
    "min_normal_force": 1.0,
    "clearance": 0.02,
    "clearance_ramp": 0.25,
    "com_margin": 0.01,
    "tau_scale": 1.0,
    "velocity_scale": 1.0,
}

#: For each parameter, whether a larger value is the stricter one.
LARGER_IS_STRICTER: dict[str, bool] = {
    "mu": False,
    "min_normal_force": True,
    "clearance": True,
    "clearance_ramp": False,  # a shorter ramp asks the full clearance sooner
    "com_margin": True,  # a negative margin switches the support-polygon check off
    "tau_scale": False,
    "velocity_scale": False,
}


@dataclass(frozen=True)
class PhysicsLimits:
    """Physical parameters of the checks.

    Attributes:
        mu: Friction coefficient of the feet on the ground [-], > 0.
        min_normal_force: Minimum normal force of loaded stance feet at the knots [N], >= 0.
        clearance: Height swing feet keep above the terrain away from lift-off/touch-down [m].
        clearance_ramp: Fraction of a swing over which the clearance ramps up, in (0, 0.5].
        com_margin: Margin of the CoM projection inside the stance polygon [m]; < 0: no check.
        tau_scale: Factor on the URDF effort limits, > 0.
        velocity_scale: Factor on the URDF joint velocity limits, > 0.

    """

    mu: float
    min_normal_force: float = DEFAULTS["min_normal_force"]
    clearance: float = DEFAULTS["clearance"]
    clearance_ramp: float = DEFAULTS["clearance_ramp"]
    com_margin: float = DEFAULTS["com_margin"]
    tau_scale: float = DEFAULTS["tau_scale"]
    velocity_scale: float = DEFAULTS["velocity_scale"]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f.name, value, "must be a number")
            if not math.isfinite(value):
                raise ConfigError(f.name, value, "must be finite")
            object.__setattr__(self, f.name, float(value))
        for name in ("mu", "tau_scale", "velocity_scale"):
            if getattr(self, name) <= 0.0:
                raise ConfigError(name, getattr(self, name), "must be > 0")
        for name in ("min_normal_force", "clearance"):
            if getattr(self, name) < 0.0:
                raise ConfigError(name, getattr(self, name), "must be >= 0")
        if not 0.0 < self.clearance_ramp <= 0.5:
            raise ConfigError("clearance_ramp", self.clearance_ramp, "must be in (0, 0.5]")

    @staticmethod
    def from_settings(robot_mu: float, settings: Any = None) -> PhysicsLimits:
        """Limits from a robot's friction coefficient and problem settings.

        Args:
            robot_mu: The robot description's friction coefficient (used when the settings
                give no ``mu``).
            settings: A ``[trajopt]`` table (dict) or an object with those attributes (e.g.
                :class:`~hexopt.trajopt.options.TrajoptOptions`); missing keys take
                :data:`DEFAULTS`. ``None``: the robot's values and the defaults.

        Raises:
            ConfigError: a value is not a finite number in range.

        """
        values: dict[str, Any] = {}
        for name in ("mu", *DEFAULTS):
            if isinstance(settings, dict):
                value = settings.get(name)
            else:
                value = getattr(settings, name, None)
            if value is not None:
                values[name] = value
        values.setdefault("mu", robot_mu)
        return PhysicsLimits(**values)

    def to_dict(self) -> dict[str, float]:
        """JSON-ready form."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def reconcile(trusted: PhysicsLimits, claims: dict[str, Any]) -> tuple[PhysicsLimits, list[str]]:
    """Compare a file's claimed parameters with the trusted ones; keep the stricter of each.

    Args:
        trusted: The limits from the robot and the problem.
        claims: What the file says (``mu`` and its settings); missing or unreadable entries
            are ignored (the trusted value stands).

    Returns:
        The limits to use and one note per parameter where the file differs.

    """
    used = trusted.to_dict()
    notes: list[str] = []
    for name, larger in LARGER_IS_STRICTER.items():
        claim = claims.get(name)
        if isinstance(claim, bool) or not isinstance(claim, (int, float)):
            continue
        mine = used[name]
        if not math.isfinite(claim):
            notes.append(f"the file claims {name} = {claim}; using {mine:g}")
            continue
        if math.isclose(claim, mine, rel_tol=1e-12, abs_tol=1e-15):
            continue
        stricter = max(claim, mine) if larger else min(claim, mine)
        if name == "clearance_ramp" and not 0.0 < stricter <= 0.5:
            stricter = mine
        which = "the file's" if stricter == claim else "the trusted"
        notes.append(
            f"the file claims {name} = {claim:g}, the robot/problem say {mine:g}: "
            f"using {which} stricter value {stricter:g}"
        )
        used[name] = stricter
    return PhysicsLimits(**used), notes
