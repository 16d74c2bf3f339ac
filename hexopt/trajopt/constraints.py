"""Named constraint rows of the NLP, so a violation can be reported by name, knot and time.

Every row (and variable bound) has a :class:`RowInfo`, made by the constraint class that owns it
(:mod:`hexopt.trajopt.formulation`): its family name (e.g. ``"torque_limits"``), the knot and
time it belongs to, a detail (foot or joint names), the scale that makes its rows comparable
(violations are ranked after dividing by the scale) and how far the diagnosis may relax it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray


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
        relaxation: Size of a meaningful relaxation in the elastic diagnosis
            (:mod:`hexopt.trajopt.diagnosis`); ``None`` for rows that never give way (physics).

    """

    block: str
    knot: int
    time: float
    detail: str
    scale: float
    unit: str
    relaxation: float | None = None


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
