"""What a replay measured, against the plan: falls, body errors, stance slip, missed footholds.

Definitions (``replay.json``):

- **fell**: at some sample the base tilted more than ``FallCriteria.max_tilt`` from vertical,
  or its origin came closer to the terrain below it than ``min_height_fraction`` of the robot's
  nominal body height, or it left the map. The replay stops there.
- **body_position_error_max** [m]: largest distance between simulated and planned base origin.
- **body_orientation_error_max** [rad]: largest angle of ``R_planᵀ R_sim``.
- **stance_slip_max** [m]: over every planned stance of every foot, the largest displacement of
  the simulated foot-frame origin (the point the plan pins to the ground) from where it was at
  the first sample of that stance at which the foot touched, counted while it touches.
- **missed_footholds**: planned touch-downs where the foot never touched during the stance, or
  first touched more than ``WalkCriteria.foothold_tolerance`` (horizontally) from the foothold.
- **torque_saturation_fraction**: fraction of (recorded sample, joint) pairs whose commanded
  torque exceeded the effort limit (the motor then delivered the limit).
- **contact_lost_fraction**: fraction of planned-stance samples at which the foot did not touch.

A replay **walks** when it did not fall and meets :class:`WalkCriteria` (the issue's bounds:
2 cm, 3°, 1 cm, no missed foothold).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.io.trajectory_file import Trajectory
from hexopt.sim.contacts import base_tilt

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

MIN_STANCE_SAMPLES = 5  # a planned stance starting fewer samples before the end is not judged


@dataclass(frozen=True)
class FallCriteria:
    """When a simulated robot has fallen.

    Attributes:
        max_tilt: Largest tilt of the base from vertical [rad].
        min_height_fraction: Smallest height of the base origin above the terrain below it, as
            a fraction of the robot's nominal body height [-].

    """

    max_tilt: float = 0.6
    min_height_fraction: float = 0.5


@dataclass(frozen=True)
class WalkCriteria:
    """Bounds a replay must meet to count as walking as planned.

    Attributes:
        position: Largest body position error [m].
        orientation: Largest body orientation error [rad] (3°).
        slip: Largest stance-foot slip [m].
        foothold_tolerance: Horizontal distance [m] beyond which a touch-down misses its
            foothold.

    """

    position: float = 0.02
    orientation: float = math.radians(3.0)
    slip: float = 0.01
    foothold_tolerance: float = 0.02


@dataclass(frozen=True)
class ReplayMetrics:
    """The figures of a replay (see the module docstring for their definitions)."""

    fell: bool
    fall_time: float | None
    simulated_time: float
    planned_time: float
    body_position_error_max: float
    body_orientation_error_max: float
    stance_slip_max: float
    stance_slip_per_foot: list[float]
    missed_footholds: int
    touchdowns: int
    torque_saturation_fraction: float
    contact_lost_fraction: float
    walks: bool
    criteria: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The figures as plain JSON values."""
        return asdict(self)

    def failures(self) -> list[str]:
        """Which criteria the replay missed, in words (empty when it walks)."""
        c = self.criteria
        out = []
        if self.fell:
            out.append(f"fell at t = {self.fall_time:.2f} s")
        if self.body_position_error_max > c["position"]:
            out.append(f"body position error {self.body_position_error_max * 100:.1f} cm")
        if self.body_orientation_error_max > c["orientation"]:
            out.append(f"orientation error {math.degrees(self.body_orientation_error_max):.1f}°")
        if self.stance_slip_max > c["slip"]:
            out.append(f"stance slip {self.stance_slip_max * 100:.1f} cm")
        if self.missed_footholds:
            out.append(f"{self.missed_footholds} missed footholds")
        return out


def fallen(sim: Any, data: Any, robot: Robot, fall: FallCriteria) -> bool:
    """Whether the simulated robot in ``data`` has fallen (see :class:`FallCriteria`)."""
    if base_tilt(data, sim.base_body) > fall.max_tilt:
        return True
    x, y, z = data.xpos[sim.base_body]
    if not bool(sim.terrain.contains(x, y)):
        return True
    ground = float(sim.terrain.height(x, y))
    return bool(z - ground < fall.min_height_fraction * robot.nominal_body_height)


def planned_at(trajectory: Trajectory, t: NDArray[np.float64]) -> dict[str, NDArray[Any]]:
    """The plan at times ``t``: base position, rotation, contact, footholds, forces."""
    dense = trajectory.dense
    k = np.clip(np.searchsorted(dense.t, t + 1e-9, side="right") - 1, 0, dense.n - 1)
    position = np.stack([np.interp(t, dense.t, dense.q[:, j]) for j in range(3)], axis=1)
    quat = np.stack([np.interp(t, dense.t, dense.q[:, 3 + j]) for j in range(4)], axis=1)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    forces = np.stack(
        [np.stack([np.interp(t, dense.t, dense.forces[:, i, j]) for j in range(3)], -1)
         for i in range(dense.forces.shape[1])], axis=1,
    )  # fmt: skip
    return {
        "position": position,
        "quaternion": quat,
        "contact": dense.contact[k],
        "footholds": dense.footholds[k],
        "forces": forces,
    }


def _rotation(quat_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    x, y, z, w = quat_xyzw
    return pin.Quaternion(w, x, y, z).normalized().matrix()


def stance_slip(
    contact: NDArray[np.bool_], touching: NDArray[np.bool_], feet: NDArray[np.float64]
) -> tuple[NDArray[np.float64], list[tuple[int, int, int | None]]]:
    """``[n, nf]`` slip of each foot (nan outside planned stance) and the stances found.

    Returns:
        The slip series [m] and, per planned stance, ``(foot, first sample, first touching
        sample or None)``.

    """
    n, nf = contact.shape
    slip = np.full((n, nf), np.nan)
    stances: list[tuple[int, int, int | None]] = []
    for i in range(nf):
        edges = np.flatnonzero(np.diff(np.r_[0, contact[:, i].astype(int), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            touched = np.flatnonzero(touching[a:b, i])
            first = int(a + touched[0]) if len(touched) else None
            stances.append((i, int(a), first))
            if first is None:
                continue
            moved = np.linalg.norm(feet[first:b, i] - feet[first, i], axis=1)
            slip[first:b, i] = np.where(touching[first:b, i], moved, np.nan)
    return slip, stances


def replay_metrics(
    trajectory: Trajectory,
    robot: Robot,
    arrays: dict[str, NDArray[Any]],
    fell: bool,
    criteria: WalkCriteria | None = None,
) -> ReplayMetrics:
    """Compare the recorded replay ``arrays`` (``t, q, touch, feet, tau``) with the plan.

    ``fell`` says whether the replay stopped on a fall (:func:`fallen`).
    """
    criteria = criteria or WalkCriteria()
    t, q = arrays["t"], arrays["q"]
    plan = planned_at(trajectory, t)
    position_error = np.linalg.norm(q[:, :3] - plan["position"], axis=1)
    angle = np.array(
        [np.linalg.norm(pin.log3(_rotation(p).T @ _rotation(s[3:7])))
         for p, s in zip(plan["quaternion"], q)]
    )  # fmt: skip
    slip, stances = stance_slip(plan["contact"], arrays["touch"], arrays["feet"])
    planned_time = float(trajectory.dense.t[-1] - trajectory.dense.t[0])
    simulated = float(t[-1] - t[0])
    tau_max = np.asarray(robot.tau_max, dtype=float)
    missed = 0
    touchdowns = 0
    last = len(t) - 1
    for foot, start, first in stances:
        if start == 0 or (start >= last - MIN_STANCE_SAMPLES and not fell):
            continue  # the initial stance is no touch-down; one at the very end is not judged
        touchdowns += 1
        if first is None:
            missed += 1
            continue
        offset = arrays["feet"][first, foot, :2] - plan["footholds"][first, foot, :2]
        missed += int(np.linalg.norm(offset) > criteria.foothold_tolerance)
    saturated = float(np.mean(np.abs(arrays["tau"]) > tau_max + 1e-9))
    planned_stance = plan["contact"]
    lost = float(np.sum(planned_stance & ~arrays["touch"]) / max(1, planned_stance.sum()))
    per_foot = [float(np.nanmax(slip[:, i], initial=0.0)) for i in range(slip.shape[1])]
    slip_max = max(per_foot, default=0.0)
    walks = (
        not fell
        and float(position_error.max()) <= criteria.position
        and float(angle.max()) <= criteria.orientation
        and slip_max <= criteria.slip
        and missed == 0
    )
    return ReplayMetrics(
        fell=fell,
        fall_time=float(t[-1]) if fell else None,
        simulated_time=simulated,
        planned_time=planned_time,
        body_position_error_max=float(position_error.max()),
        body_orientation_error_max=float(angle.max()),
        stance_slip_max=slip_max,
        stance_slip_per_foot=per_foot,
        missed_footholds=missed,
        touchdowns=touchdowns,
        torque_saturation_fraction=saturated,
        contact_lost_fraction=lost,
        walks=walks,
        criteria=asdict(criteria),
    )
