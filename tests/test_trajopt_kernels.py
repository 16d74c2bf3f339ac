from hexopt.robot import SymbolicTwin
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.kernel_cache import entry_for
from hexopt.trajopt.kernels import COMPILED_FIELDS, symbolic_kernels
from hexopt.trajopt.options import CostWeights, TrajoptOptions


def _keys(robot, terrain, options):
    kernels = symbolic_kernels(robot, SymbolicTwin(robot), terrain, options)
    return {name: entry_for(getattr(kernels, name)).key for name in COMPILED_FIELDS
            if getattr(kernels, name) is not None}  # fmt: skip


def test_one_compiled_kernel_set_serves_every_terrain(robot):
    """The compiled kernels' cache keys do not depend on the map (terrain enters as data)."""
    flat = make_terrain("flat", length=1.5, width=1.0)
    rough = make_terrain("fractal", length=2.0, width=1.2, seed=3)
    assert _keys(robot, flat, TrajoptOptions()) == _keys(robot, rough, TrajoptOptions())


def test_options_that_shape_the_expressions_change_the_keys(robot):
    """Cost weights and the Hessian choice change the kernels they enter, so their keys."""
    flat = make_terrain("flat", length=1.5, width=1.0)
    base = _keys(robot, flat, TrajoptOptions())
    heavier = _keys(robot, flat, TrajoptOptions(weights=CostWeights(torque=2.0)))
    assert base["knot_grad"] != heavier["knot_grad"]
    assert base["knot_points"] == heavier["knot_points"]
    gauss_newton = _keys(robot, flat, TrajoptOptions(hessian="gauss_newton"))
    assert base["knot_hess"] != gauss_newton["knot_hess"]
    assert base["knot_jac"] == gauss_newton["knot_jac"]


def test_switched_hessian_shares_the_two_modes_kernels(robot):
    """gauss_newton_then_exact compiles nothing of its own: its two Hessian kernels are the
    exact mode's and the Gauss–Newton mode's (same cache entries)."""
    flat = make_terrain("flat", length=1.5, width=1.0)
    switched = _keys(robot, flat, TrajoptOptions(hessian="gauss_newton_then_exact"))
    exact = _keys(robot, flat, TrajoptOptions(hessian="exact"))
    gauss_newton = _keys(robot, flat, TrajoptOptions(hessian="gauss_newton"))
    for stage in ("knot", "interval"):
        assert switched[f"{stage}_hess"] == exact[f"{stage}_hess"]
        assert switched[f"{stage}_hess_gauss_newton"] == gauss_newton[f"{stage}_hess"]
    assert "knot_hess_gauss_newton" not in exact
