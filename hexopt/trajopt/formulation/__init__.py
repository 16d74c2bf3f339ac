"""The walking NLP's formulation: one class per constraint, cost term and bound.

* :mod:`~hexopt.trajopt.formulation.term`: the base classes (:class:`Constraint`, :class:`Cost`,
  :class:`VariableBound`, :class:`Parameter`) and the sizes;
* :mod:`~hexopt.trajopt.formulation.parameters`: the named parameters, defined once;
* :mod:`~hexopt.trajopt.formulation.quantities`: what terms are written in (a knot's dynamics,
  feet, CoM, terrain; an interval's integration rule and samples);
* the constraints: :mod:`~.dynamics`, :mod:`~.contact`, :mod:`~.support`, :mod:`~.swing`,
  :mod:`~.integration`; the costs: :mod:`~.costs`; the variable bounds: :mod:`~.bounds`;
* :mod:`~hexopt.trajopt.formulation.formulation`: :class:`WalkingFormulation`, the assembly.
"""

from hexopt.trajopt.formulation.formulation import Row, WalkingFormulation
from hexopt.trajopt.formulation.term import (
    Constraint,
    Cost,
    Dims,
    Parameter,
    ProblemData,
    RowBound,
    VariableBound,
)

__all__ = [
    "Constraint",
    "Cost",
    "Dims",
    "Parameter",
    "ProblemData",
    "Row",
    "RowBound",
    "VariableBound",
    "WalkingFormulation",
]
