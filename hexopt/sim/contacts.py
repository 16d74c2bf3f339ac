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
    n = data.ncon
    if n == 0:
        return forces, touching
    contacts = data.contact
    geoms = contacts.geom[:n]
    address = contacts.efc_address[:n]
    local = np.zeros((n, 3))
    elliptic = sim.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    for k in np.flatnonzero(address >= 0):
        if elliptic and contacts.dim[k] >= 3:  # efc rows are the contact-frame components
            local[k] = data.efc_force[address[k] : address[k] + 3]
        else:
            wrench = np.zeros(6)
            mujoco.mj_contactForce(sim.model, data, int(k), wrench)
            local[k] = wrench[:3]
    # contact.frame rows: normal (geom1 -> geom2), two tangents; the force acts on geom2.
    world = np.einsum("nji,nj->ni", contacts.frame[:n].reshape(n, 3, 3), local)
    for i, geom in enumerate(sim.foot_geoms):
        on_foot = (geoms[:, 1] == geom) & (local[:, 0] > 0)
        by_foot = (geoms[:, 0] == geom) & (local[:, 0] > 0)
        forces[i] = world[on_foot].sum(axis=0) - world[by_foot].sum(axis=0)
        touching[i] = bool(on_foot.any() or by_foot.any())
    return forces, touching


def base_tilt(data: Any, base_body: int) -> float:
    """Angle between the base's z axis and world z [rad]."""
    z_axis = data.xmat[base_body].reshape(3, 3)[:, 2]
    return float(np.arccos(np.clip(z_axis[2], -1.0, 1.0)))
