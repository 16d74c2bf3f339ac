r"""Variable scaling: the solver works on ``y = w / s``, each variable divided by its typical size.

IPOPT's own scaling (``nlp_scaling_method``) scales the objective and the constraint rows, not
the variables. The walking NLP's variables differ in size by two orders of magnitude (chart
offsets of centimetres, accelerations of metres per second squared, forces in units of
``m·g``), and IPOPT's inertia correction adds ``δ·I`` to the Hessian at nearly every iteration
(its exact Hessian has a few directions of negative curvature, from the constraints): in the
unscaled variables that ``δ`` swamps the small curvature of the large variables (the
accelerations weigh ``1e-4`` in the cost), and IPOPT creeps. With ``s`` the typical sizes
(:class:`~hexopt.trajopt.options.VariableScales`, chosen from the physics, not tuned),
``hexopt bench problems --baseline variable_scaling=False,linear_solver_threads=0`` measured
43 IPOPT iterations instead of 117 on the default problem (0.34 of the process CPU time, one
BLAS thread included), 48 instead of 99 on ``flat`` (0.35), 58 instead of 62 on ``gap``
(0.72), 41 instead of 83 on ``real_dem`` (0.66); 40 instead of 46 on the 8-step bench walk.

The scaled problem is exact, not an approximation: with ``S = diag(s)``,

.. math::

    \tilde f(y) = f(S y), \quad \nabla \tilde f = S \nabla f, \quad
    \tilde J = J S, \quad \tilde H = S H S,

and the bounds and the initial guess are divided by ``s``; the solution is multiplied back.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.trajopt.options import VariableScales


def scale_vector(
    scales: VariableScales, nv: int, stage_size: int, knots: int
) -> NDArray[np.float64]:
    """The divisors of all ``knots × stage_size`` variables (stage layout ``[δ, v, a, f]``)."""
    stage = np.concatenate(
        [
            np.full(nv, scales.configuration),
            np.full(nv, scales.velocity),
            np.full(nv, scales.acceleration),
            np.full(stage_size - 3 * nv, scales.force),
        ]
    )
    return np.tile(stage, knots)


def scaled_nlp(nlp: Any, scale: NDArray[np.float64]) -> Any:
    """``nlp`` (a :class:`~hexopt.trajopt.transcription.WalkingNLP`) in the variables ``w / scale``.

    The values ``f``, ``g``, the structured derivatives (if any), the guess and the variable
    bounds are transformed; rows, names and bounds of ``g`` are unchanged.
    """
    w = nlp.nlp["x"]
    y = ca.MX.sym("y", w.shape[0])
    s = ca.DM(scale)
    values = ca.Function("unscaled_values", [w], [nlp.nlp["f"], nlp.nlp["g"]])
    f, g = values(s * y)
    derivatives = None
    if nlp.derivatives is not None:
        derivatives = _scaled_derivatives(nlp.derivatives, scale, y)
    return replace(
        nlp,
        nlp={"x": y, "f": f, "g": g},
        derivatives=derivatives,
        w0=nlp.w0 / scale,
        lbw=nlp.lbw / scale,
        ubw=nlp.ubw / scale,
    )


def _scaled_derivatives(
    derivatives: dict[str, ca.Function], scale: NDArray[np.float64], y: Any
) -> dict[str, ca.Function]:
    s = ca.DM(scale)
    diag = ca.DM(ca.Sparsity.diag(scale.size), scale)
    p = ca.MX.sym("p", 0)
    x = s * y
    f, grad = derivatives["grad_f"](x, p)
    out = {
        "grad_f": ca.Function("nlp_grad_f", [y, p], [f, s * grad], ["x", "p"], ["f", "grad_f_x"])
    }
    g, jac = derivatives["jac_g"](x, p)
    out["jac_g"] = ca.Function(
        "nlp_jac_g", [y, p], [g, ca.mtimes(jac, diag)], ["x", "p"], ["g", "jac_g_x"]
    )
    if "hess_lag" in derivatives:
        fn = derivatives["hess_lag"]
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", fn.size1_in(3))
        hess = ca.mtimes(diag, ca.mtimes(fn(x, p, lam_f, lam_g), diag))
        out["hess_lag"] = ca.Function(
            "nlp_hess_l", [y, p, lam_f, lam_g], [hess],
            ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"],
        )  # fmt: skip
    return out
