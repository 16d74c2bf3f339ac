"""Options of the whole-body trajectory NLP (the ``[trajopt]`` table of a problem file).

:class:`TrajoptOptions` is frozen and validated at construction; :meth:`TrajoptOptions.from_dict`
reads the TOML table verbatim and names the offending key of a bad table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError, ProblemFileError
from hexopt.trajopt.windows import RecedingConfig

SOLVERS = ("ipopt", "fatrop", "sqpmethod")
QP_SOLVERS = ("qpoases", "osqp", "hpipm")
DYNAMICS = ("full",)
FRICTION_MODELS = ("pyramid", "cone")
LINEAR_SOLVERS = ("mumps",)
KERNELS = ("compiled", "sx")
HESSIANS = ("gauss_newton_then_exact", "exact", "gauss_newton", "limited_memory")
#: MUMPS fill-reducing orderings by name (IPOPT's ``mumps_pivot_order``); ``auto`` lets MUMPS pick.
MUMPS_ORDERINGS = {"amd": 0, "amf": 2, "scotch": 3, "pord": 4, "metis": 5, "qamd": 6, "auto": 7}
#: MUMPS's scaling of the KKT matrix by name: IPOPT's ``(mumps_scaling,
#: mumps_permuting_scaling)``; ``auto`` is IPOPT's default (MUMPS chooses).
MUMPS_SCALINGS = {"none": (0, 0), "auto": (77, 7)}


def _check_numbers(table: Any, prefix: str, zero_allowed: bool) -> None:
    """Check that every field of the dataclass ``table`` is a finite number >= 0 (or > 0)."""
    for f in fields(table):
        value = getattr(table, f.name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{prefix}.{f.name}", value, "must be a number")
        if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not zero_allowed):
            bound = ">= 0" if zero_allowed else "> 0"
            raise ConfigError(f"{prefix}.{f.name}", value, f"must be finite and {bound}")
        object.__setattr__(table, f.name, float(value))


@dataclass(frozen=True)
class CostWeights:
    """Weights of the NLP's cost terms (each term is a mean over knots, dimensionless).

    Attributes:
        torque: Joint torques, each normalised by its effort limit.
        force_rate: Change of each contact force between knots, normalised by ``m·g`` [1/s²·s].
        joint_velocity: Joint rates normalised by the velocity limit.
        acceleration: Tangent-space accelerations [(m/s², rad/s²)²] (regularisation).
        posture: Joint angles minus the standing posture [rad²].
        body_level: Roll and pitch of the base (``qx² + qy²`` of its quaternion).
        body_tracking: Base position minus the plan's interpolated body path [m²].
        swing_tracking: Swing feet minus the plan's swing arc (lift-off → apex → touch-down) [m²].
        stance_velocity: Stance-foot velocity at the knots after touch-down [m²/s²].

    """

    torque: float = 1.0
    force_rate: float = 1e-3
    joint_velocity: float = 1e-2
    acceleration: float = 1e-4
    posture: float = 1e-1
    body_level: float = 10.0
    body_tracking: float = 1e2
    swing_tracking: float = 1e2
    stance_velocity: float = 1e5

    def __post_init__(self) -> None:
        _check_numbers(self, "weights", zero_allowed=True)


@dataclass(frozen=True)
class VariableScales:
    """Typical sizes of the NLP's variables per knot: the solver sees them divided by these.

    See :mod:`hexopt.trajopt.scaling`.

    Attributes:
        configuration: Chart offsets ``δ`` of the base and the joints [m, rad].
        velocity: Velocities ``v`` [m/s, rad/s].
        acceleration: Accelerations ``a`` [m/s², rad/s²].
        force: Contact forces, in units of the robot's weight ``m·g`` [1].

    """

    configuration: float = 0.1
    velocity: float = 1.0
    acceleration: float = 10.0
    force: float = 1.0

    def __post_init__(self) -> None:
        _check_numbers(self, "variable_scales", zero_allowed=False)


@dataclass(frozen=True)
class TrajoptOptions:
    """Options of the trajectory NLP.

    Attributes:
        solver: NLP back-end: ``"ipopt"`` (default, exact Hessian), ``"fatrop"`` or
            ``"sqpmethod"``.
        qp_solver: QP solver of ``sqpmethod``: ``"qpoases"``, ``"osqp"`` or ``"hpipm"``.
        linear_solver: IPOPT's sparse linear solver (``"mumps"`` ships in the CasADi wheel).
        linear_solver_ordering: MUMPS fill-reducing ordering of the KKT matrix: ``"amd"``
            (default), ``"qamd"``, ``"amf"``, ``"pord"``, ``"scotch"``, ``"metis"`` (the last two
            only if this MUMPS has them) or ``"auto"`` (MUMPS chooses). On the shipped problems
            ``amd`` took fewer IPOPT iterations than ``auto`` (``hexopt bench problems``).
        linear_solver_scaling: MUMPS's scaling of the KKT matrix before each factorisation:
            ``"none"`` (default) or ``"auto"`` (IPOPT's default: MUMPS computes one). The
            variables are scaled already (``variable_scaling``): on the 13 shipped problems the
            two take the same iterations to the same objective (to 1e-11) and ``none`` 0.93 of
            the solve's CPU time (2026-12-22, ``hexopt bench problems --baseline
            linear_solver_scaling=auto``).
        linear_solver_threads: Threads of the BLAS under the solver's linear algebra (the
            OpenBLAS that ships with CasADi, used by MUMPS): 1 (default) or more; 0 leaves
            OpenBLAS's own choice (one per core). MUMPS's fronts here are small (a few hundred
            rows, one knot's variables and rows), so extra threads gain no wall time, and an idle
            OpenBLAS worker spins in ``sched_yield`` through the solve (a whole core of process
            CPU); measured by ``hexopt bench trajopt`` (its levers ``...:linear_solver_threads=0``).
        knots_per_phase: Knot intervals per plan phase (>= 2).
        dynamics: ``"full"``: base rows of the rigid-body inverse dynamics equal the contact
            wrench at every knot.
        friction: ``"pyramid"`` (4-sided pyramid inscribed in the cone: linear) or ``"cone"``
            (exact quadratic cone).
        mu: Friction coefficient; ``None`` takes the plan's value.
        min_normal_force: Lower bound of every stance foot's normal force [N].
        com_margin: Margin of the CoM ground projection inside the stance polygon [m]; a
            negative value switches the support-polygon constraint off.
        clearance: Height of swing feet above the terrain away from lift-off and touch-down [m].
        clearance_ramp: Fraction of a swing (at each end) over which the required clearance
            ramps linearly from 0 to ``clearance``, in (0, 0.5].
        clearance_margin: Extra height the NLP asks on top of ``clearance`` to absorb the
            difference between its smooth B-spline terrain and the bilinear map [m].
        swing_samples: Extra samples per knot interval where the NLP enforces swing clearance
            (the verifier samples more densely still).
        edge_aware_clearance: Keep swing feet above the height map raised to its maximum within
            the distance a swing foot travels between two clearance checks, so that an edge
            between two checks is seen by both (:func:`hexopt.trajopt.formulation.swing.
            clearance_terrain`); off: above the map under each check only.
        dynamics_samples: Instants ``Δt·j/m``, ``j = 1…m``, inside every knot interval (the last
            one its end, before the acceleration changes) where the NLP enforces the base rows
            of the dynamics, the torque limits and the friction cone with contact forces of
            their own, so that the limits hold between knots, on the dense trajectory; 0 keeps
            them at the knots only. Default 1 (the interval end, where the acceleration jumps):
            every shipped problem converges and verifies on the dense trajectory with it, and a
            solve took 0.72 of the CPU time of 2 (``hexopt bench trajopt``, lever
            ``compiled:exact:dynamics_samples=2``). See
            :mod:`hexopt.trajopt.formulation.samples`.
        step_height_fraction: Fraction of the plan's step height the mid-swing foot must reach
            above the higher of lift-off and touch-down, in [0, 1].
        rest_at_ends: Start at rest (v = 0) and end at rest (v = a = 0).
        stance_position_tolerance: Half-width [m] of the band about its foothold a stance
            foot must stay in at every knot, >= 0; 0 (default) makes the rows equalities. A
            back-end that cannot take equality rows on the state alone (fatrop) raises it to
            what it declares (:class:`~hexopt.trajopt.backends.Capabilities`).
        tau_scale: Factor on the URDF effort limits (< 1 tightens them), > 0.
        velocity_scale: Factor on the URDF joint velocity limits, > 0.
        weights: Cost weights.
        max_iter: Iteration limit of the solver.
        tolerance: Convergence tolerance of the solver (IPOPT ``tol``).
        constraint_tolerance: Acceptable constraint violation (IPOPT ``constr_viol_tol``).
        expand: Expand the MX graph to SX before solving (faster evaluations, slower set-up),
            for back-ends that differentiate it (CasADi's AD: fatrop, sqpmethod, IPOPT without
            ``structured_derivatives``). A back-end given the structured derivatives evaluates
            only ``f`` and ``g`` from the graph, and there it is never expanded: on the 8-step
            bench walk that took the solver set-up from 2 s to 0.05 s, the solve unchanged.
        structured_derivatives: Give the solver Jacobian and Hessian assembled from one
            differentiated knot (:mod:`hexopt.trajopt.derivatives`) instead of CasADi's AD of
            the whole NLP (same values, set-up time independent of the number of knots).
        kernels: How the knot and interval functions and their derivatives are evaluated:
            ``"compiled"`` (C code compiled once per robot and options, cached on disk, the
            terrain passed as data; needs gcc) or ``"sx"`` (CasADi's SX virtual machine, the
            terrain inline: the path before compiled kernels). See
            :mod:`hexopt.trajopt.kernels`.
        hessian: Second derivatives given to IPOPT: ``"gauss_newton_then_exact"`` (default:
            the Gauss–Newton Hessian for the first ``gauss_newton_iterations`` iterations, then
            the exact one; :mod:`hexopt.trajopt.hessian_switch`), ``"exact"`` (Hessian of the
            Lagrangian throughout), ``"gauss_newton"`` (``2 JᵀJ`` of the cost residuals;
            constraint curvature dropped) or ``"limited_memory"`` (IPOPT's L-BFGS
            approximation). Back-ends that differentiate the NLP graph themselves (fatrop,
            sqpmethod) take their own exact Hessian whatever this says.
        gauss_newton_iterations: Iterations (Hessian evaluations) that take the Gauss–Newton
            Hessian under ``"gauss_newton_then_exact"``, >= 1.
        gauss_newton_violation: Under ``"gauss_newton_then_exact"``: if IPOPT's primal
            infeasibility ``inf_pr`` (the rows' violation, its slacks of the inequality rows
            included, in the rows' units) is above this after the Gauss–Newton iterations, the
            solve starts again from the guess with the exact Hessian throughout, > 0.
        variable_scaling: Let the solver work on the variables divided by their typical sizes
            ``variable_scales`` (back-ends that declare it: IPOPT). An exact change of
            variables that takes IPOPT far fewer iterations (:mod:`hexopt.trajopt.scaling`).
        variable_scales: Typical sizes of the variables (a ``[trajopt.variable_scales]``
            table: ``configuration`` [m, rad], ``velocity`` [m/s], ``acceleration`` [m/s²],
            ``force`` [m·g]).
        window_phases: Solve the plan in overlapping receding-horizon windows of this many
            phases, warm-started one from the other and stitched into one trajectory
            (:mod:`hexopt.trajopt.receding`); 0 (default): one NLP over the whole plan.
        overlap_phases: Phases consecutive windows share (with ``window_phases``), in
            ``[1, window_phases - 1]``: solved by both, kept from the later one.
        diagnose: After a failed solve, re-solve with the limits made elastic to name the limits
            that cannot be met (:mod:`hexopt.trajopt.diagnosis`).
        print_level: Solver verbosity (0 silent).

    """

    solver: str = "ipopt"
    qp_solver: str = "qpoases"
    linear_solver: str = "mumps"
    linear_solver_ordering: str = "amd"
    linear_solver_scaling: str = "none"
    linear_solver_threads: int = 1
    knots_per_phase: int = 6
    dynamics: str = "full"
    friction: str = "pyramid"
    mu: float | None = None
    min_normal_force: float = 1.0
    com_margin: float = 0.01
    clearance: float = 0.02
    clearance_ramp: float = 0.25
    clearance_margin: float = 0.005
    swing_samples: int = 2
    dynamics_samples: int = 1
    edge_aware_clearance: bool = False
    step_height_fraction: float = 0.8
    rest_at_ends: bool = True
    stance_position_tolerance: float = 0.0
    tau_scale: float = 1.0
    velocity_scale: float = 1.0
    weights: CostWeights = field(default_factory=CostWeights)
    max_iter: int = 300
    tolerance: float = 1e-6
    constraint_tolerance: float = 1e-7
    expand: bool = True
    structured_derivatives: bool = True
    kernels: str = "compiled"
    hessian: str = "gauss_newton_then_exact"
    gauss_newton_iterations: int = 10
    gauss_newton_violation: float = 0.05
    variable_scaling: bool = True
    variable_scales: VariableScales = field(default_factory=VariableScales)
    window_phases: int = 0
    overlap_phases: int = 2
    diagnose: bool = True
    print_level: int = 0

    def __post_init__(self) -> None:
        _check_types(self)
        _choice("solver", self.solver, SOLVERS)
        _choice("qp_solver", self.qp_solver, QP_SOLVERS)
        _choice("linear_solver", self.linear_solver, LINEAR_SOLVERS)
        _choice("linear_solver_ordering", self.linear_solver_ordering, tuple(MUMPS_ORDERINGS))
        _choice("linear_solver_scaling", self.linear_solver_scaling, tuple(MUMPS_SCALINGS))
        _choice("dynamics", self.dynamics, DYNAMICS)
        _choice("kernels", self.kernels, KERNELS)
        _choice("hessian", self.hessian, HESSIANS)
        _choice("friction", self.friction, FRICTION_MODELS)
        _at_least("knots_per_phase", self.knots_per_phase, 2)
        _at_least("swing_samples", self.swing_samples, 0)
        _at_least("dynamics_samples", self.dynamics_samples, 0)
        _at_least("max_iter", self.max_iter, 1)
        _at_least("gauss_newton_iterations", self.gauss_newton_iterations, 1)
        _positive("gauss_newton_violation", self.gauss_newton_violation)
        _at_least("print_level", self.print_level, 0)
        _at_least("linear_solver_threads", self.linear_solver_threads, 0)
        _at_least("window_phases", self.window_phases, 0)
        _ = self.receding  # validates window_phases and overlap_phases together
        if self.mu is not None:
            _positive("mu", self.mu)
        _nonnegative("min_normal_force", self.min_normal_force)
        _nonnegative("clearance", self.clearance)
        _nonnegative("clearance_margin", self.clearance_margin)
        _nonnegative("stance_position_tolerance", self.stance_position_tolerance)
        _positive("tau_scale", self.tau_scale)
        _positive("velocity_scale", self.velocity_scale)
        _positive("tolerance", self.tolerance)
        _positive("constraint_tolerance", self.constraint_tolerance)
        if not math.isfinite(self.com_margin):
            raise ConfigError("com_margin", self.com_margin, "must be finite [m]")
        if not 0.0 < self.clearance_ramp <= 0.5:
            raise ConfigError("clearance_ramp", self.clearance_ramp, "must be in (0, 0.5]")
        if not 0.0 <= self.step_height_fraction <= 1.0:
            raise ConfigError(
                "step_height_fraction", self.step_height_fraction, "must be in [0, 1]"
            )

    @property
    def receding(self) -> RecedingConfig | None:
        """The receding-horizon windows asked (``window_phases > 0``), else None.

        Raises:
            ConfigError: ``window_phases`` or ``overlap_phases`` out of range.
        """
        if self.window_phases == 0:
            return None
        return RecedingConfig(self.window_phases, self.overlap_phases)

    def with_(self, **changes: Any) -> TrajoptOptions:
        """Return a copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON/TOML-ready form (``mu = None`` is left out); inverse of :meth:`from_dict`."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _NESTED:
                out[f.name] = {w.name: getattr(value, w.name) for w in fields(value)}
            elif value is not None:
                out[f.name] = value
        return out

    @staticmethod
    def from_dict(table: dict[str, Any], source: str | Path = "<dict>") -> TrajoptOptions:
        """Options from a ``[trajopt]`` table (nested ``weights`` and ``variable_scales`` tables).

        Args:
            table: Key/value pairs named as the fields of :class:`TrajoptOptions`.
            source: The file the table came from, for error messages.

        Raises:
            ProblemFileError: unknown key, wrong type or out-of-range value (``key`` names it).

        """
        values = dict(_checked_table(table, TrajoptOptions, "trajopt", source))
        for name, cls in _NESTED.items():
            if name in values and not isinstance(values[name], cls):
                values[name] = _build(
                    cls, _checked_table(values[name], cls, f"trajopt.{name}", source),
                    "trajopt", source,
                )  # fmt: skip
        return _build(TrajoptOptions, values, "trajopt", source)


#: The nested tables of ``[trajopt]`` and their dataclasses.
_NESTED: dict[str, type] = {"weights": CostWeights, "variable_scales": VariableScales}


def _checked_table(table: Any, cls: type, prefix: str, source: str | Path) -> dict[str, Any]:
    """Return ``table`` if it is a dict whose keys are all fields of ``cls``."""
    if not isinstance(table, dict):
        raise ProblemFileError(source, f"[{prefix}] must be a table", key=prefix)
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise ProblemFileError(
            source,
            f"unknown key {prefix}.{unknown[0]}",
            key=f"{prefix}.{unknown[0]}",
            hint=f"known keys: {', '.join(sorted(known))}",
        )
    return table


def _build(cls: type, values: dict[str, Any], prefix: str, source: str | Path) -> Any:
    """Construct ``cls(**values)``, turning a ConfigError into a ProblemFileError."""
    try:
        return cls(**values)
    except ConfigError as error:
        raise ProblemFileError(
            source, error.message, key=f"{prefix}.{error.field}", hint=error.hint
        ) from error


_FIELD_TYPES: dict[str, tuple[type, ...]] = {
    "solver": (str,),
    "qp_solver": (str,),
    "linear_solver": (str,),
    "linear_solver_ordering": (str,),
    "linear_solver_scaling": (str,),
    "linear_solver_threads": (int,),
    "knots_per_phase": (int,),
    "dynamics": (str,),
    "friction": (str,),
    "min_normal_force": (int, float),
    "com_margin": (int, float),
    "clearance": (int, float),
    "clearance_ramp": (int, float),
    "clearance_margin": (int, float),
    "swing_samples": (int,),
    "dynamics_samples": (int,),
    "edge_aware_clearance": (bool,),
    "step_height_fraction": (int, float),
    "rest_at_ends": (bool,),
    "stance_position_tolerance": (int, float),
    "tau_scale": (int, float),
    "velocity_scale": (int, float),
    "weights": (CostWeights,),
    "max_iter": (int,),
    "tolerance": (int, float),
    "constraint_tolerance": (int, float),
    "expand": (bool,),
    "structured_derivatives": (bool,),
    "kernels": (str,),
    "hessian": (str,),
    "gauss_newton_iterations": (int,),
    "gauss_newton_violation": (int, float),
    "variable_scaling": (bool,),
    "variable_scales": (VariableScales,),
    "window_phases": (int,),
    "overlap_phases": (int,),
    "diagnose": (bool,),
    "print_level": (int,),
}


def _check_types(options: TrajoptOptions) -> None:
    for name, types in _FIELD_TYPES.items():
        value = getattr(options, name)
        wrong_bool = isinstance(value, bool) and bool not in types
        if wrong_bool or not isinstance(value, types):
            expected = " or ".join(t.__name__ for t in types)
            raise ConfigError(name, value, f"must be of type {expected}")
        if float in types and not isinstance(value, bool):
            object.__setattr__(options, name, float(value))  # type: ignore[arg-type]
    if options.mu is not None:
        if isinstance(options.mu, bool) or not isinstance(options.mu, (int, float)):
            raise ConfigError("mu", options.mu, "must be a number or left out")
        object.__setattr__(options, "mu", float(options.mu))


def _choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ConfigError(name, value, "unknown choice", hint=f"one of: {', '.join(allowed)}")


def _at_least(name: str, value: int, low: int) -> None:
    if value < low:
        raise ConfigError(name, value, f"must be >= {low}")


def _positive(name: str, value: float) -> None:
    if not math.isfinite(value) or value <= 0.0:
        raise ConfigError(name, value, "must be finite and > 0")


def _nonnegative(name: str, value: float) -> None:
    if not math.isfinite(value) or value < 0.0:
        raise ConfigError(name, value, "must be finite and >= 0")
