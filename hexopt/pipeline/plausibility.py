"""Is a height map plausible for this robot? Checked before any expensive stage runs.

A map whose heights are far out of proportion to the robot (a constant 1e6 m, elevations above
sea level, a 100 m cliff under a 20 cm robot) is almost always a units or offset mistake: it is
rejected with the numbers and the fix, instead of going into minutes of NLP.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hexopt.errors import TerrainError

if TYPE_CHECKING:
    from hexopt.pipeline.problem import Problem
    from hexopt.robot.robot import Robot
    from hexopt.terrain.heightmap import HeightMap

#: Largest height span (max - min) of a map, in robot sizes.
SPAN_FACTOR = 20.0
#: Largest |median height| of a map, in robot sizes.
OFFSET_FACTOR = 100.0


def robot_size(robot: Robot) -> float:
    """A robot's size [m]: the larger of its standing body height and its feet's reach."""
    feet = np.asarray(robot.nominal_feet_in_base, dtype=float)
    reach = float(np.max(np.linalg.norm(feet[:, :2], axis=1)))
    return max(float(robot.nominal_body_height), reach)


def check_heights(terrain: HeightMap, robot: Robot) -> None:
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


def standing_feet(robot: Robot) -> np.ndarray:
    """``[n_feet, 2]`` horizontal positions [m] of the standing robot's feet in its base frame."""
    feet = robot.nominal_feet_in_base
    feet = np.asarray(feet() if callable(feet) else feet, dtype=float)
    return feet[:, :2]


def footprint_margins(feet_xy: np.ndarray, yaw: float) -> tuple[float, float]:
    """Half-extents ``(along x, along y)`` [m] of the feet turned by ``yaw`` [rad] in the world."""
    c, s = math.cos(yaw), math.sin(yaw)
    world = feet_xy @ np.array([[c, s], [-s, c]])
    return float(np.max(np.abs(world[:, 0]))), float(np.max(np.abs(world[:, 1])))


def check_endpoints(terrain: HeightMap, problem: Problem, feet_xy: np.ndarray) -> None:
    """Fail early, with the reason, when the robot cannot stand at the start or the goal.

    Every foot of the standing robot (``feet_xy`` [m] in its base frame, turned by the start
    yaw, or the goal yaw when given) must be on the map when its body is at the start or at the
    goal centre.

    Raises:
        TerrainError: a point is off the map or too close to its edge; the message names the
            point, the map's extent and the room the robot needs.

    """
    x0, x1, y0, y1 = terrain.extent
    goal_yaw = problem.start.yaw if problem.goal.yaw is None else problem.goal.yaw
    points = {
        "start": (problem.start.x, problem.start.y, problem.start.yaw),
        "goal": (problem.goal.x, problem.goal.y, goal_yaw),
    }
    for label, (x, y, yaw) in points.items():
        mx, my = footprint_margins(np.asarray(feet_xy, dtype=float), yaw)
        if x - mx < x0 or x + mx > x1 or y - my < y0 or y + my > y1:
            where = "off the map" if not bool(terrain.contains(x, y)) else "too close to its edge"
            if x1 - x0 < 2 * mx or y1 - y0 < 2 * my:
                raise TerrainError(
                    f"the terrain map ({x1 - x0:.3f} m x {y1 - y0:.3f} m) is smaller than the "
                    f"robot's standing footprint ({2 * mx:.3f} m x {2 * my:.3f} m)",
                    hint="use a larger map (more cells or a coarser resolution)",
                )
            raise TerrainError(
                f"the {label} ({x:.3f}, {y:.3f}) m is {where}: the terrain covers "
                f"x in [{x0:.3f}, {x1:.3f}] m, y in [{y0:.3f}, {y1:.3f}] m and the standing "
                f"robot's feet reach {mx:.3f} m along x and {my:.3f} m along y from its body",
                hint=f"move the {label} inside x in [{x0 + mx:.3f}, {x1 - mx:.3f}], "
                f"y in [{y0 + my:.3f}, {y1 - my:.3f}] (--goal X Y) or use a larger map",
            )
