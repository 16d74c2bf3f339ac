"""The :class:`Robot`: a Pinocchio model with a free-flyer root plus what hexopt needs on top.

Legs, feet (frames whose origin is the ground contact point), limits, mass, nominal standing
posture and per-leg inverse kinematics. Built by :func:`hexopt.robot.load_robot`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from hexopt.errors import ConfigError, RobotModelError
from hexopt.robot.description import RobotDescription
from hexopt.robot.ik_analytic import AnalyticLegIK
from hexopt.robot.ik_numeric import NumericalLegIK
from hexopt.robot.legs import Leg, LegIKResult

IK_METHODS = ("auto", "analytic", "numerical")
#: Highest body height, in nominal heights, :meth:`Robot.standing_height_range` searches.
MAX_HEIGHT_FACTOR = 16


class Robot:
    """A legged robot with a floating base.

    :meth:`foot_positions`, :meth:`com` and the numerical IK share one internal
    ``pinocchio.Data``: use one Robot per thread (or :meth:`data` with Pinocchio directly).

    Args:
        description: Where the model came from (URDF, friction, foot radius).
        model: Pinocchio model with a free-flyer root; foot frames already added.
        legs: The legs, in description (or discovery) order.
        nominal_joint_angles: Nominal standing posture of the actuated joints [nj] [rad].
        foot_radius: Foot sphere radius [m].

    """

    def __init__(
        self,
        description: RobotDescription,
        model: pin.Model,
        legs: list[Leg],
        nominal_joint_angles: np.ndarray,
        foot_radius: float,
    ) -> None:
        self.description = description
        self.name: str = description.name
        self.urdf_path: Path = description.urdf
        self.model: pin.Model = model
        self.mu: float = description.mu
        self.foot_radius: float = float(foot_radius)
        self._legs = {leg.name: leg for leg in legs}
        self.nominal_joint_angles = np.asarray(nominal_joint_angles, dtype=float).copy()
        self.nominal_joint_angles.setflags(write=False)
        self._data = model.createData()
        self._analytic: dict[str, AnalyticLegIK | None] = {}
        self._numeric: dict[str, NumericalLegIK] = {}
        for leg in legs:
            lo, hi, nominal = self._leg_slice(leg)
            self._analytic[leg.name] = AnalyticLegIK.from_model(model, leg, lo, hi, nominal)
            self._numeric[leg.name] = NumericalLegIK(model, leg, lo, hi, nominal)
        feet = self.foot_positions(self.neutral_with(self.nominal_joint_angles))  # base frame
        self.nominal_body_height: float = float(-np.mean(feet[:, 2]))
        if self.nominal_body_height <= 0:
            raise RobotModelError(
                self.name,
                f"the nominal posture puts the feet above the base (mean foot z = "
                f"{-self.nominal_body_height:.3f} m in the base frame)",
                hint="give a nominal posture with the feet below the body",
            )
        self._nominal_feet = feet

    @property
    def spec(self) -> str:
        """What to pass to :func:`~hexopt.robot.load_robot` to get this robot again.

        The shipped name (``"solo12"``), else the ``robot.toml`` or URDF path (relative to the
        source tree when inside it). Store this rather than :attr:`urdf_path`: a description
        adds foot contact frames and limit overrides that the URDF alone does not have.
        """
        from hexopt.paths import relative_to_repo
        from hexopt.robot.description import shipped_robots

        source = self.description.source
        if source is None:
            return relative_to_repo(self.urdf_path)
        shipped = shipped_robots().get(self.name)
        if shipped is not None and shipped.resolve() == source.resolve():
            return self.name
        return relative_to_repo(source)

    # --- sizes and names ---------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Configuration size (7 + nj)."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Tangent size (6 + nj)."""
        return int(self.model.nv)

    @property
    def nj(self) -> int:
        """Number of actuated joints."""
        return int(self.model.nv - 6)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joints in model (``q[7:]``) order."""
        return tuple(self.model.names[2:])

    @property
    def leg_names(self) -> tuple[str, ...]:
        """Leg names, aligned with :attr:`foot_frames`."""
        return tuple(self._legs)

    @property
    def legs(self) -> tuple[Leg, ...]:
        """The legs."""
        return tuple(self._legs.values())

    @property
    def foot_frames(self) -> tuple[str, ...]:
        """Foot frame names (origin = ground contact point), aligned with :attr:`leg_names`."""
        return tuple(leg.foot_frame for leg in self._legs.values())

    @property
    def foot_frame_ids(self) -> tuple[int, ...]:
        """Pinocchio frame ids of :attr:`foot_frames`."""
        return tuple(leg.foot_frame_id for leg in self._legs.values())

    def leg(self, leg: str) -> Leg:
        """Return the leg named ``leg``.

        Raises:
            ConfigError: no such leg.

        """
        try:
            return self._legs[leg]
        except KeyError:
            raise ConfigError(
                "leg", leg, "unknown leg", hint=f"legs of {self.name}: {', '.join(self._legs)}"
            ) from None

    def leg_joints(self, leg: str) -> tuple[str, ...]:
        """Joint names of ``leg``, hip → foot."""
        return self.leg(leg).joint_names

    def leg_q_indices(self, leg: str) -> np.ndarray:
        """Return the indices into q of the joints of ``leg`` (v index = q index − 1)."""
        return self.leg(leg).q_indices.copy()

    # --- limits and mass ---------------------------------------------------------------------
    @property
    def q_lower(self) -> np.ndarray:
        """Lower joint position limits [nj] [rad]."""
        return self.model.lowerPositionLimit[7:].copy()

    @property
    def q_upper(self) -> np.ndarray:
        """Upper joint position limits [nj] [rad]."""
        return self.model.upperPositionLimit[7:].copy()

    @property
    def v_max(self) -> np.ndarray:
        """Joint velocity limits [nj] [rad/s]."""
        return self.model.velocityLimit[6:].copy()

    @property
    def tau_max(self) -> np.ndarray:
        """Joint effort limits [nj] [N m]."""
        return self.model.effortLimit[6:].copy()

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(pin.computeTotalMass(self.model))

    @property
    def hip_positions(self) -> np.ndarray:
        """First leg-joint origins in the base frame [n_legs, 3] [m]."""
        return np.array(
            [self.model.jointPlacements[leg.joint_ids[0]].translation for leg in self.legs]
        )

    def data(self) -> pin.Data:
        """Create a new Pinocchio data for :attr:`model`."""
        return self.model.createData()

    def _leg_slice(self, leg: Leg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        j = leg.q_indices - 7
        return self.q_lower[j], self.q_upper[j], self.nominal_joint_angles[j]

    # --- kinematics --------------------------------------------------------------------------
    def neutral_with(self, joint_angles: np.ndarray) -> np.ndarray:
        """Q with the base at the origin, level, and the given actuated joint values [nj]."""
        q = pin.neutral(self.model)
        q[7:] = joint_angles
        return q

    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ConfigError("q", q.shape, f"must have shape ({self.nq},)")
        return q

    def foot_positions(self, q: np.ndarray) -> np.ndarray:
        """Foot contact points in the world frame [n_legs, 3] [m] (Pinocchio)."""
        pin.framesForwardKinematics(self.model, self._data, self._check_q(q))
        return np.array([self._data.oMf[f].translation for f in self.foot_frame_ids])

    def com(self, q: np.ndarray) -> np.ndarray:
        """Centre of mass in the world frame [3] [m] (Pinocchio)."""
        return np.array(pin.centerOfMass(self.model, self._data, self._check_q(q)))

    @property
    def nominal_feet_in_base(self) -> np.ndarray:
        """Foot points in the base frame at the nominal posture [n_legs, 3] [m]."""
        return self._nominal_feet.copy()

    # --- inverse kinematics ------------------------------------------------------------------
    def ik_method(self, leg: str) -> str:
        """``"analytic"`` when the closed form applies to ``leg``, else ``"numerical"``."""
        return "analytic" if self._analytic[self.leg(leg).name] is not None else "numerical"

    def _solver(self, leg: str, method: str) -> AnalyticLegIK | NumericalLegIK:
        if method not in IK_METHODS:
            raise ConfigError("method", method, f"must be one of {', '.join(IK_METHODS)}")
        name = self.leg(leg).name
        analytic = self._analytic[name]
        if method == "analytic" and analytic is None:
            raise RobotModelError(
                self.name,
                f"leg {name!r} is not a hip + two-parallel-joint leg; no closed-form IK",
                hint="use method='numerical' (or 'auto')",
            )
        if method == "numerical" or analytic is None:
            return self._numeric[name]
        return analytic

    @staticmethod
    def _targets(value: np.ndarray, name: str, shape: str) -> np.ndarray:
        targets = np.asarray(value, dtype=float)
        if (shape == "(3,)" and targets.size != 3) or (
            shape == "(N, 3)" and (targets.ndim != 2 or targets.shape[1] != 3)
        ):
            raise ConfigError(name, targets.shape, f"must have shape {shape}")
        if not np.all(np.isfinite(targets)):
            raise ConfigError(name, "non-finite", "foot targets must be finite [m]")
        return targets.reshape(-1, 3)

    def leg_ik(self, leg: str, foot_in_base: np.ndarray, *, method: str = "auto") -> LegIKResult:
        """Joint angles placing the foot of ``leg`` at ``foot_in_base`` [3] (base frame) [m]."""
        target = self._targets(foot_in_base, "foot_in_base", "(3,)")
        q, reachable, error = self._solver(leg, method).solve(target)
        return LegIKResult(q=q[0], reachable=bool(reachable[0]), error=float(error[0]))

    def leg_ik_batch(
        self, leg: str, feet_in_base: np.ndarray, *, method: str = "auto"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised IK: ``(q [N, k], reachable [N] bool)`` for targets [N, 3] (base frame).

        Reachable means an exact solution exists within the joint limits.
        """
        targets = self._targets(feet_in_base, "feet_in_base", "(N, 3)")
        q, reachable, _ = self._solver(leg, method).solve(targets)
        return q, reachable

    def standing_configuration(self, body_height: float | None = None) -> np.ndarray:
        """Q with the base at (0, 0, body_height), level, feet on z = 0 below their nominal spots.

        Args:
            body_height: Base height above the ground [m]; None → :attr:`nominal_body_height`.

        Raises:
            ConfigError: a leg cannot reach the ground at that height within its limits.

        """
        height = self.nominal_body_height if body_height is None else float(body_height)
        if not (np.isfinite(height) and height > 0):
            raise ConfigError("body_height", body_height, "must be a positive height [m]")
        joints = self.nominal_joint_angles.copy()
        for leg, nominal in zip(self.legs, self._nominal_feet):
            target = np.array([nominal[0], nominal[1], -height])
            result = self.leg_ik(leg.name, target)
            if not result.reachable:
                raise ConfigError(
                    "body_height",
                    height,
                    f"leg {leg.name!r} cannot reach the ground within its joint limits "
                    f"(misses by {result.error:.4f} m)",
                    hint=f"the nominal body height of {self.name} is "
                    f"{self.nominal_body_height:.4f} m",
                )
            joints[leg.q_indices - 7] = result.q
        q = self.neutral_with(joints)
        q[2] = height
        return q

    def standing_height_range(self, step: float = 1e-3) -> tuple[float, float]:
        """Body heights [m] between which :meth:`standing_configuration` succeeds.

        The contiguous interval around :attr:`nominal_body_height` on a grid of ``step`` [m]
        where every leg reaches its foot spot within its joint limits. The grid runs from
        ``step`` to twice the nominal height and is doubled while its top is still reachable
        (long legs, as the Daisy-like hexapod's, reach beyond twice the nominal height), up to
        :data:`MAX_HEIGHT_FACTOR` times the nominal height.
        """
        nominal = self.nominal_body_height
        top = 2 * nominal
        while True:
            heights = np.arange(step, top, step)
            ok = self._legs_reach_the_ground(heights)
            lo = hi = int(np.argmin(np.abs(heights - nominal)))
            while lo > 0 and ok[lo - 1]:
                lo -= 1
            while hi < len(heights) - 1 and ok[hi + 1]:
                hi += 1
            if hi < len(heights) - 1 or top >= MAX_HEIGHT_FACTOR * nominal:
                return float(heights[lo]), float(heights[hi])
            top *= 2

    def _legs_reach_the_ground(self, heights: np.ndarray) -> np.ndarray:
        """``[N]`` bool: every leg reaches its nominal foot spot ``heights`` [m] below the base."""
        ok = np.ones(len(heights), dtype=bool)
        for leg, spot in zip(self.legs, self._nominal_feet):
            targets = np.column_stack(
                [np.full_like(heights, spot[0]), np.full_like(heights, spot[1]), -heights]
            )
            ok &= self.leg_ik_batch(leg.name, targets)[1]
        return ok

    def __repr__(self) -> str:
        return (
            f"Robot({self.name!r}, nq={self.nq}, legs={len(self._legs)}, mass={self.mass:.3f} kg)"
        )
