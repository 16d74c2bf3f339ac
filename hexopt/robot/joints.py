"""Joint types of a Pinocchio model as hexopt understands them (kind + axis)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hexopt.errors import RobotModelError

_ALIGNED = {
    "JointModelRX": ("revolute", 0),
    "JointModelRY": ("revolute", 1),
    "JointModelRZ": ("revolute", 2),
    "JointModelPX": ("prismatic", 0),
    "JointModelPY": ("prismatic", 1),
    "JointModelPZ": ("prismatic", 2),
}
_UNALIGNED = {
    "JointModelRevoluteUnaligned": "revolute",
    "JointModelPrismaticUnaligned": "prismatic",
}
SUPPORTED_JOINTS = ("JointModelFreeFlyer", *_ALIGNED, *_UNALIGNED)


@dataclass(frozen=True)
class JointKind:
    """Kind of one joint: ``"free_flyer"``, ``"revolute"`` or ``"prismatic"``, with its unit axis.

    Args:
        kind: The joint kind.
        axis: Unit axis in the joint frame (None for the free-flyer).
        aligned: True when the axis is a coordinate axis of the joint frame (RX, PY, ...).

    """

    kind: str
    axis: np.ndarray | None
    aligned: bool


def joint_kind(model: pin.Model, joint_id: int) -> JointKind:
    """Kind and axis of joint ``joint_id`` of ``model``.

    Raises:
        RobotModelError: a joint type hexopt does not support (e.g. continuous, spherical).

    """
    joint = model.joints[joint_id]
    name = joint.shortname()
    if name == "JointModelFreeFlyer":
        return JointKind("free_flyer", None, True)
    if name in _ALIGNED:
        kind, index = _ALIGNED[name]
        return JointKind(kind, np.eye(3)[index], True)
    if name in _UNALIGNED:
        axis = np.asarray(joint.extract().axis, dtype=float)
        return JointKind(_UNALIGNED[name], axis / np.linalg.norm(axis), False)
    raise RobotModelError(
        model.name,
        f"joint {model.names[joint_id]!r} has unsupported type {name}",
        hint="hexopt supports revolute (with limits) and prismatic joints below a free-flyer; "
        "replace continuous joints by revolute ones with limits",
    )
