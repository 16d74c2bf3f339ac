"""The named parameters of the knots and intervals, defined once (towr's ``variable_names.h``).

Everything numeric a stage function reads that is not a decision variable: the chart reference,
the contact frames at the footholds, the support polygon, the swing references, μ. A term lists
the parameters it needs; the formulation lays out each parameter once, whoever asks for it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hexopt.footsteps.support import support_halfplanes
from hexopt.robot.contact_geometry import tangent_basis
from hexopt.trajopt.formulation.term import Parameter, ProblemData
from hexopt.trajopt.schedule import KnotSchedule, touchdown

MAX_EDGES = 6  # support-polygon half-planes per knot (hexapod: at most 6 stance feet)


def support_polygon(
    schedule: KnotSchedule, k: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Half-planes ``rows · c ≤ offsets`` of knot ``k``'s stance polygon (none below 3 feet).

    Raises:
        ValueError: more than :data:`MAX_EDGES` edges.
    """
    stance = schedule.loaded[k]
    if stance.sum() < 3:
        return np.zeros((0, 2)), np.zeros(0)
    rows, offsets = support_halfplanes(schedule.footholds[k], stance)
    if len(rows) > MAX_EDGES:
        raise ValueError(f"support polygon with {len(rows)} edges > {MAX_EDGES}")
    return rows, offsets


def _normals(data: ProblemData, k: int) -> NDArray[np.float64]:
    holds = data.schedule.footholds[k]
    return np.asarray(data.terrain.normal(holds[:, 0], holds[:, 1]))


def _tangent(data: ProblemData, k: int, which: int) -> NDArray[np.float64]:
    return np.ravel([tangent_basis(n)[which] for n in _normals(data, k)])


def _edges(data: ProblemData, k: int) -> NDArray[np.float64]:
    edges = np.zeros((MAX_EDGES, 2))
    rows, _ = support_polygon(data.schedule, k)
    edges[: len(rows)] = rows
    return edges.ravel(order="F")


def _stance_cost_mask(data: ProblemData, k: int) -> NDArray[np.float64]:
    s = data.schedule
    return np.array(
        [s.contact[k, i] and not touchdown(s, k, i) for i in range(s.contact.shape[1])], dtype=float
    )


Q_REF = Parameter("q_ref", lambda d: d.nq, lambda data, k: data.guess.q[k])
"""Chart reference of the knot's configuration (the guess)."""
CONTACT_NORMALS = Parameter(
    "contact_normals", lambda d: 3 * d.nf, lambda data, k: _normals(data, k).ravel()
)
"""Unit terrain normals at each foot's foothold ``[3 nf]``."""
CONTACT_TANGENTS_1 = Parameter(
    "contact_tangents_1", lambda d: 3 * d.nf, lambda data, k: _tangent(data, k, 0)
)
"""First tangent of each foothold's contact frame ``[3 nf]``."""
CONTACT_TANGENTS_2 = Parameter(
    "contact_tangents_2", lambda d: 3 * d.nf, lambda data, k: _tangent(data, k, 1)
)
"""Second tangent ``[3 nf]``."""
SUPPORT_EDGES = Parameter("support_edges", lambda d: 2 * MAX_EDGES, _edges)
"""Outward normals of the stance polygon's edges ``[MAX_EDGES, 2]`` (column major, zero-padded)."""
SWING_MASK = Parameter(
    "swing_mask", lambda d: d.nf, lambda data, k: (~data.schedule.contact[k]).astype(float)
)
"""1 for feet in the air at the knot."""
SWING_REFERENCE = Parameter(
    "swing_reference", lambda d: 3 * d.nf, lambda data, k: data.schedule.swing_reference[k].ravel()
)
"""The plan's swing arc (foothold for stance feet) ``[3 nf]`` [m]."""
STANCE_COST_MASK = Parameter("stance_cost_mask", lambda d: d.nf, _stance_cost_mask)
"""1 for stance feet after their touch-down knot (their velocity is a cost, not a constraint)."""
FRICTION_COEFFICIENT = Parameter("mu", lambda d: 1, lambda data, k: np.array([data.mu]))
"""μ, as data so that one compiled kernel serves every μ."""
Q_REF_START = Parameter("q_ref_0", lambda d: d.nq, lambda data, k: data.guess.q[k])
"""Interval: chart reference of its first knot."""
Q_REF_END = Parameter("q_ref_1", lambda d: d.nq, lambda data, k: data.guess.q[k + 1])
"""Interval: chart reference of its last knot."""
INTERVAL_LENGTH = Parameter("dt", lambda d: 1, lambda data, k: data.schedule.dt[k : k + 1])
"""Interval: its length [s]."""
