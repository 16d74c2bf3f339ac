"""Is a height map plausible for this robot? Checked before any expensive stage runs.

A map whose heights are far out of proportion to the robot (a constant 1e6 m, elevations above
sea level, a 100 m cliff under a 20 cm robot) is almost always a units or offset mistake: it is
rejected with the numbers and the fix, instead of going into minutes of NLP.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hexopt.errors import TerrainError

#: Largest height span (max - min) of a map, in robot sizes.
SPAN_FACTOR = 20.0
#: Largest |median height| of a map, in robot sizes.
OFFSET_FACTOR = 100.0


def robot_size(robot: Any) -> float:
    """A robot's size [m]: the larger of its standing body height and its feet's reach."""
    feet = np.asarray(robot.nominal_feet_in_base, dtype=float)
    reach = float(np.max(np.linalg.norm(feet[:, :2], axis=1)))
    return max(float(robot.nominal_body_height), reach)


def check_heights(terrain: Any, robot: Any) -> None:
    """Reject heights out of proportion to the robot.

    The span (max - min) must be at most :data:`SPAN_FACTOR` robot sizes and the median height
    within :data:`OFFSET_FACTOR` robot sizes of zero (:func:`robot_size`).

    Raises:
        TerrainError: naming the map, its heights, the robot's size and the fix.

    """
    heights = np.asarray(terrain.heights, dtype=float)
    size = robot_size(robot)
    low, high, median = float(heights.min()), float(heights.max()), float(np.median(heights))
    name = terrain.name or "the terrain"
    if high - low > SPAN_FACTOR * size:
        raise TerrainError(
            f"{name}: heights span {high - low:.3g} m ({low:.3g} to {high:.3g} m), more than "
            f"{SPAN_FACTOR:g} times the robot's size ({size:.3g} m)",
            hint="check the height units (metres) or the image's height_range",
        )
    if abs(median) > OFFSET_FACTOR * size:
        raise TerrainError(
            f"{name}: heights lie around {median:.3g} m, more than {OFFSET_FACTOR:g} times the "
            f"robot's size ({size:.3g} m) from zero",
            hint="subtract the offset (e.g. heights - heights.min()) before using the map",
        )
