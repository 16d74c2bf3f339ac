"""Contact schedules: which legs swing in which phase of a gait cycle.

A :class:`Gait` is a cycle of phases; in each phase the legs of one *swing group* are in the
air and every other foot is down. Each leg swings exactly once per cycle in the periodic gaits,
so with ``P`` equal phases the duty factor (fraction of the cycle a foot is down) is
``1 - 1/P``: tripod ``P = 2`` (0.5), ripple ``P = 3`` (≈ 0.67), wave ``P = 6`` (≈ 0.83) for a
hexapod. Groups are built from the robot's own leg names and hip positions: left legs have
``y > 0`` in the base frame, legs are ranked front to back by ``x``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError
from hexopt.gait.options import GaitOptions


@dataclass(frozen=True)
class Gait:
    """A validated, periodic contact schedule.

    Attributes:
        name: Gait type (``tripod``, ``ripple``, ``wave``, ``sequence``).
        leg_names: The robot's legs, in the robot description's order.
        swing_groups: Per phase of the cycle, the legs in the air.
        phase_durations: Per phase, its duration [s], > 0.
        step_height: Swing apex height [m].
        min_stance_legs: Fewest feet down in any phase (checked at construction).

    Raises:
        ConfigError: a group names an unknown leg or a leg twice, a leg never swings, a phase
            leaves fewer than ``min_stance_legs`` feet down, or a duration is not positive.

    """

    name: str
    leg_names: tuple[str, ...]
    swing_groups: tuple[tuple[str, ...], ...]
    phase_durations: tuple[float, ...]
    step_height: float
    min_stance_legs: int

    def __post_init__(self) -> None:
        legs = set(self.leg_names)
        if len(legs) != len(self.leg_names) or not legs:
            raise ConfigError("leg_names", self.leg_names, "must be distinct and not empty")
        if len(self.phase_durations) != len(self.swing_groups) or not self.swing_groups:
            raise ConfigError(
                "phase_durations",
                self.phase_durations,
                f"need one positive duration per swing group ({len(self.swing_groups)})",
            )
        for k, (group, duration) in enumerate(zip(self.swing_groups, self.phase_durations)):
            unknown = sorted(set(group) - legs)
            if unknown:
                raise ConfigError(
                    f"gait phase {k}",
                    list(group),
                    f"unknown leg {unknown[0]!r}",
                    hint=f"the robot's legs are {', '.join(self.leg_names)}",
                )
            if len(set(group)) != len(group):
                raise ConfigError(f"gait phase {k}", list(group), "names a leg twice")
            down = len(self.leg_names) - len(group)
            if down < self.min_stance_legs:
                raise ConfigError(
                    f"gait phase {k}",
                    list(group),
                    f"leaves {down} feet down, fewer than {self.min_stance_legs}",
                    hint="swing fewer legs at once or lower gait.min_stance_legs",
                )
            if not (np.isfinite(duration) and duration > 0.0):
                raise ConfigError(f"gait phase {k} duration", duration, "must be positive [s]")
        never = [leg for leg in self.leg_names if not any(leg in g for g in self.swing_groups)]
        if never:
            raise ConfigError(
                "gait",
                self.name,
                f"leg {never[0]!r} never swings",
                hint="every leg must be in some swing group",
            )

    @property
    def n_legs(self) -> int:
        """Number of legs."""
        return len(self.leg_names)

    @property
    def n_phases(self) -> int:
        """Number of phases in one cycle."""
        return len(self.swing_groups)

    @property
    def cycle_time(self) -> float:
        """Duration of one cycle [s]."""
        return float(sum(self.phase_durations))

    def swing_mask(self, k: int) -> NDArray[np.bool_]:
        """``[n_legs]`` True for legs in the air during phase ``k`` (taken modulo the cycle)."""
        group = self.swing_groups[k % self.n_phases]
        return np.array([leg in group for leg in self.leg_names])

    def contact_matrix(self) -> NDArray[np.bool_]:
        """``[n_phases, n_legs]`` True where a foot is down."""
        return np.array([~self.swing_mask(k) for k in range(self.n_phases)])

    def duty_factors(self) -> NDArray[np.float64]:
        """``[n_legs]`` fraction of the cycle each foot is down."""
        durations = np.asarray(self.phase_durations)
        return (self.contact_matrix() * durations[:, None]).sum(axis=0) / durations.sum()

    def contacts_at(self, t: float) -> NDArray[np.bool_]:
        """``[n_legs]`` feet down at time ``t`` [s] (the schedule repeats every cycle)."""
        ends = np.cumsum(self.phase_durations)
        k = int(np.searchsorted(ends, t % self.cycle_time, side="right"))
        return ~self.swing_mask(min(k, self.n_phases - 1))


def leg_layout(
    leg_names: tuple[str, ...] | list[str], hip_positions: ArrayLike
) -> tuple[list[str], list[str]]:
    """Split legs into left (``y > 0``) and right sides, each ranked front (max ``x``) to back.

    Args:
        leg_names: Leg names in the robot's order.
        hip_positions: ``[n_legs, 3]`` hip positions [m] in the base frame.

    Raises:
        ConfigError: shapes disagree or a hip lies on the sagittal plane.

    """
    hips = np.asarray(hip_positions, dtype=float)
    if hips.ndim != 2 or hips.shape[0] != len(leg_names) or hips.shape[1] < 2:
        raise ConfigError(
            "hip_positions", hips.shape, f"must be [{len(leg_names)}, 3] (one row per leg)"
        )
    if np.any(np.abs(hips[:, 1]) < 1e-9):
        raise ConfigError(
            "hip_positions", hips[:, 1].tolist(), "a hip lies on the sagittal plane (y = 0)"
        )
    order = np.argsort(-hips[:, 0], kind="stable")
    left = [leg_names[i] for i in order if hips[i, 1] > 0]
    right = [leg_names[i] for i in order if hips[i, 1] < 0]
    return left, right


def swing_groups(
    kind: str, leg_names: tuple[str, ...] | list[str], hip_positions: ArrayLike
) -> tuple[tuple[str, ...], ...]:
    """Build the swing groups of a periodic gait from the leg layout.

    * ``tripod``: legs alternate along each side and across sides (a trot for four legs).
    * ``ripple``: each side runs a back-to-front wave; the right side lags by half a cycle;
      one leg per side swings at a time (needs as many left as right legs).
    * ``wave``: one leg at a time, left side back to front, then right side back to front.

    Raises:
        ConfigError: unknown kind, or the layout does not allow it.

    """
    left, right = leg_layout(leg_names, hip_positions)
    if kind == "tripod":
        a = [leg for r, leg in enumerate(left) if r % 2 == 0]
        a += [leg for r, leg in enumerate(right) if r % 2 == 1]
        b = [leg for leg in (*left, *right) if leg not in a]
        return (_in_order(a, leg_names), _in_order(b, leg_names))
    if kind == "ripple":
        if len(left) != len(right):
            raise ConfigError(
                "gait.type", kind, f"needs as many left as right legs ({len(left)}/{len(right)})"
            )
        m = len(left)
        lag = (m + 1) // 2
        return tuple(
            _in_order([left[m - 1 - k], right[(m - 1 - k + lag) % m]], leg_names) for k in range(m)
        )
    if kind == "wave":
        return tuple((leg,) for leg in (*left[::-1], *right[::-1]))
    raise ConfigError("gait.type", kind, "no periodic swing groups for this type")


def _in_order(legs: list[str], leg_names: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    return tuple(leg for leg in leg_names if leg in legs)


def make_gait(
    options: GaitOptions, leg_names: tuple[str, ...] | list[str], hip_positions: ArrayLike
) -> Gait:
    """Build the gait ``options`` ask for, for a robot with these legs.

    Args:
        options: Gait type, cycle time, step height, optional user sequence.
        leg_names: The robot's leg names (robot description order).
        hip_positions: ``[n_legs, 3]`` hip positions [m] in the base frame.

    Raises:
        ConfigError: the schedule is invalid for this robot (see :class:`Gait`).

    """
    legs = tuple(leg_names)
    if options.type == "sequence":
        groups = options.sequence
    else:
        groups = swing_groups(options.type, legs, hip_positions)
    min_stance = options.min_stance_legs
    if min_stance is None:
        min_stance = 3 if len(legs) >= 6 else max(1, len(legs) // 2)
    n = len(groups)
    return Gait(
        name=options.type,
        leg_names=legs,
        swing_groups=tuple(groups),
        phase_durations=tuple([options.cycle_time / n] * n),
        step_height=options.step_height,
        min_stance_legs=min_stance,
    )
