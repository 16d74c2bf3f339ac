"""Gaits: contact schedules (tripod, ripple, wave, user sequence) from the robot's leg order."""

from hexopt.gait.options import GAIT_TYPES, GaitOptions
from hexopt.gait.schedule import Gait, leg_layout, make_gait, swing_groups

__all__ = ["GAIT_TYPES", "Gait", "GaitOptions", "leg_layout", "make_gait", "swing_groups"]
