r"""A second opinion on the contact forces: an OSQP QP that ignores the NLP's forces.

At one knot, given only ``(q, v, a)``, find stance forces ``f`` inside a friction pyramid
inscribed in the cone (``n_sides`` faces, so every force it finds is inside the exact cone) that
realise the base rows of the inverse dynamics:

.. math::

    \min_{f, r} \tfrac12 \lVert r \rVert^2 + \tfrac{\epsilon}{2} \lVert f \rVert^2
    \quad \text{s.t.} \quad J_{b}^\top f - r = \mathrm{RNEA}_{b}(q, v, a),
    \quad f \in \mathcal{K}_\mu

A residual ``‖r‖`` near zero proves the motion is realisable by friction-cone contact forces.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp
from numpy.typing import NDArray

from hexopt.robot.contact_geometry import pyramid_rows


@dataclass(frozen=True)
class ForceQPResult:
    """Result of one contact-force QP.

    Attributes:
        forces: ``[n_stance, 3]`` world forces found [N].
        residual: ``‖J_bᵀ f − RNEA_b‖_∞`` of those forces [N, N·m].
        status: OSQP's status string.

    """

    forces: NDArray[np.float64]
    residual: float
    status: str


#: Inputs at or beyond this magnitude are refused (OSQP treats 1e30 as infinity).
QP_INPUT_LIMIT = 1e20
#: OSQP's tolerances before polishing. Polishing solves the KKT system of the active set ADMM
#: found, so a polished solution is exact whatever the tolerance: on the default problem's 127
#: knots 1e-8 gives the same forces bit for bit as 1e-10, in a hundred iterations instead of
#: some 34 000 (ε = 1e-9 makes the QP ill-conditioned for ADMM).
ACCURACY = 1e-8
#: The tolerances when polishing fails: then ADMM's own iterate is the answer.
ACCURACY_UNPOLISHED = 1e-10
#: OSQP's ``status_polish`` of a successful polish.
POLISHED = 1


def solve_force_qp(
    base_jacobians: NDArray[np.float64],
    base_rnea: NDArray[np.float64],
    normals: NDArray[np.float64],
    mu: float,
    *,
    n_sides: int = 16,
    regularisation: float = 1e-9,
) -> ForceQPResult:
    """Find friction-pyramid forces realising the base wrench at one knot.

    Args:
        base_jacobians: ``[n_stance, 3, 6]`` base columns of the stance feet's linear Jacobians.
        base_rnea: ``[6]`` base rows of RNEA(q, v, a).
        normals: ``[n_stance, 3]`` terrain normals at the stance feet.
        mu: Friction coefficient.
        n_sides: Faces of the inscribed pyramid.
        regularisation: Weight ε of the force norm (picks one of many exact solutions).

    """
    ns = len(base_jacobians)
    if ns == 0:
        return ForceQPResult(np.zeros((0, 3)), float(np.abs(base_rnea).max()), "no stance feet")
    nf = 3 * ns
    data = (base_jacobians, base_rnea, normals)
    if not all(np.all(np.abs(x) < QP_INPUT_LIMIT) for x in data):  # also catches NaN
        return ForceQPResult(np.full((ns, 3), np.nan), float("inf"), "input out of range")
    a_base = np.hstack([base_jacobians[i].T for i in range(ns)])  # [6, 3 ns]
    p = sp.diags(np.r_[np.full(nf, regularisation), np.ones(6)]).tocsc()
    eq = sp.hstack([sp.csc_matrix(a_base), -sp.identity(6)])
    cone = sp.block_diag([pyramid_rows(normals[i], mu, n_sides) for i in range(ns)])
    cone = sp.hstack([cone, sp.csc_matrix((cone.shape[0], 6))])
    a_all = sp.vstack([eq, cone]).tocsc()
    lower = np.r_[base_rnea, np.zeros(cone.shape[0])]
    upper = np.r_[base_rnea, np.full(cone.shape[0], np.inf)]
    try:
        result = _solve(p, a_all, lower, upper, ACCURACY)
        if result.info.status_polish != POLISHED:  # no exact active-set solution: ADMM's own
            result = _solve(p, a_all, lower, upper, ACCURACY_UNPOLISHED)
    except (ValueError, osqp.OSQPException) as error:  # data OSQP refuses: no forces found
        return ForceQPResult(np.full((ns, 3), np.nan), float("inf"), f"OSQP error {error}")
    status = str(result.info.status)
    if result.x is None or not np.all(np.isfinite(result.x)):
        return ForceQPResult(np.full((ns, 3), np.nan), float("inf"), status)
    forces = result.x[:nf].reshape(ns, 3)
    residual = float(np.abs(a_base @ result.x[:nf] - base_rnea).max())
    return ForceQPResult(forces, residual, status)


def _solve(p: sp.csc_matrix, a: sp.csc_matrix, lower: NDArray[np.float64],
           upper: NDArray[np.float64], accuracy: float) -> Any:  # fmt: skip
    solver = osqp.OSQP()
    solver.setup(
        p, np.zeros(p.shape[0]), a, lower, upper,
        verbose=False, eps_abs=accuracy, eps_rel=accuracy, max_iter=50000, polishing=True,
    )  # fmt: skip
    return solver.solve(raise_error=False)
