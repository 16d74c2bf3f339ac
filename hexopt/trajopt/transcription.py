r"""Transcription of the whole-body walking problem into one NLP (CasADi).

Decision variables, stage-wise (knot ``k = 0 … N-1``): local configuration coordinates
``δ_k`` [nv] about the guess (:mod:`hexopt.trajopt.chart`), velocity ``v_k`` [nv], acceleration
``a_k`` [nv] and the 3-D world forces of all feet in units of ``m·g`` (swing feet fixed to 0).

Constraints (named blocks, see :mod:`hexopt.trajopt.constraints`; rows per knot from
:mod:`hexopt.trajopt.stage`):

* ``integration_q``, ``integration_v``: constant tangent-space acceleration per interval,
  ``v_{k+1} = v_k + a_k Δt`` and ``q_{k+1} = integrate(q_k, v_k Δt + a_k Δt²/2)``;
* ``dynamics_base``: the 6 base rows of ``RNEA(q, v, a) − Σ J_iᵀ f_i`` vanish (full rigid-body
  dynamics); ``torque_limits``: its joint rows within the (scaled) URDF effort limits;
* ``stance_position``: stance feet at their footholds at every knot; ``stance_velocity``: at
  rest at the first knot of each stance (touch-down). Zero velocity at later stance knots
  follows from the fixed positions and the integration rule up to O(Δt³) terms and is asked
  again in the cost: imposing it as a constraint too makes the constraint Jacobian nearly rank
  deficient (fixed positions at k and k+1 and zero velocities at k and k+1 all pin ``J a_k``);
* ``friction_cone`` (pyramid inscribed in the cone, or the exact cone) about the terrain normal
  at the foothold; ``min_normal_force``;
* ``support_polygon``: CoM ground projection inside the stance polygon with a margin;
* ``swing_clearance``: swing feet above the terrain (B-spline of the height map) by the
  required clearance, at the knots and at ``swing_samples`` instants inside every interval;
  ``step_height``: the mid-swing foot reaches the plan's apex (times a fraction);
* variable bounds: joint positions and velocities, rest at the ends, zero swing forces.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt import blocks as blocks_
from hexopt.trajopt.constraints import RowInfo
from hexopt.trajopt.derivatives import Assembly
from hexopt.trajopt.guess import InitialGuess
from hexopt.trajopt.kernels import compile_kernels, symbolic_kernels
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule
from hexopt.trajopt.stage import COST_NAMES, KnotRows

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

GRAVITY = 9.81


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
            com [3,N], cost terms)``.
        q_ref: ``[N, nq]`` chart references.
        cost_names: Names of the cost terms, in ``outputs`` order.
        stage_size: Variables per knot.
        derivatives: ``grad_f``, ``jac_g`` and (unless limited-memory) ``hess_lag`` assembled
            per knot from the kernels of the ``kernels`` option (or None: CasADi's automatic
            derivatives of the whole NLP).
        compile_times: Compiler wall time per kernel built for this NLP [s].
        path_rows: Number of path (non-gap) rows of each knot, for fatrop's stage structure.
        nv: Tangent-space dimension (the state of a knot is ``[δ, v]``, ``2 nv``).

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

    """
    nv, nj = robot.nv, robot.nj
    legs = tuple(robot.leg_names)
    nf, n = len(legs), schedule.n
    weight = robot.mass * GRAVITY
    height = terrain.casadi_interpolant("bspline")
    nw = 3 * nv + 3 * nf
    w = ca.MX.sym("w", nw * n)
    W = ca.reshape(w, nw, n)
    P = blocks_.knot_parameters(robot, terrain, schedule, guess, mu)
    PI = np.vstack([guess.q[:-1].T, guess.q[1:].T, schedule.dt[None, :]])

    layout = KnotRows(nf, nj, options.friction == "pyramid")
    rows_k = blocks_.knot_row_bounds(layout, robot, schedule, options, weight, mu)
    rows_i = blocks_.interval_row_bounds(robot, schedule, options)
    index, lbg, ubg, rows = [], [], [], []
    stage_rows: list[int] = []
    n_knot_rows = layout.size
    n_int_rows = 2 * nv + nf * options.swing_samples
    offset_int = n_knot_rows * n
    # stage-wise order, as fatrop's structure detection wants it ([gap_0, path_0, gap_1, ...]):
    # the integration rows k -> k+1, then the knot's rows, then the interval's swing samples
    # (which depend on knot k only); the last knot's rows close the list
    for k in range(n):
        stage: list[tuple[int, float, float, RowInfo]] = []
        if k < n - 1:
            base_i = offset_int + k * n_int_rows
            stage += [(base_i + j, lo, up, r) for j, lo, up, r in rows_i[k] if j < 2 * nv]
        stage += [(k * n_knot_rows + j, lo, up, r) for j, lo, up, r in rows_k[k]]
        if k < n - 1:
            stage += [(base_i + j, lo, up, r) for j, lo, up, r in rows_i[k] if j >= 2 * nv]
        stage_rows.append(len(stage) - (2 * nv if k < n - 1 else 0))
        for j, lo, up, info in stage:
            index.append(j)
            lbg.append(lo)
            ubg.append(up)
            rows.append(info)
    # the force-rate term couples u_k and u_k+1
    rate_weight = 0.0 if stagewise_hessian else 1.0 / float(schedule.t[-1] - schedule.t[0])

    def assembly(kernels: Any) -> Assembly:
        return Assembly(kernels, height, P, PI, index, 1.0 / n, rate_weight)

    symbolic = symbolic_kernels(robot, twin, terrain, options)
    reference = assembly(symbolic)
    g, objective, cost_vector = reference.values(W)
    lbw, ubw, w0, var_rows = blocks_.variable_bounds(robot, schedule, guess, weight, options)
    derivatives, compile_times = None, {}
    if options.structured_derivatives:
        compiled = options.kernels == "compiled"
        fast = assembly(compile_kernels(symbolic) if compiled else symbolic)
        derivatives = fast.derivative_functions()
        compile_times = fast.kernels.compile_times
    outputs = _outputs_function(robot, twin, w, W, guess, weight, cost_vector, options)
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
        cost_names=COST_NAMES,
        stage_size=nw,
        derivatives=derivatives,
        compile_times=compile_times,
        path_rows=tuple(stage_rows),
        nv=nv,
    )


def _outputs_function(
    robot: Robot,
    twin: Any,
    w: Any,
    W: Any,
    guess: InitialGuess,
    weight: float,
    cost_vector: Any,
    options: TrajoptOptions,
) -> ca.Function:
    from hexopt.trajopt.chart import from_chart

    nv, nq = robot.nv, robot.nq
    nf = len(robot.leg_names)
    q_ref, delta = ca.SX.sym("q_ref", nq), ca.SX.sym("delta", nv)
    v, a, f = ca.SX.sym("v", nv), ca.SX.sym("a", nv), ca.SX.sym("f", 3 * nf)
    q = from_chart(q_ref, delta)
    tau = twin.rnea(q, v, a, ca.reshape(f * weight, 3, nf))
    per_knot = ca.Function(
        "decode", [q_ref, delta, v, a, f],
        [q, tau[6:], ca.vec(twin.foot_positions(q)), twin.com(q)],
    )  # fmt: skip
    n = guess.q.shape[0]
    Q, TAU, FEET, COM = per_knot.map(n)(
        ca.DM(guess.q.T), W[:nv, :], W[nv : 2 * nv, :], W[2 * nv : 3 * nv, :], W[3 * nv :, :]
    )
    return ca.Function(
        "outputs",
        [w],
        [Q, W[nv : 2 * nv, :], W[2 * nv : 3 * nv, :], W[3 * nv :, :] * weight, TAU, FEET, COM,
         cost_vector],
    )  # fmt: skip
