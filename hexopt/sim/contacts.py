"""Reading a MuJoCo state: foot contact forces, which feet touch, what else touches the ground."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from hexopt.sim.model import SimModel


def foot_contact_forces(sim: SimModel, data: Any) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """World-frame ground force on each foot [nf, 3] [N] and whether it touches [nf].

    A foot touches when the ground pushes it (positive normal force). Forces of several
    contacts of one foot (a sphere on two triangles) are summed.
    """
    nf = len(sim.foot_geoms)
    forces = np.zeros((nf, 3))
    touching = np.zeros(nf, dtype=bool)
    slot = {int(g): i for i, g in enumerate(sim.foot_geoms)}
    local = np.zeros(6)
    for k in range(data.ncon):
        contact = data.contact[k]
        g1, g2 = int(contact.geom[0]), int(contact.geom[1])
        foot, sign = (slot[g2], 1.0) if g2 in slot else (slot.get(g1), -1.0)
        if foot is None:
            continue
        mujoco.mj_contactForce(sim.model, data, k, local)
        if local[0] <= 0.0:
            continue
        # contact.frame rows: normal (geom1 -> geom2), two tangents; the force acts on geom2.
        forces[foot] += sign * (contact.frame.reshape(3, 3).T @ local[:3])
        touching[foot] = True
    return forces, touching


def base_tilt(data: Any, base_body: int) -> float:
    """Angle between the base's z axis and world z [rad]."""
    z_axis = data.xmat[base_body].reshape(3, 3)[:, 2]
    return float(np.arccos(np.clip(z_axis[2], -1.0, 1.0)))
