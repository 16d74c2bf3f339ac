"""Verification results: one :class:`Check` per property, in a :class:`VerificationReport`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Check:
    """One verified property.

    Attributes:
        name: Short stable name (e.g. ``"base_wrench_residual"``).
        value: The measured worst value, in ``unit``.
        tolerance: The bound ``value`` is compared against.
        passed: Whether the property holds.
        unit: Unit of ``value`` and ``tolerance``.
        sense: ``"<="`` (value must not exceed tolerance) or ``">="``.
        where: Where the worst value occurs (knot, time [s], foot or joint), for failures.
        description: What the check means, in words.

    """

    name: str
    value: float
    tolerance: float
    passed: bool
    unit: str = ""
    sense: str = "<="
    where: str = ""
    description: str = ""

    @staticmethod
    def bound(
        name: str,
        value: float,
        tolerance: float,
        *,
        sense: str = "<=",
        unit: str = "",
        where: str = "",
        description: str = "",
    ) -> Check:
        """Build a check that passes if ``value <= tolerance`` (or ``>=``); NaN always fails."""
        value = float(value)
        ok = value <= tolerance if sense == "<=" else value >= tolerance
        return Check(
            name,
            value,
            float(tolerance),
            bool(ok and math.isfinite(value)),
            unit,
            sense,
            where,
            description,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "name": self.name,
            "value": self.value,
            "tolerance": self.tolerance,
            "sense": self.sense,
            "unit": self.unit,
            "passed": self.passed,
            "where": self.where,
            "description": self.description,
        }


@dataclass(frozen=True)
class VerificationReport:
    """All checks of one trajectory.

    Attributes:
        checks: The checks in the order they ran.
        source: The file (or ``"<memory>"``) that was verified.
        times: Wall time of each group of checks [s].
        notes: Where the physical parameters came from, whether the robot description is the
            one the file was made with, and every parameter the file claims differently.
        limits: The physical parameters used (:class:`~hexopt.verify.physics.PhysicsLimits`).
        solver: What the file records of its solve (name, status, converged, iterations).

    """

    checks: tuple[Check, ...]
    source: str = "<memory>"
    times: dict[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    limits: dict[str, float] = field(default_factory=dict)
    solver: dict[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Whether every check passed."""
        return bool(self.checks) and all(c.passed for c in self.checks)

    @property
    def failed(self) -> tuple[Check, ...]:
        """The checks that failed."""
        return tuple(c for c in self.checks if not c.passed)

    def __getitem__(self, name: str) -> Check:
        """Return the check called ``name``."""
        for check in self.checks:
            if check.name == name:
                return check
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (for ``report.json``)."""
        return {
            "source": self.source,
            "passed": self.passed,
            "times": dict(self.times),
            "notes": list(self.notes),
            "limits": dict(self.limits),
            "solver": dict(self.solver),
            "checks": [c.to_dict() for c in self.checks],
        }

    def solver_line(self) -> str:
        """Whether the solver converged, as the file records it."""
        if not self.solver:
            return "solver: the file records no solver status"
        converged = self.solver.get("converged")
        verdict = "status unknown"
        if isinstance(converged, bool):
            verdict = "converged" if converged else "did NOT converge"
        name, status = self.solver.get("name", "?"), self.solver.get("status", "?")
        iterations = self.solver.get("iterations", "?")
        return f"solver: {name} {verdict} ({status}, {iterations} iterations)"

    def format_table(self) -> str:
        """One line per check: name, value, tolerance, PASS/FAIL and where the worst value is."""
        width = max((len(c.name) for c in self.checks), default=10)
        lines = [f"verification of {self.source}", f"  {self.solver_line()}"]
        lines += [f"  note: {note}" for note in self.notes]
        for c in self.checks:
            status = "PASS" if c.passed else "FAIL"
            where = f"  (worst at {c.where})" if c.where and not c.passed else ""
            lines.append(
                f"  {status}  {c.name:<{width}}  {c.value:11.3e} {c.sense} {c.tolerance:9.3e} "
                f"{c.unit}{where}"
            )
        verdict = "all checks passed" if self.passed else f"{len(self.failed)} check(s) FAILED"
        lines.append(verdict)
        return "\n".join(lines)
