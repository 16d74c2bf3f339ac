"""Named constraint rows of the NLP, so a violation can be reported by name, knot and time.

Every block added to a :class:`ConstraintSet` keeps its name (e.g. ``"torque_limits"``), the
knot and time it belongs to, a detail (foot or joint names) and the scale that makes its rows
comparable (violations are ranked after dividing by the scale).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class RowInfo:
    """Where one scalar constraint (or variable bound) comes from.

    Attributes:
        block: Constraint family name (``"dynamics_base"``, ``"torque_limits"``, ...).
        knot: Knot index (-1 for none).
        time: Knot time [s] (nan for none).
        detail: Which component (joint, foot and axis, edge ...).
        scale: Size of a meaningful violation, in the row's units.
        unit: Unit of the row.

    """

    block: str
    knot: int
    time: float
    detail: str
    scale: float
    unit: str


@dataclass(frozen=True)
class Violation:
    """A violated row at the solver's final point."""

    block: str
    knot: int
    time: float
    detail: str
    amount: float
    unit: str
    relative: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "constraint": self.block,
            "knot": self.knot,
            "time": self.time,
            "detail": self.detail,
            "violation": self.amount,
            "unit": self.unit,
            "relative": self.relative,
        }

    def __str__(self) -> str:
        return (
            f"{self.block} at knot {self.knot} (t={self.time:.3f} s) {self.detail}: "
            f"violated by {self.amount:.3g} {self.unit}"
        )


@dataclass
class ConstraintSet:
    """Accumulates constraint expressions with bounds and row names."""

    exprs: list[Any] = field(default_factory=list)
    lower: list[NDArray[np.float64]] = field(default_factory=list)
    upper: list[NDArray[np.float64]] = field(default_factory=list)
    rows: list[RowInfo] = field(default_factory=list)

    def add(
        self,
        block: str,
        expr: Any,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        knot: int = -1,
        time: float = float("nan"),
        details: Sequence[str] | str = "",
        scale: float = 1.0,
        unit: str = "",
    ) -> None:
        """Add ``lower <= expr <= upper`` (scalars broadcast) as rows of block ``block``."""
        expr = ca.vec(expr)
        n = expr.shape[0]
        if n == 0:
            return
        self.exprs.append(expr)
        self.lower.append(np.broadcast_to(np.asarray(lower, dtype=float), (n,)).copy())
        self.upper.append(np.broadcast_to(np.asarray(upper, dtype=float), (n,)).copy())
        names = [details] * n if isinstance(details, str) else list(details)
        if len(names) != n:
            raise ValueError(f"{block}: {len(names)} details for {n} rows")
        self.rows += [RowInfo(block, knot, time, d, scale, unit) for d in names]

    def equal(self, block: str, expr: Any, value: ArrayLike = 0.0, **info: Any) -> None:
        """Add ``expr == value``."""
        self.add(block, expr, value, value, **info)

    @property
    def size(self) -> int:
        """Number of rows."""
        return len(self.rows)

    def expression(self) -> Any:
        """All rows stacked."""
        return ca.vertcat(*self.exprs) if self.exprs else ca.MX(0, 1)

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(lbg, ubg)`` stacked."""
        if not self.rows:
            return np.zeros(0), np.zeros(0)
        return np.concatenate(self.lower), np.concatenate(self.upper)


def violations(
    values: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    rows: Sequence[RowInfo],
    threshold: float,
) -> list[Violation]:
    """Rows whose value leaves its bounds by more than ``threshold`` (relative), worst first."""
    excess = np.maximum(lower - values, values - upper)
    excess = np.where(np.isnan(values), np.inf, np.maximum(excess, 0.0))
    scales = np.array([r.scale for r in rows]) if rows else np.zeros(0)
    relative = excess / scales
    order = np.argsort(-relative, kind="stable")
    out = []
    for j in order:
        if not relative[j] > threshold:
            break
        r = rows[j]
        out.append(
            Violation(
                r.block, r.knot, r.time, r.detail, float(excess[j]), r.unit, float(relative[j])
            )
        )
    return out


def summarise(found: Sequence[Violation], limit: int = 10) -> list[Violation]:
    """Keep the worst violation of each (block, knot), worst first, at most ``limit``."""
    seen: set[tuple[str, int]] = set()
    out = []
    for v in found:
        key = (v.block, v.knot)
        if key in seen:
            continue
        seen.add(key)
        out.append(v)
        if len(out) == limit:
            break
    return out
