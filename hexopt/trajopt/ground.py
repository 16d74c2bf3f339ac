r"""How the NLP's stage functions see the terrain: inline, or as data so one kernel fits every map.

The swing-clearance rows need the terrain height ``h(x, y)`` [m] under a foot. Two models, with
the same values and derivatives at the solver's iterate:

* :class:`InterpolantGround`: the height map's B-spline is called inside the stage function
  (its data baked into the expression; the SX-VM path);
* :class:`LocalQuadraticGround`: the stage function takes, per contact point, the point
  ``(x₀, y₀)`` where the foot is *at the current iterate*, the height, gradient and Hessian of
  the B-spline there, and uses the second-order model

  .. math:: h(p) \approx h_0 + g_0^\top (p - p_0) + \tfrac12 (p - p_0)^\top H_0 (p - p_0).

  Evaluated with ``p₀ = p(w)`` (the transcription computes the data from ``w`` before every
  evaluation), its value, gradient and Hessian in ``w`` are exactly the B-spline's. The stage
  function no longer depends on the map, so a compiled kernel serves every terrain.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

#: Terrain data per contact point: ``x₀, y₀`` [m], ``h₀`` [m], ``∂h/∂x, ∂h/∂y`` [1],
#: ``∂²h/∂x², ∂²h/∂x∂y, ∂²h/∂y²`` [1/m].
POINT_DATA = 8


@dataclass(frozen=True)
class InterpolantGround:
    """The terrain's CasADi interpolant inside the expression (no terrain data input)."""

    height_fn: ca.Function

    per_point: int = 0

    def height(self, xy: Any, data: Any) -> Any:
        """Height [m] under ``xy`` (``data`` is empty)."""
        return self.height_fn(xy)


@dataclass(frozen=True)
class LocalQuadraticGround:
    """The terrain as data: a second-order model about each contact point's current position."""

    per_point: int = POINT_DATA

    def height(self, xy: Any, data: Any) -> Any:
        """Height [m] under ``xy`` from the point's 8 data values (see :data:`POINT_DATA`)."""
        dx, dy = xy[0] - data[0], xy[1] - data[1]
        slope = data[3] * dx + data[4] * dy
        curvature = data[5] * dx * dx + 2.0 * data[6] * dx * dy + data[7] * dy * dy
        return data[2] + slope + 0.5 * curvature


def ground_data_function(height_fn: ca.Function, order: int) -> ca.Function:
    """``xy [2] -> data [8]``: the point, then the height's derivatives up to ``order`` (0–2).

    Derivatives above ``order`` are zeros: an evaluation that needs only values (``g``) or
    first derivatives (``jac_g``) skips the slower second derivatives of the B-spline.
    """
    xy = ca.MX.sym("xy", 2)
    h = height_fn(xy)
    grad = ca.gradient(h, xy) if order >= 1 else ca.MX.zeros(2)
    if order >= 2:
        hess = ca.hessian(h, xy)[0]
        curvature = ca.vertcat(hess[0, 0], hess[0, 1], hess[1, 1])
    else:
        curvature = ca.MX.zeros(3)
    return ca.Function(f"ground_data_{order}", [xy], [ca.vertcat(xy, h, grad, curvature)])
