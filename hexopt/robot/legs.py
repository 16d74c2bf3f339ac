"""Legs of a Pinocchio model: the joint chain from the base to each foot frame."""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hexopt.errors import RobotModelError
from hexopt.robot.joints import joint_kind

ROOT_JOINT = 1  # the free-flyer added at load time
_FOOT_NAME = re.compile(r"^(?P<leg>.+?)[_\-]?foot$", re.IGNORECASE)


@dataclass(frozen=True)
class Leg:
    """One leg of a robot.

    Args:
        name: Leg name from the description.
        joint_ids: Pinocchio joint ids, hip → foot.
        joint_names: Their names.
        q_indices: Indices of the leg joints in q.
        v_indices: Indices of the leg joints in v (``q_indices - 1``).
        foot_frame: Name of the foot (contact point) frame.
        foot_frame_id: Its Pinocchio frame id.

    """

    name: str
    joint_ids: tuple[int, ...]
    joint_names: tuple[str, ...]
    q_indices: np.ndarray
    v_indices: np.ndarray
    foot_frame: str
    foot_frame_id: int

    @property
    def dof(self) -> int:
        """Number of joints of the leg."""
        return len(self.joint_ids)


@dataclass(frozen=True)
class LegIKResult:
    """Inverse kinematics of one leg.

    Args:
        q: Joint angles hip → foot [rad] (the closest solution found when unreachable).
        reachable: True when an exact solution exists within the joint limits.
        error: Distance between the foot at ``q`` and the target [m].

    """

    q: np.ndarray
    reachable: bool
    error: float


def discover_feet(model: pin.Model) -> list[tuple[str, str]]:
    """``(leg name, frame name)`` of link frames named ``*_foot``/``*_FOOT``, in model order.

    Frames are ordered by their parent joint (model order), then by name.
    """
    found = []
    for frame in model.frames:
        if frame.type != pin.FrameType.BODY:
            continue
        match = _FOOT_NAME.match(frame.name)
        if match:
            found.append((frame.parentJoint, frame.name, match.group("leg")))
    return [(leg, name) for _, name, leg in sorted(found)]


def leg_chain(model: pin.Model, leg_name: str, frame_name: str) -> Leg:
    """Build the leg ending at frame ``frame_name``: its joints from the root to the frame.

    Raises:
        RobotModelError: the frame does not exist, hangs on the base, or the chain has a joint
            that is not a 1-DoF revolute/prismatic joint.

    """
    if not model.existFrame(frame_name):
        raise RobotModelError(
            model.name,
            f"leg {leg_name!r}: no frame named {frame_name!r} in the URDF",
            hint="name an existing link as the leg's foot",
        )
    frame_id = model.getFrameId(frame_name)
    joint = model.frames[frame_id].parentJoint
    chain = []
    while joint > ROOT_JOINT:
        chain.append(joint)
        joint = model.parents[joint]
    if joint != ROOT_JOINT or not chain:
        raise RobotModelError(
            model.name,
            f"leg {leg_name!r}: foot frame {frame_name!r} is not below the base through joints",
            hint="a foot must hang from the base link through at least one actuated joint",
        )
    chain.reverse()
    for joint_id in chain:
        kind = joint_kind(model, joint_id)
        if kind.kind == "free_flyer" or model.nqs[joint_id] != 1:
            raise RobotModelError(
                model.name, f"leg {leg_name!r}: joint {model.names[joint_id]!r} is not 1-DoF"
            )
    q_idx = np.array([model.idx_qs[j] for j in chain], dtype=int)
    return Leg(
        name=leg_name,
        joint_ids=tuple(chain),
        joint_names=tuple(model.names[j] for j in chain),
        q_indices=q_idx,
        v_indices=q_idx - 1,
        foot_frame=frame_name,
        foot_frame_id=frame_id,
    )


def check_legs(model_name: str, legs: list[Leg]) -> None:
    """Legs must be distinct chains with at least 3 joints each (to place a foot in 3-D).

    Raises:
        RobotModelError: a leg has fewer than 3 joints, or two legs share a joint.

    """
    if not legs:
        raise RobotModelError(
            model_name,
            "no foot frames found",
            hint="name the foot links *_foot (or *_FOOT), or list [[legs]] in a robot.toml",
        )
    seen: dict[int, str] = {}
    for leg in legs:
        if leg.dof < 3:
            raise RobotModelError(
                model_name,
                f"leg {leg.name!r} has {leg.dof} joint(s) ({', '.join(leg.joint_names)}); its "
                "inverse kinematics for a 3-D foot position is not solvable",
                hint="a leg needs at least 3 actuated joints between the base and the foot",
            )
        for joint_id, joint_name in zip(leg.joint_ids, leg.joint_names):
            if joint_id in seen:
                raise RobotModelError(
                    model_name,
                    f"joint {joint_name!r} belongs to legs {seen[joint_id]!r} and {leg.name!r}",
                    hint="hexopt needs legs that are independent chains from the base",
                )
            seen[joint_id] = leg.name


def check_leg_rank(model: pin.Model, leg: Leg, lower: np.ndarray, upper: np.ndarray) -> None:
    """Check that a leg moves its foot in all three directions somewhere in its joint range.

    The foot Jacobian's rank is evaluated at a few configurations inside the limits; a leg whose
    rank stays below 3 (e.g. all joint axes parallel: a planar leg) cannot reach general 3-D
    footholds.

    Raises:
        RobotModelError: the leg's foot Jacobian never reaches rank 3.

    """
    data = model.createData()
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(lower), lower, -np.pi)
    hi = np.where(np.isfinite(upper), upper, np.pi)
    best = 0
    for joints in rng.uniform(lo, hi, size=(5, leg.dof)):
        q = pin.neutral(model)
        q[leg.q_indices] = joints
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jac = pin.getFrameJacobian(model, data, leg.foot_frame_id, pin.LOCAL_WORLD_ALIGNED)
        best = max(best, int(np.linalg.matrix_rank(jac[:3, leg.v_indices], tol=1e-9)))
        if best == 3:
            return
    raise RobotModelError(
        model.name,
        f"leg {leg.name!r} can move its foot in only {best} direction(s) "
        f"({', '.join(leg.joint_names)}); its inverse kinematics for a 3-D foot position is "
        "not solvable",
        hint="a leg needs joints whose axes span 3-D foot motion (e.g. yaw + two pitch joints)",
    )
