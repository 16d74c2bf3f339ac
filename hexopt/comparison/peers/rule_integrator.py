r"""A Crocoddyl action model that integrates by the trajectory file's rule.

Crocoddyl's own integrators (symplectic Euler, Runge–Kutta) do not follow the rule a hexopt
trajectory file states and ``hexopt verify`` checks to 1e-6: constant tangent-space
acceleration on each knot interval,

.. math:: v_{k+1} = v_k + a_k\,\Delta t, \qquad
    q_{k+1} = q_k \oplus (v_k\,\Delta t + \tfrac12 a_k\,\Delta t^2),

with :math:`a_k` the contact-constrained forward dynamics at :math:`(q_k, v_k, u_k)`. This model
wraps a differential action model and integrates it by that rule, with its exact derivatives
(chain rule through :meth:`StateMultibody.Jintegrate`), so a converged Crocoddyl or mim-solvers
solution *is* a trajectory in the file's sense. Its cost is the differential cost times
:math:`\Delta t`; its constraints are the differential model's, as in Crocoddyl's Euler model.
"""

from __future__ import annotations

from typing import Any

import crocoddyl
import numpy as np


def _constraint_bounds(differential: Any) -> tuple[np.ndarray, np.ndarray]:
    """Copies of the bounds of ``differential``'s constraints.

    Crocoddyl's constraint manager sizes its bound vectors when a constraint is added but fills
    them only in ``calc``: read before, they are uninitialised memory (bounds read that way made
    mim-solvers' CSQP diverge: NaN constraint norms, steps of 1e248). So one ``calc`` at the
    neutral state first; the bounds do not depend on the state.
    """
    data = differential.createData()
    differential.calc(data, differential.state.zero(), np.zeros(differential.nu))
    lb = np.array(differential.g_lb, dtype=float, copy=True)
    ub = np.array(differential.g_ub, dtype=float, copy=True)
    if not (np.all(lb <= ub) and not np.isnan(lb).any() and not np.isnan(ub).any()):
        raise ValueError("the differential model's constraint bounds are not ordered numbers")
    return lb, ub


class ConstantAccelerationData(crocoddyl.ActionDataAbstract):  # type: ignore[misc]
    """Data of :class:`ConstantAccelerationIntegrator` (holds the differential model's data)."""

    def __init__(self, model: ConstantAccelerationIntegrator) -> None:
        """Create the data of ``model``."""
        crocoddyl.ActionDataAbstract.__init__(self, model)
        self.differential = model.differential.createData()


class ConstantAccelerationIntegrator(crocoddyl.ActionModelAbstract):  # type: ignore[misc]
    """Integrate a differential action model over ``dt`` [s] with constant acceleration.

    Args:
        differential: The continuous-time model (e.g. contact forward dynamics).
        dt: Interval length [s], > 0.
    """

    def __init__(self, differential: Any, dt: float) -> None:
        """Wrap ``differential`` with the interval ``dt`` [s]."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        crocoddyl.ActionModelAbstract.__init__(
            self, differential.state, differential.nu, differential.nr, differential.ng,
            differential.nh,
        )  # fmt: skip
        self.differential = differential
        self.dt = float(dt)
        if differential.ng:
            self.g_lb, self.g_ub = _constraint_bounds(differential)
        if differential.has_control_limits:
            self.u_lb = np.array(differential.u_lb, dtype=float, copy=True)
            self.u_ub = np.array(differential.u_ub, dtype=float, copy=True)

    def createData(self) -> ConstantAccelerationData:  # noqa: N802 - Crocoddyl's API
        """Create this model's data."""
        return ConstantAccelerationData(self)

    def _step(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        nv, dt = self.state.nv, self.dt
        return np.concatenate([x[-nv:] * dt + 0.5 * a * dt * dt, a * dt])

    def calc(
        self, data: ConstantAccelerationData, x: np.ndarray, u: np.ndarray | None = None
    ) -> None:
        """Next state, cost and constraint values at ``(x, u)`` (``u=None``: at rest, no step)."""
        dd = data.differential
        if u is None:
            self.differential.calc(dd, x)
            data.xnext, data.cost = x, dd.cost
        else:
            self.differential.calc(dd, x, u)
            data.xnext = self.state.integrate(x, self._step(x, dd.xout))
            data.cost = self.dt * dd.cost
        data.r = dd.r
        data.g = dd.g
        data.h = dd.h

    def calcDiff(  # noqa: N802 - Crocoddyl's API
        self, data: ConstantAccelerationData, x: np.ndarray, u: np.ndarray | None = None
    ) -> None:
        """Derivatives of the next state, the cost and the constraints at ``(x, u)``."""
        dd = data.differential
        if u is None:
            self.differential.calcDiff(dd, x)
            data.Fx = np.eye(self.state.ndx)
            data.Lx, data.Lxx = dd.Lx, dd.Lxx
            data.Gx, data.Hx = dd.Gx, dd.Hx
            return
        self.differential.calcDiff(dd, x, u)
        nv, dt = self.state.nv, self.dt
        step = self._step(x, dd.xout)
        d_step_dx = np.vstack([0.5 * dt * dt * dd.Fx, dt * dd.Fx])
        d_step_dx[:nv, nv:] += dt * np.eye(nv)
        d_step_du = np.vstack([0.5 * dt * dt * dd.Fu, dt * dd.Fu])
        jx, jdx = self.state.Jintegrate(x, step)
        data.Fx = jx + jdx @ d_step_dx
        data.Fu = jdx @ d_step_du
        data.Lx = dt * dd.Lx
        data.Lu = dt * dd.Lu
        data.Lxx = dt * dd.Lxx
        data.Lxu = dt * dd.Lxu
        data.Luu = dt * dd.Luu
        data.Gx, data.Gu = dd.Gx, dd.Gu
        data.Hx, data.Hu = dd.Hx, dd.Hu
