"""Reading a URDF (and SRDF) into a Pinocchio model with a free-flyer root, with clear errors."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from hexopt.errors import InputFileError, RobotModelError


def parse_urdf_xml(path: Path) -> ET.Element:
    """Parse a URDF file and return its ``<robot>`` element.

    Raises:
        InputFileError: missing file, not XML, or not a URDF.

    """
    if not path.is_file():
        raise InputFileError(path, "URDF file not found", hint="check the path")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputFileError(path, f"malformed URDF (XML error: {exc})") from exc
    if root.tag != "robot":
        raise InputFileError(path, f"not a URDF: the root element is <{root.tag}>, not <robot>")
    if root.find("link") is None:
        raise InputFileError(path, "URDF has no <link>")
    return root


def build_model(path: Path) -> pin.Model:
    """Pinocchio model of the URDF at ``path`` with a free-flyer root joint.

    Raises:
        InputFileError: the file is malformed or Pinocchio cannot read it.

    """
    parse_urdf_xml(path)
    try:
        return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputFileError(path, f"Pinocchio cannot read this URDF: {first}") from exc


def foot_sphere(root: ET.Element, link: str) -> tuple[float, np.ndarray] | None:
    """``(radius [m], centre in the link frame [m])`` of the link's collision sphere, if any."""
    for element in root.findall("link"):
        if element.get("name") != link:
            continue
        for collision in element.findall("collision"):
            sphere = collision.find("geometry/sphere")
            if sphere is None:
                continue
            origin = collision.find("origin")
            xyz = origin.get("xyz", "0 0 0") if origin is not None else "0 0 0"
            return float(sphere.get("radius", "0")), np.array([float(x) for x in xyz.split()])
    return None


def reference_posture(model: pin.Model, srdf: Path, posture: str) -> np.ndarray:
    """Read configuration ``posture`` from the SRDF (pinocchio.loadReferenceConfigurations).

    Raises:
        InputFileError: the SRDF cannot be read or lacks the posture.

    """
    try:
        pin.loadReferenceConfigurations(model, str(srdf), False)
    except (RuntimeError, ValueError) as exc:
        raise InputFileError(srdf, f"cannot read SRDF reference postures: {exc}") from exc
    names = [entry.key() for entry in model.referenceConfigurations]
    if posture not in names:
        raise InputFileError(
            srdf,
            f"no group_state {posture!r}",
            hint=f"postures in this SRDF: {', '.join(names) or 'none'}",
        )
    return np.array(model.referenceConfigurations[posture], dtype=float)


def add_contact_frame(model: pin.Model, foot_frame_id: int, radius: float, q: np.ndarray) -> str:
    """Add ``<foot>_contact`` one ``radius`` below the foot frame (world −z at ``q``).

    Returns:
        The new frame's name.

    Raises:
        RobotModelError: a frame of that name exists already.

    """
    foot = model.frames[foot_frame_id]
    name = f"{foot.name}_contact"
    if model.existFrame(name):
        raise RobotModelError(model.name, f"frame {name!r} exists already")
    data = model.createData()  # fresh: a data made before addFrame is too small for the model
    pin.framesForwardKinematics(model, data, q)
    down = data.oMf[foot_frame_id].rotation.T @ np.array([0.0, 0.0, -radius])
    placement = foot.placement * pin.SE3(np.eye(3), down)
    model.addFrame(pin.Frame(name, foot.parentJoint, foot_frame_id, placement, pin.OP_FRAME))
    return name
