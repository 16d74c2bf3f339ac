"""``load_robot(name_or_path)``: shipped robots, example-robot-data quadrupeds, or any URDF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from hexopt.errors import RobotModelError
from hexopt.robot.description import LegSpec, RobotDescription, find_description
from hexopt.robot.joints import joint_kind
from hexopt.robot.legs import Leg, check_leg_rank, check_legs, discover_feet, leg_chain
from hexopt.robot.robot import Robot
from hexopt.robot.urdf import add_contact_frame, build_model, foot_sphere, parse_urdf_xml


def _leg_specs(description: RobotDescription, model: pin.Model) -> list[LegSpec]:
    if description.legs:
        return list(description.legs)
    return [LegSpec(name=leg, foot=frame) for leg, frame in discover_feet(model)]


def _nominal_angles(
    description: RobotDescription, model: pin.Model, specs: list[LegSpec], legs: list[Leg]
) -> np.ndarray:
    """Nominal actuated joint angles: description > SRDF posture > zeros (clipped to limits)."""
    lower = model.lowerPositionLimit[7:]
    upper = model.upperPositionLimit[7:]
    if description.srdf is not None and description.posture is not None:
        from hexopt.robot.urdf import reference_posture

        angles = reference_posture(model, description.srdf, description.posture)[7:]
    else:
        angles = np.clip(np.zeros(model.nq - 7), lower, upper)
    for spec, leg in zip(specs, legs):
        if spec.nominal is None:
            continue
        if len(spec.nominal) != leg.dof:
            raise RobotModelError(
                description.name,
                f"leg {leg.name!r}: nominal has {len(spec.nominal)} values for {leg.dof} joints",
            )
        angles[leg.q_indices - 7] = spec.nominal
    outside = (angles < lower - 1e-12) | (angles > upper + 1e-12)
    if np.any(outside):
        names = [model.names[2 + i] for i in np.flatnonzero(outside)]
        raise RobotModelError(
            description.name,
            f"nominal posture outside the joint limits at {', '.join(names)}",
            hint="fix the nominal angles in robot.toml",
        )
    return angles


def _apply_limit_overrides(description: RobotDescription, model: pin.Model) -> None:
    if description.effort is not None:
        model.effortLimit[6:] = description.effort
    if description.velocity is not None:
        model.velocityLimit[6:] = description.velocity


def _foot_radius(description: RobotDescription, root, legs: list[Leg], model: pin.Model) -> float:
    if description.foot_radius is not None:
        return description.foot_radius
    spheres = [foot_sphere(root, model.frames[leg.foot_frame_id].name) for leg in legs]
    if all(s is not None for s in spheres):
        return float(min(s[0] for s in spheres if s is not None))
    if description.foot_frame == "sphere_center":
        raise RobotModelError(
            description.name,
            "foot_frame = 'sphere_center' but no foot radius is given or found",
            hint="set foot_radius in robot.toml or give the foot links a collision sphere",
        )
    return 0.0


def robot_from_description(description: RobotDescription) -> Robot:
    """Build the :class:`Robot` of a description.

    Raises:
        InputFileError: the URDF/SRDF is missing or malformed.
        RobotModelError: the model lacks what hexopt needs (feet, 3-DoF legs, supported joints).

    """
    root = parse_urdf_xml(description.urdf)
    model = build_model(description.urdf)
    model.name = description.name
    for joint_id in range(2, model.njoints):  # q[7:] is one value per actuated joint
        if joint_kind(model, joint_id).kind == "free_flyer" or model.nqs[joint_id] != 1:
            raise RobotModelError(
                description.name,
                f"joint {model.names[joint_id]!r} is not a 1-DoF joint",
                hint="hexopt supports revolute and prismatic joints below the base",
            )
    specs = _leg_specs(description, model)
    legs = [leg_chain(model, spec.name, spec.foot) for spec in specs]
    check_legs(description.name, legs)
    for leg in legs:
        check_leg_rank(
            model,
            leg,
            model.lowerPositionLimit[leg.q_indices],
            model.upperPositionLimit[leg.q_indices],
        )
    _apply_limit_overrides(description, model)
    nominal = _nominal_angles(description, model, specs, legs)
    radius = _foot_radius(description, root, legs, model)
    if description.foot_frame == "sphere_center":
        q = pin.neutral(model)
        q[7:] = nominal
        contact_legs = []
        for leg in legs:
            name = add_contact_frame(model, leg.foot_frame_id, radius, q)
            contact_legs.append(leg_chain(model, leg.name, name))
        legs = contact_legs
    return Robot(description, model, legs, nominal, radius)


def load_robot(name_or_path: str | Path) -> Robot:
    """Load a shipped robot, a ``robot.toml`` description, or a ``.urdf`` file.

    Shipped: ``"snake_monster"``, ``"solo12"``, ``"anymal"``, ``"hyq"``. A bare URDF gets its
    legs from the ``*_foot`` frames.

    Raises:
        UnknownRobotError: not a shipped robot nor a file.
        InputFileError: the URDF/SRDF/description is missing or malformed.
        RobotModelError: the model lacks what hexopt needs.

    """
    return robot_from_description(find_description(name_or_path))
