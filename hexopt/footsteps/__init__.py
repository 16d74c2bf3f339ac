"""Footstep planning: candidates from the cost map, reachability, stability, search."""

from hexopt.footsteps.plan import BodyPose, FootstepPlan, Phase

__all__ = ["BodyPose", "FootstepPlan", "Phase"]
