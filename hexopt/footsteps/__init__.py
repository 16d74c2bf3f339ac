"""Footstep planning: candidates from the cost map, reachability, stability, search.

``plan_footsteps(terrain, cost, valid, LegGeometry.from_robot(robot), gait, start, goal,
PlannerOptions())`` returns a :class:`FootstepPlan` (see :mod:`hexopt.footsteps.search` for the
algorithm); ``hexopt footsteps PROBLEM.toml --out DIR`` runs it on a problem file.
"""

from hexopt.footsteps.plan import BodyPose, FootstepPlan, Phase

__all__ = [
    "BodyPose",
    "FootholdCandidates",
    "FootstepPlan",
    "FootstepSearch",
    "Goal",
    "LegGeometry",
    "Phase",
    "PlannerOptions",
    "ReachMap",
    "foothold_candidates",
    "geometric_cost",
    "plan_footsteps",
    "stability_margin",
    "stability_margins",
    "support_halfplanes",
]

_LAZY = {
    "FootholdCandidates": "hexopt.footsteps.candidates",
    "foothold_candidates": "hexopt.footsteps.candidates",
    "FootstepSearch": "hexopt.footsteps.search",
    "Goal": "hexopt.footsteps.state",
    "LegGeometry": "hexopt.footsteps.walker",
    "PlannerOptions": "hexopt.footsteps.options",
    "ReachMap": "hexopt.footsteps.reach",
    "geometric_cost": "hexopt.footsteps.geometric_cost",
    "plan_footsteps": "hexopt.footsteps.planner",
    "stability_margin": "hexopt.footsteps.support",
    "stability_margins": "hexopt.footsteps.support",
    "support_halfplanes": "hexopt.footsteps.support",
}


def __getattr__(name: str) -> object:
    """Import the search's public names on first use (``hexopt.footsteps.plan`` stays light)."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'hexopt.footsteps' has no attribute {name!r}")
