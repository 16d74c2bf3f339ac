r"""Transcription of the whole-body walking problem into one NLP (CasADi).

Decision variables, stage-wise (knot ``k = 0 … N-1``): local configuration coordinates
``δ_k`` [nv] about the guess (:mod:`hexopt.trajopt.chart`), velocity ``v_k`` [nv], acceleration
``a_k`` [nv] and the 3-D world forces of all feet in units of ``m·g`` (swing feet fixed to 0).

Constraints, costs and bounds: one class each in :mod:`hexopt.trajopt.formulation`, assembled by
:class:`~hexopt.trajopt.formulation.WalkingFormulation` (its module docstring lists them). This
module only maps the formulation's knot and interval functions over the grid (through the
kernels of the ``kernels`` option) and orders their rows stage-wise: for each knot ``k``, the
gap rows of interval ``k`` (the integration rule ``k -> k+1``), then the knot's path rows, then
the interval's other rows (which depend on knot ``k`` only, e.g. clearance samples); the last
knot's rows close the list. That is the order structure-exploiting solvers (fatrop) want:
``[gap_0, path_0, gap_1, ...]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.constraints import RowInfo
from hexopt.trajopt.derivatives import Assembly
from hexopt.trajopt.formulation import ProblemData, Row, WalkingFormulation
from hexopt.trajopt.formulation.swing import clearance_terrain
from hexopt.trajopt.guess import InitialGuess
from hexopt.trajopt.hessian_switch import SwitchedHessian, switched_hessian_function
from hexopt.trajopt.kernels import compile_kernels, symbolic_kernels
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


@dataclass
class WalkingNLP:
    """The transcribed NLP and what is needed to decode and diagnose its solution.

    Attributes:
        nlp: ``{"x", "f", "g"}`` for :func:`casadi.nlpsol`, from the SX kernels (CasADi can
            differentiate it: the reference for back-ends without custom derivatives).
        w0, lbw, ubw: Initial guess and variable bounds.
        lbg, ubg: Constraint bounds.
        rows: One :class:`RowInfo` per constraint row; var_rows: one per variable.
        outputs: Function ``w -> (q [nq,N], v, a, forces [3nf,N] N, tau [nj,N], feet [3nf,N],
            com [3,N], sample forces [3nf m, N] N, cost terms)`` (sample forces: at the
            ``m`` dynamics samples of the interval each knot starts, sample major).
        q_ref: ``[N, nq]`` chart references.
        cost_names: Names of the cost terms, in ``outputs`` order.
        stage_size: Variables per knot.
        derivatives: ``grad_f``, ``jac_g`` and (unless limited-memory) ``hess_lag`` assembled
            per knot from the kernels of the ``kernels`` option (or None: CasADi's automatic
            derivatives of the whole NLP).
        compile_times: Compiler wall time per kernel built for this NLP [s].
        path_rows: Number of path (non-gap) rows of each knot, for fatrop's stage structure.
        nv: Tangent-space dimension (the state of a knot is ``[δ, v]``, ``2 nv``).
        hessian_switch: With ``hessian = "gauss_newton_then_exact"``, the callback behind
            ``hess_lag`` (:mod:`hexopt.trajopt.hessian_switch`; held here because CasADi keeps
            no reference to it); else None.

    """

    nlp: dict[str, Any]
    w0: NDArray[np.float64]
    lbw: NDArray[np.float64]
    ubw: NDArray[np.float64]
    lbg: NDArray[np.float64]
    ubg: NDArray[np.float64]
    rows: list[RowInfo]
    var_rows: list[RowInfo]
    outputs: ca.Function
    q_ref: NDArray[np.float64]
    cost_names: tuple[str, ...]
    stage_size: int
    derivatives: dict[str, ca.Function] | None = None
    compile_times: dict[str, float] = field(default_factory=dict)
    path_rows: tuple[int, ...] = ()
    nv: int = 0
    hessian_switch: SwitchedHessian | None = None

    @property
    def equality(self) -> list[bool]:
        """Which constraint rows are equalities."""
        return [bool(lo == up) for lo, up in zip(self.lbg, self.ubg)]


def build_nlp(
    robot: Robot,
    twin: Any,
    terrain: HeightMap,
    schedule: KnotSchedule,
    guess: InitialGuess,
    options: TrajoptOptions,
    mu: float,
    *,
    stagewise_hessian: bool = False,
    formulation: WalkingFormulation | None = None,
) -> WalkingNLP:
    """Transcribe the walking problem (schedule legs in the robot's order).

    Args:
        robot: Loaded robot (limits, mass, leg names).
        twin: Its :class:`hexopt.robot.SymbolicTwin`.
        terrain: Height map (normals at the footholds; B-spline heights for clearance).
        schedule: Knot grid of the plan.
        guess: Initial guess; its configurations are the chart references.
        options: Transcription options.
        mu: Friction coefficient.
        stagewise_hessian: Leave out the cost terms that couple neighbouring knots (the force
            rate), for back-ends that need a stage-wise Lagrangian Hessian.
        formulation: The constraints, costs and bounds (default: the standard
            :class:`~hexopt.trajopt.formulation.WalkingFormulation` of ``robot`` and ``options``).

    """
    nv = robot.nv
    n = schedule.n
    # the clearance rows see the terrain between their checks too (see clearance_terrain)
    surface = (
        clearance_terrain(terrain, schedule, options) if options.edge_aware_clearance else terrain
    )
    height = surface.casadi_interpolant("bspline")
    formulation = formulation or WalkingFormulation(robot, options)
    data = ProblemData(robot, terrain, schedule, guess, options, mu)
    nw = formulation.dims.nw
    w = ca.MX.sym("w", nw * n)
    W = ca.reshape(w, nw, n)
    P = formulation.knot_parameter_values(data)
    PI = formulation.interval_parameter_values(data)
    n_knot_rows = formulation.knot_function_size
    n_int_rows = formulation.interval_function_size
    index, lbg, ubg, rows = [], [], [], []
    stage_rows: list[int] = []
    for k in range(n):
        stage: list[Row] = []
        gap: list[Row] = []
        path: list[Row] = []
        if k < n - 1:
            base_i = n_knot_rows * n + k * n_int_rows
            gap, path = formulation.interval_rows(data, k)
            stage += [(base_i + j, lo, up, r) for j, lo, up, r in gap]
        stage += [
            (k * n_knot_rows + j, lo, up, r) for j, lo, up, r in formulation.knot_rows(data, k)
        ]
        if k < n - 1:
            stage += [(base_i + j, lo, up, r) for j, lo, up, r in path]
        stage_rows.append(len(stage) - len(gap))
        for j, lo, up, info in stage:
            index.append(j)
            lbg.append(lo)
            ubg.append(up)
            rows.append(info)
    # the interval costs (force rate) couple u_k and u_k+1
    rate_weight = 0.0 if stagewise_hessian else 1.0 / float(schedule.t[-1] - schedule.t[0])

    def assembly(kernels: Any) -> Assembly:
        return Assembly(kernels, height, P, PI, index, 1.0 / n, rate_weight)

    symbolic = symbolic_kernels(robot, twin, surface, options, formulation)
    reference = assembly(symbolic)
    g, objective, cost_vector = reference.values(W)
    lbw, ubw, w0, var_rows = formulation.variables(data)
    derivatives, compile_times, switch = None, {}, None
    if options.structured_derivatives:
        compiled = options.kernels == "compiled"
        fast = assembly(compile_kernels(symbolic) if compiled else symbolic)
        derivatives = fast.derivative_functions()
        compile_times = fast.kernels.compile_times
        gauss_newton = fast.gauss_newton_hessian_function()
        if gauss_newton is not None:
            switch = SwitchedHessian(
                gauss_newton,
                derivatives["hess_lag"],
                options.gauss_newton_iterations,
                options.gauss_newton_violation,
            )
            derivatives["hess_lag"] = switched_hessian_function(switch)
    outputs = _outputs_function(robot, twin, w, W, guess, data.weight, cost_vector, formulation)
    return WalkingNLP(
        nlp={"x": w, "f": objective, "g": g},
        w0=w0,
        lbw=lbw,
        ubw=ubw,
        lbg=np.asarray(lbg, dtype=float),
        ubg=np.asarray(ubg, dtype=float),
        rows=rows,
        var_rows=var_rows,
        outputs=outputs,
        q_ref=guess.q,
        cost_names=formulation.cost_names,
        stage_size=nw,
        derivatives=derivatives,
        compile_times=compile_times,
        path_rows=tuple(stage_rows),
        nv=nv,
        hessian_switch=switch,
    )


def _outputs_function(
    robot: Robot,
    twin: Any,
    w: Any,
    W: Any,
    guess: InitialGuess,
    weight: float,
    cost_vector: Any,
    formulation: WalkingFormulation,
) -> ca.Function:
    from hexopt.trajopt.chart import from_chart

    nv, nq, nf = robot.nv, robot.nq, formulation.dims.nf
    q_ref, delta = ca.SX.sym("q_ref", nq), ca.SX.sym("delta", nv)
    v, a, f = ca.SX.sym("v", nv), ca.SX.sym("a", nv), ca.SX.sym("f", 3 * nf)
    q = from_chart(q_ref, delta)
    tau = twin.rnea(q, v, a, ca.reshape(f * weight, 3, nf))
    per_knot = ca.Function(
        "decode", [q_ref, delta, v, a, f],
        [q, tau[6:], ca.vec(twin.foot_positions(q)), twin.com(q)],
    )  # fmt: skip
    n = guess.q.shape[0]
    forces = W[3 * nv : 3 * nv + 3 * nf, :]
    sample_forces = W[3 * nv + 3 * nf :, :]
    Q, TAU, FEET, COM = per_knot.map(n)(
        ca.DM(guess.q.T), W[:nv, :], W[nv : 2 * nv, :], W[2 * nv : 3 * nv, :], forces
    )
    return ca.Function(
        "outputs",
        [w],
        [Q, W[nv : 2 * nv, :], W[2 * nv : 3 * nv, :], forces * weight, TAU, FEET, COM,
         sample_forces * weight, cost_vector],
    )  # fmt: skip
