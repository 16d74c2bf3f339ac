"""The robot as a stick figure, from Pinocchio forward kinematics of its model.

Links are segments between consecutive joint origins of the kinematic tree, and from each foot
frame's parent joint to the foot frame; the base is the polygon through the joints attached to
it (the hips), ordered by angle about the base's z axis.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.errors import RobotModelError


@dataclass(frozen=True)
class Skeleton:
    """World-frame geometry of one configuration [m].

    Attributes:
        base: ``[n_hips + 1, 3]`` closed polygon through the hip joints.
        links: ``[n_links, 2, 3]`` segments from a joint (or hip) to its child joint or foot.
        feet: ``[n_feet, 3]`` foot frame origins.
        joints: ``[n_joints, 3]`` origins of the actuated joints.

    """

    base: NDArray[np.float64]
    links: NDArray[np.float64]
    feet: NDArray[np.float64]
    joints: NDArray[np.float64]


class SkeletonModel:
    """Computes :class:`Skeleton` s of one Pinocchio free-flyer model.

    Args:
        model: Pinocchio model whose joint 1 is the free-flyer root.
        foot_frames: Names of the foot frames.

    Raises:
        RobotModelError: a foot frame is not in the model, or the root is not a free flyer.

    """

    def __init__(self, model: pin.Model, foot_frames: Sequence[str]) -> None:
        if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
            raise RobotModelError(model.name, "the model's root joint is not a free flyer")
        self.model = model
        self.data = model.createData()
        missing = [name for name in foot_frames if not model.existFrame(name)]
        if missing:
            raise RobotModelError(
                model.name, f"no frame named {', '.join(missing)}", hint="check the foot names"
            )
        self.foot_ids = [model.getFrameId(name) for name in foot_frames]
        self.hips = [j for j in range(2, model.njoints) if model.parents[j] == 1]
        self.inner = [j for j in range(2, model.njoints) if model.parents[j] > 1]
        self.foot_parents = [model.frames[f].parentJoint for f in self.foot_ids]

    def __call__(self, q: NDArray[np.float64]) -> Skeleton:
        """Compute the stick figure at configuration ``q`` ``[nq]``."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        origin = [self.data.oMi[j].translation.copy() for j in range(self.model.njoints)]
        feet = np.array([self.data.oMf[f].translation for f in self.foot_ids]).reshape(-1, 3)
        base_rot = self.data.oMi[1].rotation
        hips = np.array([origin[j] for j in self.hips]).reshape(-1, 3)
        if len(hips):
            local = (hips - origin[1]) @ base_rot
            hips = hips[np.argsort(np.arctan2(local[:, 1], local[:, 0]))]
            base = np.vstack([hips, hips[:1]])
        else:
            base = origin[1][None, :]
        links = [(origin[self.model.parents[j]], origin[j]) for j in self.inner]
        links += [(origin[p], foot) for p, foot in zip(self.foot_parents, feet)]
        joints = np.array(origin[2:]).reshape(-1, 3)
        return Skeleton(base, np.array(links).reshape(-1, 2, 3), feet, joints)


def leg_joint_groups(model: pin.Model, foot_frames: Sequence[str]) -> list[list[int]]:
    """For each foot, the indices into ``q[7:]`` of the joints between the base and that foot.

    The grouping is read from the kinematic tree (``model.supports``), never from names.
    """
    groups = []
    for name in foot_frames:
        joint = model.frames[model.getFrameId(name)].parentJoint
        chain = [j for j in model.supports[joint] if j > 1]
        groups.append([model.joints[j].idx_q - 7 for j in chain if model.joints[j].nq == 1])
    return groups
