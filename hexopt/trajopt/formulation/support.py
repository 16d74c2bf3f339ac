"""Knot constraint on balance: the CoM ground projection inside the stance polygon."""

from __future__ import annotations

from typing import Any

import casadi as ca

from hexopt.trajopt.formulation.parameters import MAX_EDGES, SUPPORT_EDGES, support_polygon
from hexopt.trajopt.formulation.quantities import KnotQuantities
from hexopt.trajopt.formulation.term import INF, Constraint, Dims, ProblemData, RowBound


class SupportPolygon(Constraint):
    """``nₑ · c_xy ≤ dₑ − com_margin`` for each edge of the loaded feet's polygon [m].

    Switched off by a negative ``com_margin``; knots with fewer than 3 loaded feet have none.
    """

    name = "support_polygon"
    unit = "m"
    relaxation = 1e-3
    parameters = (SUPPORT_EDGES,)

    def size(self, dims: Dims) -> int:
        """:data:`MAX_EDGES` rows (zero-padded)."""
        return MAX_EDGES

    def rows(self, x: KnotQuantities) -> Any:
        """Edge normals times the CoM's ground projection."""
        return ca.mtimes(ca.reshape(x.p["support_edges"], MAX_EDGES, 2), x.com[:2])

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """One row per polygon edge."""
        margin = data.options.com_margin
        if margin < 0.0:
            return []
        rows, offsets = support_polygon(data.schedule, k)
        return [RowBound(e, -INF, float(offsets[e] - margin), f"edge {e}")
                for e in range(len(rows))]  # fmt: skip
