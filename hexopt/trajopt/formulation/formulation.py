"""The walking NLP as an assembly of its terms (towr's ``NlpFormulation``, in CasADi).

:class:`WalkingFormulation` is one example of how to combine the parts of
:mod:`hexopt.trajopt.formulation`: it lists the knot and interval constraints, the cost terms
and the variable bounds, lays out the parameters they ask for, and builds from them

* the per-knot function ``(w_k, p_k, t_k) -> (rows, costs, residuals)`` and the per-interval
  function ``(w_k, w_k+1, p_k, t_k) -> (rows, costs, residuals)`` (SX; the kernels of
  :mod:`hexopt.trajopt.kernels` differentiate and compile them),
* the numeric side: parameter values, the rows that apply at each knot with their bounds and
  names (:class:`~hexopt.trajopt.constraints.RowInfo`), the variable bounds and initial values.

Adding a constraint means writing one class and listing it here; nothing else changes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.trajopt.chart import from_chart
from hexopt.trajopt.constraints import RowInfo
from hexopt.trajopt.formulation.bounds import (
    BaseRotationBound,
    JointPositionLimits,
    JointVelocityLimits,
    RestAtEnds,
    StillAtEnd,
    SwingForceZero,
)
from hexopt.trajopt.formulation.contact import (
    FrictionCone,
    MinNormalForce,
    StancePosition,
    StanceVelocity,
)
from hexopt.trajopt.formulation.costs import (
    Acceleration,
    BodyLevel,
    BodyTracking,
    ForceRate,
    JointVelocity,
    Posture,
    SwingTracking,
    Torque,
)
from hexopt.trajopt.formulation.costs import StanceVelocity as StanceVelocityCost
from hexopt.trajopt.formulation.dynamics import DynamicsBase, TorqueLimits
from hexopt.trajopt.formulation.integration import IntegrationQ, IntegrationV
from hexopt.trajopt.formulation.parameters import INTERVAL_LENGTH, Q_REF, Q_REF_END, Q_REF_START
from hexopt.trajopt.formulation.quantities import Ground, IntervalQuantities, KnotQuantities
from hexopt.trajopt.formulation.samples import (
    SampledDynamicsBase,
    SampledFrictionCone,
    SampledTorqueLimits,
    SampleForceZero,
    sample_force_guess,
)
from hexopt.trajopt.formulation.support import SupportPolygon
from hexopt.trajopt.formulation.swing import IntervalSwingClearance, StepHeight, SwingClearance
from hexopt.trajopt.formulation.term import (
    Constraint,
    Cost,
    Dims,
    Parameter,
    ProblemData,
    VariableBound,
)
from hexopt.trajopt.options import TrajoptOptions

#: ``(row in the stage function's output, lower, upper, name)`` of one applied row.
Row = tuple[int, float, float, RowInfo]
COMPONENTS = ("delta", "v", "a", "f", "g")


def _collect(first: Sequence[Parameter], terms: Sequence[Constraint | Cost]) -> list[Parameter]:
    out = list(first)
    for term in terms:
        for parameter in term.parameters:
            if all(p.name != parameter.name for p in out):
                out.append(parameter)
    return out


def _stack(parts: Sequence[Any]) -> Any:
    parts = [ca.vec(p) for p in parts if p.shape[0] > 0]
    return ca.vertcat(*parts) if parts else ca.SX(0, 1)


class WalkingFormulation:
    """The constraints, costs and bounds of the walking NLP, and how they are laid out.

    Args:
        robot: Loaded robot (sizes, limits, names).
        options: Transcription options.

    Attributes:
        dims: Variable sizes of a knot.
        knot_constraints, interval_constraints: The constraints, in row order.
        knot_costs, interval_costs: The cost terms, in the order of the cost vector.
        variable_bounds: The bounds, applied in order.
        knot_parameters, interval_parameters: The parameters, in layout order.

    """

    def __init__(self, robot: Any, options: TrajoptOptions) -> None:
        self.robot, self.options = robot, options
        m = options.dynamics_samples
        self.dims = Dims(robot.nq, robot.nv, robot.nj, len(robot.leg_names), m)
        pyramid = options.friction == "pyramid"
        self.knot_constraints: tuple[Constraint, ...] = (
            DynamicsBase(),
            TorqueLimits(),
            StancePosition(),
            StanceVelocity(),
            MinNormalForce(),
            FrictionCone(pyramid),
            SupportPolygon(),
            SwingClearance(),
            StepHeight(),
        )
        self.interval_constraints: tuple[Constraint, ...] = (
            IntegrationQ(),
            IntegrationV(),
            IntervalSwingClearance(options.swing_samples),
            SampledDynamicsBase(m),
            SampledTorqueLimits(m),
            SampledFrictionCone(pyramid=pyramid, samples=m),
        )
        knot_costs = (Torque, JointVelocity, Acceleration, Posture, BodyLevel, BodyTracking,
                      StanceVelocityCost, SwingTracking)  # fmt: skip
        self.knot_costs: tuple[Cost, ...] = tuple(c(options) for c in knot_costs)
        self.interval_costs: tuple[Cost, ...] = (ForceRate(options),)
        self.variable_bounds: tuple[VariableBound, ...] = (
            BaseRotationBound(),
            JointPositionLimits(),
            JointVelocityLimits(),
            RestAtEnds(),
            StillAtEnd(),
            SwingForceZero(),
            SampleForceZero(m),
        )
        self.knot_parameters = _collect((Q_REF,), [*self.knot_constraints, *self.knot_costs])
        self.interval_parameters = _collect(
            (Q_REF_START, Q_REF_END, INTERVAL_LENGTH),
            [*self.interval_constraints, *self.interval_costs],
        )

    @property
    def cost_names(self) -> tuple[str, ...]:
        """Names of the cost terms: the knot terms, then the interval terms."""
        return tuple(c.name for c in (*self.knot_costs, *self.interval_costs))

    @property
    def knot_function_size(self) -> int:
        """Rows of the knot function (all constraints' rows, applied or not)."""
        return sum(c.size(self.dims) for c in self.knot_constraints)

    @property
    def interval_function_size(self) -> int:
        """Rows of the interval function."""
        return sum(c.size(self.dims) for c in self.interval_constraints)

    # --- symbolic side ------------------------------------------------------------------------

    def _parameter_symbols(self, name: str, parameters: list[Parameter]) -> tuple[Any, dict]:
        sizes = [p.size(self.dims) for p in parameters]
        p = ca.SX.sym(name, sum(sizes))
        out, start = {}, 0
        for parameter, size in zip(parameters, sizes):
            out[parameter.name] = p[start : start + size]
            start += size
        return p, out

    def knot_function(self, twin: Any, ground: Ground) -> ca.Function:
        """``(w_k, p_k, t_k) -> (rows, costs, residuals)`` of one knot.

        ``t_k``: terrain data under the feet (``ground.per_point`` values per foot, see
        :mod:`hexopt.trajopt.ground`). ``costs[i]`` is ``||r_i||²`` of cost term i's slice of
        ``residuals``.
        """
        w = ca.SX.sym("w", self.dims.nw)
        p, named = self._parameter_symbols("p", self.knot_parameters)
        t = ca.SX.sym("t", ground.per_point * self.dims.nf)
        x = KnotQuantities(self.robot, twin, ground, self.dims, w, named, t)
        rows = _stack([c.rows(x) for c in self.knot_constraints])
        residuals = [c.residual(x) for c in self.knot_costs]
        costs = ca.vertcat(*[ca.sumsqr(r) for r in residuals])
        return ca.Function(
            "knot", [w, p, t], [rows, costs, ca.vertcat(*residuals)],
            ["w", "p", "t"], ["rows", "costs", "residuals"],
        )  # fmt: skip

    def interval_function(self, twin: Any, ground: Ground) -> ca.Function:
        """``(w_k, w_k+1, p, t) -> (rows, costs, residuals)`` of one interval.

        ``t``: terrain data at the clearance samples (sample major, then foot).
        """
        nw = self.dims.nw
        w0, w1 = ca.SX.sym("w0", nw), ca.SX.sym("w1", nw)
        p, named = self._parameter_symbols("p", self.interval_parameters)
        m = self.options.swing_samples
        t = ca.SX.sym("t", ground.per_point * self.dims.nf * m)
        x = IntervalQuantities(self.robot, twin, ground, self.dims, w0, w1, named, t, m)
        rows = _stack([c.rows(x) for c in self.interval_constraints])
        residuals = [c.residual(x) for c in self.interval_costs]
        costs = ca.vertcat(*[ca.sumsqr(r) for r in residuals])
        return ca.Function(
            "interval", [w0, w1, p, t], [rows, costs, ca.vertcat(*residuals)],
            ["w0", "w1", "p", "t"], ["rows", "costs", "residuals"],
        )  # fmt: skip

    def knot_points_function(self, twin: Any) -> ca.Function:
        """``(w_k, p_k) -> xy [2 nf]``: where the feet are at a knot (the terrain data's points)."""
        w = ca.SX.sym("w", self.dims.nw)
        p, named = self._parameter_symbols("p", self.knot_parameters)
        feet = twin.foot_positions(from_chart(named["q_ref"], w[: self.dims.nv]))
        return ca.Function("knot_points", [w, p], [ca.vec(feet[:2, :])], ["w", "p"], ["xy"])

    def interval_points_function(self, twin: Any) -> ca.Function:
        """``(w_k, p) -> xy [2 nf × swing_samples]``: the feet at the clearance samples."""
        w0 = ca.SX.sym("w0", self.dims.nw)
        p, named = self._parameter_symbols("p", self.interval_parameters)
        x = IntervalQuantities(self.robot, twin, None, self.dims, w0, w0, named, None,  # type: ignore[arg-type]
                               self.options.swing_samples)  # fmt: skip
        xy = _stack([ca.vec(feet[:2, :]) for feet in x.swing_sample_feet])
        return ca.Function("interval_points", [w0, p], [xy], ["w0", "p"], ["xy"])

    # --- numeric side -------------------------------------------------------------------------

    def knot_parameter_values(self, data: ProblemData) -> NDArray[np.float64]:
        """``[n_p, N]`` knot parameters."""
        return np.stack(
            [np.concatenate([p.value(data, k) for p in self.knot_parameters])
             for k in range(data.schedule.n)], axis=1,
        )  # fmt: skip

    def interval_parameter_values(self, data: ProblemData) -> NDArray[np.float64]:
        """``[n_pi, N-1]`` interval parameters."""
        return np.stack(
            [np.concatenate([p.value(data, k) for p in self.interval_parameters])
             for k in range(data.schedule.n - 1)], axis=1,
        )  # fmt: skip

    def _rows(
        self, constraints: Sequence[Constraint], data: ProblemData, k: int, t: float
    ) -> tuple[list[Row], list[Row]]:
        """Applied ``(gap rows, path rows)`` of ``constraints`` at knot/interval ``k``."""
        gap: list[Row] = []
        path: list[Row] = []
        start = 0
        for c in constraints:
            for b in c.bounds(data, k):
                info = RowInfo(c.name, k, t if b.time is None else b.time, b.detail, c.scale,
                               c.unit, c.relaxation)  # fmt: skip
                (gap if c.gap else path).append((start + b.row, b.lower, b.upper, info))
            start += c.size(self.dims)
        return gap, path

    def knot_rows(self, data: ProblemData, k: int) -> list[Row]:
        """The rows of the knot function that apply at knot ``k``."""
        return self._rows(self.knot_constraints, data, k, float(data.schedule.t[k]))[1]

    def interval_rows(self, data: ProblemData, k: int) -> tuple[list[Row], list[Row]]:
        """``(gap rows, path rows)`` of the interval function that apply on interval ``k``."""
        return self._rows(self.interval_constraints, data, k, float(data.schedule.t[k]))

    def variables(
        self, data: ProblemData
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], list[RowInfo]]:
        """``(lbw, ubw, w0, names)`` of every variable, knot by knot."""
        d, guess = self.dims, data.guess
        sizes = {
            "delta": d.nv,
            "v": d.nv,
            "a": d.nv,
            "f": 3 * d.nf,
            "g": 3 * d.nf * d.force_samples,
        }
        lo_all, hi_all, x_all, info = [], [], [], []
        for k in range(data.schedule.n):
            t = float(data.schedule.t[k])
            lo = {c: np.full(n, -np.inf) for c, n in sizes.items()}
            hi = {c: np.full(n, np.inf) for c, n in sizes.items()}
            names: dict[str, list[RowInfo]] = {
                c: [RowInfo("free", k, t, "", 1e-6, "") for _ in range(n)] for c, n in sizes.items()
            }
            for bound in self.variable_bounds:
                box = bound.box(data, k)
                if box is None:
                    continue
                c = bound.component
                sets = np.isfinite(box.lower) | np.isfinite(box.upper)
                lo[c] = np.where(sets, box.lower, lo[c])
                hi[c] = np.where(sets, box.upper, hi[c])
                for j in np.flatnonzero(sets):
                    names[c][j] = RowInfo(bound.name, k, t, box.names[j], bound.scale,
                                          bound.unit, bound.relaxation)  # fmt: skip
            forces = guess.forces[k].ravel() / data.weight
            samples = sample_force_guess(data, k, d.force_samples)
            x0 = np.r_[np.zeros(d.nv), guess.v[k], guess.a[k], forces, samples]
            lo_k = np.concatenate([lo[c] for c in COMPONENTS])
            hi_k = np.concatenate([hi[c] for c in COMPONENTS])
            lo_all.append(lo_k)
            hi_all.append(hi_k)
            x_all.append(np.clip(x0, lo_k, hi_k))
            info += [r for c in COMPONENTS for r in names[c]]
        return np.concatenate(lo_all), np.concatenate(hi_all), np.concatenate(x_all), info
