"""The building blocks of the walking NLP: named parameters, constraints, costs, bounds.

Each constraint of the NLP is one class owning everything about it (the towr ``constraints/``
shape): its symbolic rows, the parameters those rows read, which rows apply at a knot and with
what bounds, the rows' names, their unit and the scale of a meaningful violation, and how far
the elastic diagnosis may relax it (:mod:`hexopt.trajopt.diagnosis`). A cost term is one class
owning its residual. :class:`~hexopt.trajopt.formulation.formulation.WalkingFormulation`
assembles them; the transcription only maps and orders what the formulation gives it.

A knot term sees :class:`~hexopt.trajopt.formulation.quantities.KnotQuantities` (the knot's
configuration, dynamics, feet, ...), an interval term
:class:`~hexopt.trajopt.formulation.quantities.IntervalQuantities`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.guess import InitialGuess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule

INF = np.inf


@dataclass(frozen=True)
class Dims:
    """Sizes of one knot's variables ``w_k = [δ (nv), v (nv), a (nv), f (3 nf), g (3 nf × m)]``.

    ``f`` are the knot's contact forces, ``g`` the contact forces at the ``m`` dynamics samples
    inside the interval that starts at the knot (:mod:`hexopt.trajopt.formulation.samples`),
    all in units of ``m·g``.

    Attributes:
        nq: Configuration size; nv: tangent size; nj: joints; nf: feet.
        force_samples: ``m``, dynamics samples per interval.

    """

    nq: int
    nv: int
    nj: int
    nf: int
    force_samples: int = 0

    @property
    def nw(self) -> int:
        """Variables per knot."""
        return 3 * self.nv + 3 * self.nf * (1 + self.force_samples)


@dataclass(frozen=True)
class ProblemData:
    """The numeric facts the parameters and bounds are made from.

    Attributes:
        robot: Loaded robot (limits, mass, leg and joint names).
        terrain: Height map.
        schedule: Knot grid (robot leg order).
        guess: Initial guess (its configurations are the chart references).
        options: Transcription options.
        mu: Friction coefficient.

    """

    robot: Any
    terrain: HeightMap
    schedule: KnotSchedule
    guess: InitialGuess
    options: TrajoptOptions
    mu: float

    @property
    def weight(self) -> float:
        """Robot weight ``m·g`` [N]."""
        return float(self.robot.mass) * 9.81


@dataclass(frozen=True)
class Parameter:
    """A named parameter vector of a knot (or an interval), defined once, shared by name.

    Attributes:
        name: Name (terms ask for parameters by this name).
        size: Its length for the given sizes.
        value: Its numeric value at knot (interval) ``k``.

    """

    name: str
    size: Callable[[Dims], int]
    value: Callable[[ProblemData, int], NDArray[np.float64]]


@dataclass(frozen=True)
class RowBound:
    """One applied row of a constraint at one knot (or interval).

    Attributes:
        row: Row inside the constraint's rows.
        lower, upper: Bounds.
        detail: Which component (joint, foot and axis, edge, ...).
        time: Time of the row [s] when it is not the knot's (interval samples).

    """

    row: int
    lower: float
    upper: float
    detail: str
    time: float | None = None


class Constraint(ABC):
    """One constraint family: rows, parameters, bounds, names and scale in one place.

    Class attributes:
        name: Family name in reports (``"torque_limits"``).
        unit: Unit of the rows.
        scale: Size of a meaningful violation, in ``unit`` (violations are ranked by it).
        relaxation: Size σ of a meaningful relaxation in the elastic diagnosis; ``None`` for the
            physics, which never gives way.
        parameters: The parameters the rows read.
        gap: Interval constraints only: the rows link knot ``k`` to ``k+1`` (the integration
            rule), so in the stage-wise order they come first, before knot ``k``'s path rows.

    """

    name: ClassVar[str]
    unit: ClassVar[str]
    scale: ClassVar[float] = 1e-6
    relaxation: ClassVar[float | None] = None
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    gap: ClassVar[bool] = False

    @abstractmethod
    def size(self, dims: Dims) -> int:
        """Number of rows (the same at every knot; :meth:`bounds` picks the applied ones)."""

    @abstractmethod
    def rows(self, x: Any) -> Any:
        """The rows (SX column) from a knot's or an interval's quantities."""

    @abstractmethod
    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """The rows that apply at knot (interval) ``k``, with their bounds and names."""


class Cost(ABC):
    """One cost term ``||r||²`` of its weighted residual ``r`` (a mean over knots or intervals).

    Class attributes:
        name: Term name (the field of :class:`~hexopt.trajopt.options.CostWeights`).
        parameters: The parameters the residual reads.

    """

    name: ClassVar[str]
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def __init__(self, options: TrajoptOptions) -> None:
        self.options = options
        self.weight = float(getattr(options.weights, self.name))

    def residual(self, x: Any) -> Any:
        """The weighted residual ``√weight · r``."""
        return np.sqrt(self.weight) * self.unweighted(x)

    @abstractmethod
    def unweighted(self, x: Any) -> Any:
        """The residual ``r`` (SX column)."""


@dataclass(frozen=True)
class VariableBox:
    """Bounds on one component of a knot's variables (see :class:`VariableBound`).

    Attributes:
        lower, upper: Bounds on the component (``±inf`` where this bound sets none).
        names: One detail per entry.

    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    names: list[str]


class VariableBound(ABC):
    """A bound on one component of the knot variables.

    Components: ``"delta"``, ``"v"``, ``"a"``, ``"f"``, ``"g"``. Bounds are applied in the
    formulation's order (a later bound overrides where it sets one).

    Class attributes:
        name: Family name in reports; component: the component bounded; unit, scale,
            relaxation: as for :class:`Constraint`.

    """

    name: ClassVar[str]
    component: ClassVar[str]
    unit: ClassVar[str]
    scale: ClassVar[float] = 1e-6
    relaxation: ClassVar[float | None] = None

    @abstractmethod
    def box(self, data: ProblemData, k: int) -> VariableBox | None:
        """The bounds at knot ``k`` (``None``: none at this knot)."""
