"""Numeric Pinocchio evaluation of a trajectory grid, independent of the NLP's CasADi code.

Everything here calls plain Pinocchio (``rnea``, ``computeJointJacobians``,
``getFrameJacobian(..., LOCAL_WORLD_ALIGNED)``, ``centerOfMass``, ``integrate``) on numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray


@dataclass(frozen=True)
class GridDynamics:
    """Inverse dynamics and foot kinematics at each sample of a grid.

    Attributes:
        rnea: ``[N, nv]`` RNEA(q, v, a) (base rows in the base frame) [N, N·m].
        contact_generalized: ``[N, nv]`` Σ_i J_iᵀ f_i of the given forces.
        feet: ``[N, nf, 3]`` foot-frame origins, world [m].
        jacobians: ``[N, nf, 3, nv]`` linear foot Jacobians (LOCAL_WORLD_ALIGNED).
        foot_velocities: ``[N, nf, 3]`` world foot velocities J_i v [m/s].
        com: ``[N, 3]`` centre of mass [m].

    """

    rnea: NDArray[np.float64]
    contact_generalized: NDArray[np.float64]
    feet: NDArray[np.float64]
    jacobians: NDArray[np.float64]
    foot_velocities: NDArray[np.float64]
    com: NDArray[np.float64]

    @property
    def residual(self) -> NDArray[np.float64]:
        """``[N, nv]`` RNEA − Σ Jᵀf: base rows must vanish, joint rows are the torques."""
        return self.rnea - self.contact_generalized


def foot_frame_ids(model: pin.Model, foot_names: tuple[str, ...]) -> list[int]:
    """Pinocchio frame ids of the feet, by name (KeyError naming a missing frame)."""
    ids = []
    for name in foot_names:
        if not model.existFrame(name):
            raise KeyError(f"the robot model has no frame {name!r}")
        ids.append(model.getFrameId(name))
    return ids


def evaluate_grid(
    model: pin.Model,
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    forces: NDArray[np.float64],
    foot_ids: list[int],
) -> GridDynamics:
    """Evaluate RNEA, foot Jacobians and kinematics at every sample with numeric Pinocchio.

    Args:
        model: Free-flyer Pinocchio model.
        q: ``[N, nq]`` configurations.
        v: ``[N, nv]`` velocities.
        a: ``[N, nv]`` accelerations.
        forces: ``[N, nf, 3]`` world-frame forces at the foot-frame origins [N].
        foot_ids: Frame id of each foot.

    """
    data = model.createData()
    n, nf = len(q), len(foot_ids)
    rnea = np.zeros((n, model.nv))
    contact = np.zeros((n, model.nv))
    feet = np.zeros((n, nf, 3))
    jac = np.zeros((n, nf, 3, model.nv))
    com = np.zeros((n, 3))
    for k in range(n):
        rnea[k] = pin.rnea(model, data, q[k], v[k], a[k])
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        for i, fid in enumerate(foot_ids):
            feet[k, i] = data.oMf[fid].translation
            jac[k, i] = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            contact[k] += jac[k, i].T @ forces[k, i]
        com[k] = pin.centerOfMass(model, data, q[k], False)
    foot_vel = np.einsum("nfij,nj->nfi", jac, v)
    return GridDynamics(rnea, contact, feet, jac, foot_vel, com)


def resample(
    model: pin.Model,
    t: NDArray[np.float64],
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    per_interval: int,
) -> tuple[NDArray[np.float64], ...]:
    """Dense samples of the constant-tangent-acceleration rule between knots.

    Returns ``(t, q, v, a, interval, s)`` with ``per_interval`` samples in each knot interval
    ``[t_k, t_k+1)`` plus the last knot; ``interval[j]`` is the knot ``k`` a sample starts from
    and ``s[j]`` its offset [s].
    """
    ts, qs, vs, as_, ks, ss = [], [], [], [], [], []
    for k in range(len(t) - 1):
        dt = t[k + 1] - t[k]
        for j in range(per_interval):
            s = dt * j / per_interval
            ts.append(t[k] + s)
            qs.append(pin.integrate(model, q[k], v[k] * s + 0.5 * a[k] * s * s))
            vs.append(v[k] + a[k] * s)
            as_.append(a[k])
            ks.append(k)
            ss.append(s)
    ts.append(t[-1])
    qs.append(q[-1])
    vs.append(v[-1])
    as_.append(a[-1])
    ks.append(len(t) - 1)
    ss.append(0.0)
    return tuple(np.asarray(x) for x in (ts, qs, vs, as_, ks, ss))
