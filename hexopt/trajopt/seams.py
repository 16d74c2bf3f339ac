"""Continuity of a stitched trajectory at the seams between receding-horizon windows.

At a seam knot ``k`` (the first knot of window ``i+1``, the end of window ``i``'s kept part)
the stitched trajectory takes ``q_k, v_k, a_k, f_k`` from window ``i+1`` and the interval
``k-1 → k`` from window ``i``. It is continuous and dynamically consistent there when

* **state jump**: window ``i+1`` started from the state window ``i`` reached at ``k``
  (``pin.difference`` of the configurations, difference of the velocities) — zero by
  construction, since that state is fixed in window ``i+1``'s NLP;
* **integration**: ``q_k, v_k`` follow from ``q_k-1, v_k-1, a_k-1`` by the file's rule
  (constant tangent-space acceleration over the interval);
* **base wrench**: the base rows of ``RNEA(q_k, v_k, a_k) − Σ Jᵢᵀ fᵢ`` vanish (the forces at
  the seam realise the seam's motion).

The acceleration and the forces may jump at a seam, as they may at every knot (the
acceleration is piecewise constant); the jump of the forces is reported, not limited. The
tolerances are those of the independent verifier (:mod:`hexopt.verify.verify`), which checks
the whole stitched trajectory again; this module is the optimiser's own account, per seam.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

GRAVITY = 9.81
STATE_TOL = 1e-9  # [m, rad, m/s, rad/s] the fixed initial state is copied, not solved for
INTEGRATION_TOL = 1e-6  # [m, rad, m/s, rad/s] as the verifier's integration check
WRENCH_REL_TOL = 1e-4  # base-wrench residual relative to m·g, as the verifier's


@dataclass(frozen=True)
class SeamCheck:
    """Continuity facts of one seam.

    Attributes:
        knot: Global index of the seam knot; time: its time [s].
        state_jump: Largest ``|Δq|, |Δv|`` between the state window ``i`` reached at the seam
            and window ``i+1``'s initial state [m, rad, m/s, rad/s].
        integration_residual: Largest error of ``q_k, v_k`` against the integration rule from
            knot ``k-1`` [m, rad, m/s, rad/s].
        wrench_residual: Base-wrench residual at the seam knot / ``m·g``.
        force_jump: Largest change of a foot's force at the seam between the two windows'
            solutions, / ``m·g`` (reported only).

    """

    knot: int
    time: float
    state_jump: float
    integration_residual: float
    wrench_residual: float
    force_jump: float

    @property
    def passed(self) -> bool:
        """State, integration and base wrench within their tolerances."""
        return (
            self.state_jump <= STATE_TOL
            and self.integration_residual <= INTEGRATION_TOL
            and self.wrench_residual <= WRENCH_REL_TOL
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "knot": self.knot,
            "time": self.time,
            "state_jump": self.state_jump,
            "integration_residual": self.integration_residual,
            "wrench_residual": self.wrench_residual,
            "force_jump": self.force_jump,
            "passed": self.passed,
        }

    def __str__(self) -> str:
        verdict = "ok" if self.passed else "DISCONTINUOUS"
        return (
            f"seam at knot {self.knot} (t={self.time:.3f} s): {verdict}, state jump "
            f"{self.state_jump:.1e}, integration {self.integration_residual:.1e}, "
            f"base wrench {self.wrench_residual:.1e} m·g, force jump {self.force_jump:.2f} m·g"
        )


def check_seam(
    robot: Robot,
    t: NDArray[np.float64],
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
    forces: NDArray[np.float64],
    knot: int,
    before: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
) -> SeamCheck:
    """Check the stitched knots ``t, q, v, a, forces [N, nf, 3] [N]`` at seam ``knot``.

    Args:
        robot: The robot.
        t: ``[N]`` knot times [s] of the stitched knots.
        q: ``[N, nq]`` configurations.
        v: ``[N, nv]`` velocities.
        a: ``[N, nv]`` accelerations.
        forces: ``[N, nf, 3]`` contact forces [N].
        knot: Global index of the seam knot (> 0).
        before: ``(q, v, forces)`` window ``i`` itself had at the seam knot.

    """
    model, data = robot.model, robot.model.createData()
    weight = float(robot.mass) * GRAVITY
    k = knot
    q_before, v_before, f_before = before
    state_jump = max(
        float(np.abs(pin.difference(model, q_before, q[k])).max()),
        float(np.abs(v_before - v[k]).max()),
    )
    dt = float(t[k] - t[k - 1])
    q_rule = pin.integrate(model, q[k - 1], v[k - 1] * dt + 0.5 * a[k - 1] * dt * dt)
    integration = max(
        float(np.abs(pin.difference(model, q_rule, q[k])).max()),
        float(np.abs(v[k - 1] + a[k - 1] * dt - v[k]).max()),
    )
    generalised = pin.rnea(model, data, q[k], v[k], a[k]).copy()
    pin.computeJointJacobians(model, data, q[k])
    pin.updateFramePlacements(model, data)
    for i, frame in enumerate(robot.foot_frame_ids):
        jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        generalised -= jac.T @ forces[k, i]
    wrench = float(np.abs(generalised[:6]).max()) / weight
    force_jump = float(np.linalg.norm(f_before - forces[k], axis=-1).max()) / weight
    return SeamCheck(k, float(t[k]), state_jump, integration, wrench, force_jump)
