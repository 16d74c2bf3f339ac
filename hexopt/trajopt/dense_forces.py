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

#: ``(joint_jacobians [ns, 3, nj], joint_rnea [nj], limits [nj])``, see
#: :meth:`ForceDistributor.distribute`.
TorqueRows = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def distribute_forces(
    base_jacobians: NDArray[np.float64],
    base_rnea: NDArray[np.float64],
    normals: NDArray[np.float64],
    target: NDArray[np.float64],
    mu: float,
    min_normal: float,
    *,
    torques: TorqueRows | None = None,
) -> NDArray[np.float64] | None:
    """Forces ``[ns, 3]`` realising ``base_rnea`` [6] nearest ``target``, or None if none exist.

    One sample on its own; a resample of many samples uses one :class:`ForceDistributor`, which
    keeps its QPs between them. Arguments as :meth:`ForceDistributor.distribute`.
    """
    return ForceDistributor(mu, min_normal).distribute(
        base_jacobians, base_rnea, normals, target, torques=torques
    )


class ForceDistributor:
    """The dense samples' force QPs of one resample, one OSQP solver per QP shape.

    Consecutive samples have QPs of the same shape (stance feet, torque rows) and nearly the
    same data, so a shape's solver is set up once and then given each sample's matrices and
    vectors (``OSQP.update``), starting from the previous sample's solution. Setting up a new
    OSQP solver per sample cost about 2 ms, several times the solve.

    Args:
        mu: Friction coefficient.
        min_normal: Minimum normal force [N].
    """

    def __init__(self, mu: float, min_normal: float) -> None:
        self.mu = float(mu)
        self.min_normal = float(min_normal)
        self._solvers: dict[tuple[int, int], tuple[osqp.OSQP, NDArray[np.intp], NDArray[np.intp]]]
        self._solvers = {}
        self._pyramids: dict[bytes, NDArray[np.float64]] = {}

    def distribute(
        self,
        base_jacobians: NDArray[np.float64],
        base_rnea: NDArray[np.float64],
        normals: NDArray[np.float64],
        target: NDArray[np.float64],
        *,
        torques: TorqueRows | None = None,
    ) -> NDArray[np.float64] | None:
        """Forces ``[ns, 3]`` realising ``base_rnea`` [6] nearest ``target``, or None if none exist.

        With torque limits, the joint torques are kept within them too; when no such forces
        exist, the forces without the torque rows are returned (the torques then exceed a limit
        and the verifier says so).

        Args:
            base_jacobians: ``[ns, 3, 6]`` base columns of the stance feet's linear Jacobians.
            base_rnea: Base rows of RNEA(q, v, a) [N, N·m].
            normals: ``[ns, 3]`` unit terrain normals.
            target: ``[ns, 3]`` forces to stay close to [N].
            torques: ``(joint_jacobians [ns, 3, nj], joint_rnea [nj], limits [nj])``: the joint
                columns of the stance feet's Jacobians, the joint rows of RNEA(q, v, a) [N·m]
                and the effort limits [N·m]; the torques are ``joint_rnea − Σ Jᵢᵀ fᵢ``.
        """
        if len(target) == 0:
            return None
        if torques is not None:
            found = self._solve(base_jacobians, base_rnea, normals, target, torques)
            if found is not None:
                return found
        return self._solve(base_jacobians, base_rnea, normals, target, None)

    def _pyramid(self, normal: NDArray[np.float64]) -> NDArray[np.float64]:
        key = np.asarray(normal, dtype=float).tobytes()
        if key not in self._pyramids:
            self._pyramids[key] = pyramid_rows(normal, self.mu, N_SIDES)
        return self._pyramids[key]

    def _solver(
        self, a: NDArray[np.float64], q: NDArray[np.float64], lower: NDArray[np.float64],
        upper: NDArray[np.float64], ns: int, nj: int,
    ) -> osqp.OSQP:  # fmt: skip
        """The solver of this QP shape, holding this sample's data (set up on first use)."""
        key = (ns, nj)
        if key in self._solvers:
            solver, row_index, cols = self._solvers[key]
            solver.update(q=q, l=lower, u=upper, Ax=a[row_index, cols])
            return solver
        rows = N_SIDES + 1
        pattern = np.zeros(a.shape, dtype=bool)  # every entry a sample may fill
        pattern[:6] = True
        pattern[6 + rows * ns :] = True
        for i in range(ns):
            pattern[6 + rows * i : 6 + rows * (i + 1), 3 * i : 3 * i + 3] = True
        cols, row_index = np.nonzero(pattern.T)  # CCS order: by column, then row
        solver = osqp.OSQP()
        solver.setup(
            sp.identity(3 * ns, format="csc"), q,
            sp.csc_matrix((a[row_index, cols], (row_index, cols)), shape=a.shape), lower, upper,
            verbose=False, eps_abs=1e-10, eps_rel=1e-10, max_iter=20000, polishing=True,
        )  # fmt: skip
        self._solvers[key] = (solver, row_index, cols)
        return solver

    def _solve(
        self,
        base_jacobians: NDArray[np.float64],
        base_rnea: NDArray[np.float64],
        normals: NDArray[np.float64],
        target: NDArray[np.float64],
        torques: TorqueRows | None,
    ) -> NDArray[np.float64] | None:
        ns = len(target)
        rows = N_SIDES + 1
        nj = 0 if torques is None else len(torques[1])
        a = np.zeros((6 + rows * ns + nj, 3 * ns))
        a[:6] = np.transpose(base_jacobians, (2, 0, 1)).reshape(6, 3 * ns)  # [J_0ᵀ J_1ᵀ ...]
        for i in range(ns):
            a[6 + rows * i : 6 + rows * (i + 1), 3 * i : 3 * i + 3] = self._pyramid(normals[i])
        lower = np.r_[base_rnea, np.tile(np.r_[self.min_normal, np.zeros(N_SIDES)], ns)]
        upper = np.r_[base_rnea, np.full(rows * ns, np.inf)]
        if torques is not None:
            joint_jac, joint_rnea, limits = torques
            a[6 + rows * ns :] = np.transpose(joint_jac, (2, 0, 1)).reshape(nj, 3 * ns)
            lower = np.r_[lower, joint_rnea - limits]
            upper = np.r_[upper, joint_rnea + limits]
        solver = self._solver(a, -target.ravel(), lower, upper, ns, nj)
        result = solver.solve(raise_error=False)
        if result.x is None or not np.all(np.isfinite(result.x)):
            return None
        forces = result.x.reshape(ns, 3)
        if np.abs(a[:6] @ result.x - base_rnea).max() > 1e-6 * max(1.0, np.abs(base_rnea).max()):
            return None
        if torques is not None:
            tau = torques[1] - a[6 + rows * ns :] @ result.x
            if np.any(np.abs(tau) > torques[2] * (1.0 + 1e-6)):
                return None
        return forces.copy()
