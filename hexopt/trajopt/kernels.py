"""The NLP's per-knot and per-interval kernels: values, first and second derivatives.

One knot and one interval are differentiated symbolically (SX); the transcription maps the
results over the knots (:mod:`hexopt.trajopt.derivatives`). How they are evaluated is the
``kernels`` option:

* ``"compiled"`` (default): C code generated from each derivative kernel (the gradient, Jacobian
  and Hessian that IPOPT asks for, where nearly all evaluation time goes), compiled by gcc once
  per robot and options and cached on disk (:mod:`hexopt.trajopt.kernel_cache`); the terrain is
  data (:class:`~hexopt.trajopt.ground.LocalQuadraticGround`), so one library serves every map.
  The values ``f`` and ``g`` stay in the SX graph, which CasADi must be able to differentiate
  (IPOPT's interface builds a Lagrangian gradient from it; fatrop and sqpmethod use its AD);
* ``"sx"``: CasADi's SX virtual machine with the terrain's B-spline inline (the path before the
  compiled kernels; kept as the benchmark baseline and for machines without a C compiler).

The second-derivative kernel depends on the ``hessian`` option: ``"exact"`` (Hessian of the
Lagrangian), ``"gauss_newton"`` (``2 σ JᵣᵀJᵣ`` of the cost residuals: constraint curvature and
the residuals' own curvature dropped), ``"gauss_newton_then_exact"`` (both kernels: the
solver's first iterations take the Gauss–Newton one, see :mod:`hexopt.trajopt.hessian_switch`)
or ``"limited_memory"`` (none: the solver's quasi-Newton approximation).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import casadi as ca

from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.formulation import WalkingFormulation
from hexopt.trajopt.ground import InterpolantGround, LocalQuadraticGround
from hexopt.trajopt.kernel_cache import compiled_functions
from hexopt.trajopt.options import TrajoptOptions

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


@dataclass(frozen=True)
class StageKernels:
    """The kernels of one knot and one interval (compiled or SX).

    Attributes:
        knot_eval: ``(w, p, t) -> (rows, costs)``; interval_eval: ``(w0, w1, p, t) -> (rows,
            rate)``.
        knot_grad: ``(w, p, t) -> (cost, ∇cost)``; interval_grad: ``(w0, w1, p, t) -> (rate,
            ∇rate [2 nw])``.
        knot_jac: ``(w, p, t) -> (rows, ∂rows/∂w)``; interval_jac: ``(w0, w1, p, t) -> (rows,
            ∂rows/∂(w0, w1))``.
        knot_hess: ``(w, p, t, σ, λ) -> triu ∇²L``; interval_hess: the same over ``(w0, w1)``;
            ``None`` for a limited-memory Hessian.
        knot_hess_gauss_newton, interval_hess_gauss_newton: The Gauss–Newton kernels beside the
            exact ones (``hessian = "gauss_newton_then_exact"``), else ``None``.
        knot_points, interval_points: Where the terrain data is needed (``None``: terrain
            inline).
        ground_per_point: Terrain data values per contact point (0: terrain inline).
        compile_times: Compiler wall time per kernel built in this run [s].

    """

    knot_eval: ca.Function
    knot_grad: ca.Function
    knot_jac: ca.Function
    knot_hess: ca.Function | None
    interval_eval: ca.Function
    interval_grad: ca.Function
    interval_jac: ca.Function
    interval_hess: ca.Function | None
    knot_hess_gauss_newton: ca.Function | None
    interval_hess_gauss_newton: ca.Function | None
    knot_points: ca.Function | None
    interval_points: ca.Function | None
    ground_per_point: int
    compile_times: dict[str, float] = field(default_factory=dict)


def _symbols(fn: ca.Function) -> list[Any]:
    return [ca.SX.sym(fn.name_in(i), fn.sparsity_in(i)) for i in range(fn.n_in())]


def _hessian(
    name: str, rows: Any, objective: Any, residual: Any, x: Any, inputs: list[Any], mode: str
) -> ca.Function:
    sigma, lam = ca.SX.sym("sigma"), ca.SX.sym("lam", rows.shape[0])
    if mode == "exact":
        hess = ca.hessian(sigma * objective + ca.dot(lam, rows), x)[0]
    else:
        jr = ca.jacobian(residual, x)
        hess = 2.0 * sigma * ca.mtimes(jr.T, jr)
    return ca.Function(name, [*inputs, sigma, lam], [ca.triu(hess)])


def symbolic_kernels(
    robot: Robot,
    twin: Any,
    terrain: HeightMap,
    options: TrajoptOptions,
    formulation: WalkingFormulation | None = None,
) -> StageKernels:
    """The SX kernels of ``formulation`` (terrain inline for ``kernels = "sx"``, else data).

    ``formulation`` defaults to the standard one of ``robot`` and ``options``.
    """
    inline = options.kernels == "sx"
    height = terrain.casadi_interpolant("bspline")
    ground = InterpolantGround(height) if inline else LocalQuadraticGround()
    formulation = formulation or WalkingFormulation(robot, options)
    knot = formulation.knot_function(twin, ground)
    interval = formulation.interval_function(twin, ground)
    w, p, t = _symbols(knot)
    rows, costs, residuals = knot(w, p, t)
    cost = ca.sum1(costs)
    w0, w1, pi, ti = _symbols(interval)
    rows_i, rate, residual_i = interval(w0, w1, pi, ti)
    w01 = ca.vertcat(w0, w1)
    k_in, i_in = [w, p, t], [w0, w1, pi, ti]
    switched = options.hessian == "gauss_newton_then_exact"
    hessian = "exact" if switched else options.hessian
    gn = "gauss_newton"
    knot_gn, interval_gn = (
        (
            _hessian(f"hexopt_knot_hess_{gn}", rows, cost, residuals, w, k_in, gn),
            _hessian(f"hexopt_interval_hess_{gn}", rows_i, rate, residual_i, w01, i_in, gn),
        )
        if switched
        else (None, None)
    )
    return StageKernels(
        knot_eval=ca.Function("hexopt_knot_eval", k_in, [rows, costs]),
        knot_grad=ca.Function("hexopt_knot_grad", k_in, [cost, ca.gradient(cost, w)]),
        knot_jac=ca.Function("hexopt_knot_jac", k_in, [rows, ca.jacobian(rows, w)]),
        knot_hess=None
        if hessian == "limited_memory"
        else _hessian(f"hexopt_knot_hess_{hessian}", rows, cost, residuals, w, k_in, hessian),
        interval_eval=ca.Function("hexopt_interval_eval", i_in, [rows_i, rate]),
        interval_grad=ca.Function("hexopt_interval_grad", i_in, [rate, ca.gradient(rate, w01)]),
        interval_jac=ca.Function("hexopt_interval_jac", i_in, [rows_i, ca.jacobian(rows_i, w01)]),
        interval_hess=None
        if hessian == "limited_memory"
        else _hessian(
            f"hexopt_interval_hess_{hessian}", rows_i, rate, residual_i, w01, i_in, hessian
        ),
        knot_hess_gauss_newton=knot_gn,
        interval_hess_gauss_newton=interval_gn,
        knot_points=None if inline else formulation.knot_points_function(twin),
        interval_points=None if inline else formulation.interval_points_function(twin),
        ground_per_point=ground.per_point,
    )


KERNEL_FIELDS = (
    "knot_eval", "knot_grad", "knot_jac", "knot_hess", "interval_eval", "interval_grad",
    "interval_jac", "interval_hess", "knot_hess_gauss_newton", "interval_hess_gauss_newton",
    "knot_points", "interval_points",
)  # fmt: skip
#: The kernels the structured derivatives call (the ``*_eval`` ones serve the SX graph only).
COMPILED_FIELDS = tuple(name for name in KERNEL_FIELDS if not name.endswith("_eval"))


def compile_kernels(symbolic: StageKernels) -> StageKernels:
    """Compiled equivalents of ``symbolic`` (built into, or loaded from, the on-disk cache).

    Raises:
        KernelBuildError: no compiler, or a failed build.
    """
    names = [name for name in COMPILED_FIELDS if getattr(symbolic, name) is not None]
    compiled, times = compiled_functions([getattr(symbolic, name) for name in names])
    values: dict[str, Any] = {name: getattr(symbolic, name) for name in KERNEL_FIELDS}
    values.update(zip(names, compiled))
    return StageKernels(**values, ground_per_point=symbolic.ground_per_point, compile_times=times)
