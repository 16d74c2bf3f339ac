"""What the footstep search needs to know about a robot, taken once from the robot model.

:class:`LegGeometry` holds the leg names and layout, the nominal feet at the planned body
height, the centre-of-mass offset and the IK-derived reachable regions (:class:`ReachMap`).
It is built by :meth:`LegGeometry.from_robot` from :func:`hexopt.robot.load_robot`'s robot and
cached per robot and body height, so repeated plans do not redo the IK sampling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.footsteps.reach import ReachMap
from hexopt.gait.schedule import leg_layout

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

#: Half size (x, y, z) [m] of each leg's reachable-region grid around its nominal foot.
REACH_HALF_EXTENT = (0.2, 0.15, 0.1)

_CACHE: dict[tuple[Any, ...], LegGeometry] = {}


@dataclass(frozen=True, eq=False)
class LegGeometry:
    """Robot geometry for the footstep search (base frame, x forward, z up) [m].

    Attributes:
        robot: Robot name or URDF path.
        leg_names: Leg order of every ``[n_legs, ...]`` array.
        hip_positions: ``[n_legs, 3]`` hips in the base frame.
        nominal_feet: ``[n_legs, 3]`` feet of the standing posture in the base frame, at
            ``z = -body_height`` (the ground under a level body).
        body_height: Base height above the ground [m].
        com_offset: ``[3]`` centre of mass in the base frame in the standing posture.
        com_jacobians: ``[n_legs, 3, 3]`` change of the base-frame centre of mass per change
            of each foot's base-frame position (the legs carry most of the mass), by central
            differences of the robot's CoM through its leg IK.
        reach: Reachable regions of the feet.
        neighbours: Pairs ``(front, back)`` of leg indices adjacent on one side.
        side: ``[n_legs]`` +1 for left legs (hip ``y > 0``), -1 for right legs.
        mu: Friction coefficient of the feet.
        foot_radius: Radius of the foot sphere [m].

    """

    robot: str
    leg_names: tuple[str, ...]
    hip_positions: NDArray[np.float64]
    nominal_feet: NDArray[np.float64]
    body_height: float
    com_offset: NDArray[np.float64]
    com_jacobians: NDArray[np.float64]
    reach: ReachMap
    neighbours: tuple[tuple[int, int], ...]
    side: NDArray[np.float64]
    mu: float = 0.8
    foot_radius: float = 0.0

    def com_in_base(self, feet_in_base: NDArray[np.float64]) -> NDArray[np.float64]:
        """Centre of mass ``[..., 3]`` [m] in the base frame for feet ``[..., n_legs, 3]``.

        Linear in the feet about the standing posture: ``c0 + Σ_l J_l (p_l - p_l^nom)``; its
        error is second order in the foot displacements (a few mm for a full stride).
        """
        shift = feet_in_base - self.nominal_feet
        return self.com_offset + np.einsum("lij,...lj->...i", self.com_jacobians, shift)

    @property
    def n_legs(self) -> int:
        """Number of legs."""
        return len(self.leg_names)

    def reach_lengths(self) -> NDArray[np.float64]:
        """``[n_legs]`` reachable length [m] of each leg along x through its nominal foot.

        The run of reachable voxels on the base-frame x line through the nominal foothold: the
        longest straight forward step the leg's reach map allows at the nominal height.
        """
        feet = self.nominal_feet
        return np.array([self.reach.x_length(k, feet[k]) for k in range(self.n_legs)])

    def default_stride(self) -> float:
        """Longest default step [m]: 65 % of the closest neighbouring-feet spacing along x.

        Bounded by 80 % of the shortest reachable x-span at the nominal foot height, so every
        leg can move its foot that far.
        """
        spacing = min(
            (abs(self.nominal_feet[a, 0] - self.nominal_feet[b, 0]) for a, b in self.neighbours),
            default=0.2,
        )
        spans = []
        for k in range(self.n_legs):
            x0, x1, _, _ = self.reach.xy_span(k, float(self.nominal_feet[k, 2]))
            spans.append(x1 - x0)
        return float(min(0.65 * spacing, 0.8 * np.nanmin(spans)))

    @staticmethod
    def from_robot(
        robot: Robot, body_height: float | None = None, resolution: float = 0.01
    ) -> LegGeometry:
        """Take the search's view of ``robot`` (a :class:`hexopt.robot.Robot`).

        Args:
            robot: The robot model (leg names, hips, standing posture, CoM, ``leg_ik_batch``).
            body_height: Base height above flat ground [m]; ``None`` for the robot's default.
            resolution: Voxel size of the reachable-region grids [m].

        Raises:
            ConfigError: the body height is not positive.
            RobotModelError: a leg reaches nothing at that height.

        """
        if body_height is not None and not body_height > 0:
            raise ConfigError("body_height", body_height, "must be > 0 [m]")
        name = str(getattr(robot, "name", "robot"))
        key = (name, str(getattr(robot, "urdf_path", "")), body_height, resolution)
        if key in _CACHE:
            return _CACHE[key]
        q = robot.standing_configuration(body_height)
        base = np.asarray(q[:3], dtype=float)
        height = float(base[2])
        feet = np.asarray(robot.foot_positions(q), dtype=float) - base
        com = np.asarray(robot.com(q), dtype=float) - base
        legs = tuple(robot.leg_names)
        hips = np.asarray(robot.hip_positions, dtype=float)
        reach = ReachMap.from_ik(
            legs, robot.leg_ik_batch, feet, REACH_HALF_EXTENT, resolution, height
        )
        geometry = LegGeometry(
            robot=name,
            leg_names=legs,
            hip_positions=hips,
            nominal_feet=feet,
            body_height=height,
            com_offset=com,
            com_jacobians=_com_jacobians(robot, q, feet),
            reach=reach,
            neighbours=_neighbours(legs, hips),
            side=np.where(hips[:, 1] > 0, 1.0, -1.0),
            mu=float(getattr(robot, "mu", 0.8)),
            foot_radius=float(getattr(robot, "foot_radius", 0.0)),
        )
        _CACHE[key] = geometry
        return geometry


def _com_jacobians(
    robot: Robot, q: NDArray[np.float64], feet: NDArray[np.float64], step: float = 0.01
) -> NDArray[np.float64]:
    """``[n_legs, 3, 3]`` d(base-frame CoM)/d(base-frame foot) by central differences."""
    base = np.asarray(q[:3], dtype=float)
    jac = np.zeros((len(feet), 3, 3))
    for k, leg in enumerate(robot.leg_names):
        idx = robot.leg_q_indices(leg)
        for axis in range(3):
            coms = []
            for sign in (1.0, -1.0):
                target = feet[k].copy()
                target[axis] += sign * step
                result = robot.leg_ik(leg, target)
                qk = np.array(q, dtype=float)
                qk[idx] = result.q
                coms.append(np.asarray(robot.com(qk), dtype=float) - base)
            jac[k, :, axis] = (coms[0] - coms[1]) / (2.0 * step)
    return jac


def _neighbours(legs: tuple[str, ...], hips: NDArray[np.float64]) -> tuple[tuple[int, int], ...]:
    left, right = leg_layout(legs, hips)
    pairs = []
    for side in (left, right):
        for front, back in zip(side[:-1], side[1:]):
            pairs.append((legs.index(front), legs.index(back)))
    return tuple(pairs)
