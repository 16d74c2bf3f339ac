r"""Contact forces of the dense resample that realise the dynamics between knots.

The NLP enforces the base rows of the inverse dynamics at the knots only. Between knots the
motion follows the integration rule exactly, so the base wrench ``RNEA_b(q, v, a)`` it needs is
known; here each dense sample gets the forces closest to the linear interpolation of the knot
forces that realise it inside a 16-sided pyramid inscribed in the friction cone, with a minimum
normal force (the verifier's exact cone contains that pyramid), by a small OSQP QP:

.. math:: \min_f \lVert f - f_{lin} \rVert^2 \ \text{s.t.}\ J_b^\top f = \mathrm{RNEA}_b,\
    f \in \mathcal{K}, \ f_n \ge f_{min}

A sample whose QP has no solution keeps the interpolated forces and is counted in ``failed``.
"""

from __future__ import annotations

import numpy as np
import osqp
import scipy.sparse as sp
from numpy.typing import NDArray

from hexopt.robot.contact_geometry import pyramid_rows

N_SIDES = 16  # faces of the pyramid inscribed in the friction cone


def distribute_forces(
    base_jacobians: NDArray[np.float64],
    base_rnea: NDArray[np.float64],
    normals: NDArray[np.float64],
    target: NDArray[np.float64],
    mu: float,
    min_normal: float,
    *,
    torques: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> NDArray[np.float64] | None:
    """Forces ``[ns, 3]`` realising ``base_rnea`` [6] nearest ``target``, or None if none exist.

    With torque limits, the joint torques are kept within them too; when no such forces exist,
    the forces without the torque rows are returned (the torques then exceed a limit and the
    verifier says so).

    Args:
        base_jacobians: ``[ns, 3, 6]`` base columns of the stance feet's linear Jacobians.
        base_rnea: Base rows of RNEA(q, v, a) [N, N·m].
        normals: ``[ns, 3]`` unit terrain normals.
        target: ``[ns, 3]`` forces to stay close to [N].
        mu: Friction coefficient.
        min_normal: Minimum normal force [N].
        torques: ``(joint_jacobians [ns, 3, nj], joint_rnea [nj], limits [nj])``: the joint
            columns of the stance feet's Jacobians, the joint rows of RNEA(q, v, a) [N·m] and
            the effort limits [N·m]; the torques are ``joint_rnea − Σ Jᵢᵀ fᵢ``.
    """
    if len(target) == 0:
        return None
    if torques is not None:
        found = _solve(base_jacobians, base_rnea, normals, target, mu, min_normal, torques)
        if found is not None:
            return found
    return _solve(base_jacobians, base_rnea, normals, target, mu, min_normal, None)


def _solve(
    base_jacobians: NDArray[np.float64],
    base_rnea: NDArray[np.float64],
    normals: NDArray[np.float64],
    target: NDArray[np.float64],
    mu: float,
    min_normal: float,
    torques: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None,
) -> NDArray[np.float64] | None:
    ns = len(target)
    eq = np.hstack([base_jacobians[i].T for i in range(ns)])
    cone = sp.block_diag([pyramid_rows(normals[i], mu, N_SIDES) for i in range(ns)])
    blocks = [sp.csc_matrix(eq), cone]
    lower = np.r_[base_rnea, np.tile(np.r_[min_normal, np.zeros(N_SIDES)], ns)]
    upper = np.r_[base_rnea, np.full((N_SIDES + 1) * ns, np.inf)]
    if torques is not None:
        joint_jac, joint_rnea, limits = torques
        blocks.append(sp.csc_matrix(np.hstack([joint_jac[i].T for i in range(ns)])))
        lower = np.r_[lower, joint_rnea - limits]
        upper = np.r_[upper, joint_rnea + limits]
    a_all = sp.vstack(blocks).tocsc()
    solver = osqp.OSQP()
    solver.setup(
        sp.identity(3 * ns, format="csc"), -target.ravel(), a_all, lower, upper,
        verbose=False, eps_abs=1e-10, eps_rel=1e-10, max_iter=20000, polishing=True,
    )  # fmt: skip
    result = solver.solve(raise_error=False)
    if result.x is None or not np.all(np.isfinite(result.x)):
        return None
    forces = result.x.reshape(ns, 3)
    if np.abs(eq @ result.x - base_rnea).max() > 1e-6 * max(1.0, np.abs(base_rnea).max()):
        return None
    if torques is not None:
        joint_jac, joint_rnea, limits = torques
        tau = joint_rnea - np.hstack([joint_jac[i].T for i in range(ns)]) @ result.x
        if np.any(np.abs(tau) > limits * (1.0 + 1e-6)):
            return None
    return forces
