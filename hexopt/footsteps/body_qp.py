r"""Body pose refinement: a small QP, solved with OSQP, per phase of a footstep plan.

Given the footholds at the end of a phase, the search's level body pose ``(x, y, z, yaw)`` is
corrected by ``δ = (dx, dy, dz, roll, pitch)`` (yaw stays). The feet in the base frame are
linearised about the search pose, ``p_l(δ) ≈ r_l - R_zᵀ δc + [r_l]_× ω`` with ``ω = (roll,
pitch, 0)``, and the QP

.. math::

    \min_δ \; w_w Σ_l \|p_l(δ) - p_l^{nom}\|^2 + w_c \|c_{xy}(δ) - c^*\|^2
        + w_a \|(roll, pitch) - (roll^*, pitch^*)\|^2 + w_h (z - z^*)^2

    \text{s.t. } A_k c_{xy}(δ) \le b_k - m,\; A_{k+1} c_{xy}(δ) \le b_{k+1} - m,\;
        |δ| \le δ_{max}

centres the feet in their workspaces, the centre of mass ``c`` over the support polygons of
this phase and the next (``c*``: the mean of their stance feet; both with margin ``m``),
levels the body to the plane fitted through the footholds (``roll*``, ``pitch*``) at the
nominal height above it (``z*``). The refined pose is accepted only if every foot is
reachable (exactly, through the reach map, with the full rotation) and both margins hold;
otherwise ``δ`` is halved, down to the search pose itself, which satisfied everything.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp
from numpy.typing import NDArray

from hexopt.footsteps.frames import rotation_zyx
from hexopt.footsteps.support import support_halfplanes
from hexopt.footsteps.walker import LegGeometry

#: Trust region of the linearisation: |dx|, |dy|, |dz| [m] and |roll|, |pitch| [rad].
DELTA_MAX = np.array([0.03, 0.03, 0.03, 0.3, 0.3])
W_WORKSPACE, W_COM, W_LEVEL, W_HEIGHT, W_REG = 1.0, 4.0, 2.0, 4.0, 1e-4


def feet_in_base(
    feet: NDArray[np.float64], position: NDArray[np.float64], rpy: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``[n, 3]`` world feet expressed in the base frame of the pose ``(position, rpy)``."""
    rotation = rotation_zyx(*rpy)
    return (np.asarray(feet) - position) @ rotation


@dataclass(frozen=True)
class RefinedPose:
    """Result of :func:`refine_body_pose`.

    Attributes:
        position: Base position [m].
        rpy: Roll, pitch, yaw [rad].
        status: OSQP status (``"solved"``, …).
        scale: Fraction of the QP step that was accepted (1 full, 0 search pose kept).
        margin: Smallest stability margin over both polygons at the accepted pose [m].

    """

    position: NDArray[np.float64]
    rpy: NDArray[np.float64]
    status: str
    scale: float
    margin: float


def com_xy(
    geom: LegGeometry,
    feet: NDArray[np.float64],
    position: NDArray[np.float64],
    rpy: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Return the ground projection [m] of the centre of mass for a whole stance.

    The feet are on ``feet`` (world) and the base at ``position``, ``rpy``; the legs' share of
    the mass moves with the feet (:meth:`LegGeometry.com_in_base`).
    """
    rotation = rotation_zyx(*rpy)
    local = geom.com_in_base(feet_in_base(feet, position, rpy))
    return (np.asarray(position) + rotation @ local)[:2]


def terrain_attitude(feet: NDArray[np.float64], yaw: float) -> tuple[float, float, float, float]:
    """Fit ``z = a x + b y + c`` through the feet; return ``(roll*, pitch*, a, b)`` for ``yaw``."""
    design = np.column_stack([feet[:, 0], feet[:, 1], np.ones(len(feet))])
    normal = design.T @ design
    if abs(np.linalg.det(normal)) < 1e-12:  # feet on a line: no plane, keep level
        a = b = 0.0
    else:
        a, b, _ = np.linalg.solve(normal, design.T @ feet[:, 2])
    slope_x = a * np.cos(yaw) + b * np.sin(yaw)
    slope_y = -a * np.sin(yaw) + b * np.cos(yaw)
    return float(np.arctan(slope_y)), float(-np.arctan(slope_x)), float(a), float(b)


def refine_body_pose(
    geom: LegGeometry,
    feet: NDArray[np.float64],
    stance_now: NDArray[np.bool_],
    stance_next: NDArray[np.bool_],
    position: NDArray[np.float64],
    yaw: float,
    margin: float,
    fix_xy: bool = False,
    tilt: tuple[float, float] = (0.0, 0.0),
) -> RefinedPose:
    """Refine a search pose with the body QP (see the module doc).

    Args:
        geom: The robot's search geometry.
        feet: ``[n_legs, 3]`` world footholds at the end of the phase [m].
        stance_now: ``[n_legs]`` feet down during this phase.
        stance_next: ``[n_legs]`` feet down during the next phase.
        position: Search pose base position [m].
        yaw: Search pose yaw [rad].
        margin: Required stability margin [m].
        fix_xy: Keep the horizontal position (refine height and attitude only), e.g. for the
            last phase, which must end in the goal region.
        tilt: Search pose ``(roll, pitch)`` [rad], the linearisation point.

    Returns:
        The accepted pose; ``scale = 0`` means the QP step was rejected and the search pose kept.

    """
    position = np.asarray(position, dtype=float)
    feet = np.asarray(feet, dtype=float)
    roll0, pitch0 = float(tilt[0]), float(tilt[1])
    rotation = rotation_zyx(roll0, pitch0, yaw)
    r = (feet - position) @ rotation  # base-frame feet at the search pose
    n = len(feet)
    jac = np.zeros((n, 3, 5))
    jac[:, :, :3] = -rotation.T
    jac[:, :, 3] = np.stack([np.zeros(n), r[:, 2], -r[:, 1]], axis=1)  # [r]x e_x
    jac[:, :, 4] = np.stack([-r[:, 2], np.zeros(n), r[:, 0]], axis=1)  # [r]x e_y
    roll_t, pitch_t, a, b = terrain_attitude(feet, yaw)
    plane_z = float(np.mean(feet[:, 2]) + a * (position[0] - feet[:, 0].mean()))
    plane_z += b * (position[1] - feet[:, 1].mean())
    z_target = plane_z + geom.body_height
    com0 = com_xy(geom, feet, position, np.array([roll0, pitch0, yaw]))
    centre = 0.5 * (feet[stance_now, :2].mean(axis=0) + feet[stance_next, :2].mean(axis=0))
    # Quadratic cost 0.5 δᵀ P δ + qᵀ δ, from sums of weighted squared residuals J δ - e.
    rows, targets, weights = [], [], []
    for k in range(n):
        rows.append(jac[k])
        targets.append(geom.nominal_feet[k] - r[k])
        weights.append(np.full(3, W_WORKSPACE / n))
    sel = np.zeros((2, 5))
    sel[0, 0] = sel[1, 1] = 1.0
    rows += [sel, np.eye(5)[3:5], np.eye(5)[2:3], np.eye(5)]
    targets += [centre - com0, np.array([roll_t - roll0, pitch_t - pitch0])]
    targets += [np.array([z_target - position[2]])]
    targets += [np.zeros(5)]
    weights += [np.full(2, W_COM), np.full(2, W_LEVEL), np.full(1, W_HEIGHT), np.full(5, W_REG)]
    J, e, w = np.vstack(rows), np.concatenate(targets), np.concatenate(weights)
    P = 2.0 * J.T @ (w[:, None] * J)
    q = -2.0 * J.T @ (w * e)
    planes = [support_halfplanes(feet[stance]) for stance in (stance_now, stance_next)]
    A_xy = np.vstack([A for A, _ in planes])
    upper = np.concatenate([b - margin - A @ com0 for A, b in planes])
    bound = DELTA_MAX.copy()
    if fix_xy:
        bound[:2] = 0.0
    result = _workspace(len(upper)).solve(P, q, A_xy, upper, bound)
    status = str(result.info.status)
    delta = np.asarray(result.x, dtype=float) if status == "solved" else np.zeros(5)
    if not np.all(np.isfinite(delta)):
        delta, status = np.zeros(5), "non-finite"
    for scale in (1.0, 0.5, 0.25, 0.0):
        d = delta * scale
        pos = position + d[:3]
        rpy = np.array([roll0 + d[3], pitch0 + d[4], yaw])
        ok, worst = _feasible(geom, feet, planes, pos, rpy, margin)
        if ok or scale == 0.0:
            return RefinedPose(pos, rpy, status, scale, worst)
    raise AssertionError("unreachable")  # pragma: no cover


class _Workspace:
    """One OSQP problem of fixed sparsity, updated in place for every body QP.

    Constraint rows: up to ``rows`` support half-planes on ``(dx, dy)`` (padded with inactive
    rows), then the five bounds ``|δ| <= δ_max``. Setting OSQP up once and only updating its
    numbers makes each body QP cost tens of microseconds instead of a full setup.
    """

    def __init__(self, rows: int) -> None:
        self.rows = rows
        # Column-major pattern of A: columns 0 and 1 dense in the half-plane rows + their
        # bound row; columns 2..4 only their bound row.
        indices = np.concatenate(
            [np.r_[np.arange(rows), rows], np.r_[np.arange(rows), rows + 1]]
            + [np.array([rows + j]) for j in range(2, 5)]
        )
        indptr = np.array([0, rows + 1, 2 * rows + 2, 2 * rows + 3, 2 * rows + 4, 2 * rows + 5])
        self._A = sp.csc_matrix((np.ones(len(indices)), indices, indptr), shape=(rows + 5, 5))
        self._P = sp.csc_matrix(np.triu(np.ones((5, 5))))
        self._solver = osqp.OSQP()
        self._solver.setup(
            self._P, np.zeros(5), self._A, np.full(rows + 5, -np.inf), np.full(rows + 5, np.inf),
            verbose=False, eps_abs=1e-7, eps_rel=1e-7, polishing=False, warm_starting=False,
        )  # fmt: skip

    def solve(
        self,
        P: NDArray[np.float64],
        q: NDArray[np.float64],
        A_xy: NDArray[np.float64],
        upper: NDArray[np.float64],
        bound: NDArray[np.float64],
    ) -> Any:
        """Solve with cost ``0.5 δᵀPδ + qᵀδ``, ``A_xy δ[:2] <= upper``, ``|δ| <= bound``."""
        m = len(upper)
        col0 = np.zeros(self.rows)
        col1 = np.zeros(self.rows)
        col0[:m], col1[:m] = A_xy[:, 0], A_xy[:, 1]
        Ax = np.concatenate([col0, [1.0], col1, [1.0], [1.0, 1.0, 1.0]])
        u = np.full(self.rows + 5, np.inf)
        u[:m] = upper
        u[self.rows :] = bound
        lo = np.full(self.rows + 5, -np.inf)
        lo[self.rows :] = -bound
        cols, rows = np.tril_indices(5)  # (row, col) of the upper triangle, column by column
        Px = P[rows, cols]
        self._solver.update(Px=Px, q=q, Ax=Ax, l=lo, u=u)
        return self._solver.solve(raise_error=False)


_WORKSPACES: dict[int, _Workspace] = {}


def _workspace(rows: int) -> _Workspace:
    size = max(16, 1 << (rows - 1).bit_length())
    if size not in _WORKSPACES:
        _WORKSPACES[size] = _Workspace(size)
    return _WORKSPACES[size]


def _feasible(
    geom: LegGeometry,
    feet: NDArray[np.float64],
    planes: list[tuple[NDArray[np.float64], NDArray[np.float64]]],
    position: NDArray[np.float64],
    rpy: NDArray[np.float64],
    margin: float,
) -> tuple[bool, float]:
    """Check the exact reach of every foot and the margin in both support polygons."""
    local = feet_in_base(feet, position, rpy)
    reach_ok = bool(geom.reach.contains(np.arange(geom.n_legs), local).all())
    com = com_xy(geom, feet, position, rpy)
    worst = min(float(np.min(b - A @ com)) for A, b in planes)  # = the stability margin
    return reach_ok and worst >= margin - 1e-9, worst
