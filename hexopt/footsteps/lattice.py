"""The body-pose lattice of one search phase: where the body may be at the end of the phase.

From the body pose ``(x, y, yaw)`` the lattice advances along a walking direction ``u`` (toward
the goal, or along the route when one guides the search) by the fractions
``planner.advance_fractions`` of the phase's largest advance (``stride / n_phases`` at the
stride level being tried, never past the goal), steps sideways by ``planner.lateral_offsets``
× the nominal advance, and turns toward the walking heading by at most ``planner.max_turn``.
When ``detour`` is set (the straight way is blocked) it also turns by ``±max_turn`` whatever
the heading and steps sideways by a whole nominal advance each way, so the body can walk
around an obstacle. Heights and tilts are filled in by the expansion from the feet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.footsteps.frames import wrap_angle
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.state import Goal
from hexopt.footsteps.step_length import StepLengths


@dataclass(frozen=True, eq=False)
class Lattice:
    """Candidate body poses after one phase.

    Attributes:
        body: ``[B, 6]`` poses ``(x, y, z, yaw, roll, pitch)`` [m, rad] (z, roll, pitch zero).
        lateral: ``[B]`` sideways offset per nominal advance [-].
        advance: ``[B]`` distance [m] moved along the walking direction.

    """

    body: NDArray[np.float64]
    lateral: NDArray[np.float64]
    advance: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.body.shape[0])


def body_lattice(
    pose: NDArray[np.float64],
    goal: Goal,
    direction: NDArray[np.float64] | None,
    options: PlannerOptions,
    steps: StepLengths,
    stride: float,
    detour: bool = False,
) -> Lattice:
    """Body poses reachable in one phase from ``pose = (x, y, z, yaw, ...)``.

    Args:
        pose: The body pose before the phase.
        goal: The goal (its direction when ``direction`` is None; its yaw once close).
        direction: Unit walking direction ``[2]``; None: straight to the goal.
        options: Planner options (advance fractions, lateral offsets, max turn).
        steps: The search's step lengths (nominal advance: unit of the sideways offsets).
        stride: The stride level tried [m] (largest advance ``stride / n_phases``).
        detour: Add the turns and sideways steps that walk around an obstacle.

    """
    pos, yaw = pose[:2], float(pose[3])
    to_goal = np.array([goal.x, goal.y]) - pos
    dist = float(np.linalg.norm(to_goal))
    if direction is not None:
        u = np.asarray(direction, dtype=float)
    else:
        u = to_goal / dist if dist > 1e-9 else np.array([np.cos(yaw), np.sin(yaw)])
    v = np.array([-u[1], u[0]])
    nominal_advance = steps.advance
    reach = min(stride / steps.n_phases, dist)
    advances = sorted({round(a * reach, 6) for a in options.advance_fractions})
    offsets = set(options.lateral_offsets) | ({-1.0, 1.0} if detour else set())
    laterals = sorted({round(o * nominal_advance, 6) for o in offsets})
    heading = float(np.arctan2(u[1], u[0]))
    if goal.yaw is not None and dist < steps.nominal:
        heading = goal.yaw
    turn = options.max_turn
    dyaw = float(np.clip(wrap_angle(heading - yaw), -turn, turn))
    yaws = [yaw] if abs(dyaw) < 1e-3 else [yaw, yaw + dyaw]
    if detour and turn > 0:
        yaws += [y for y in (yaw - turn, yaw + turn) if min(abs(y - w) for w in yaws) > 1e-3]
    grid = np.meshgrid(advances, laterals, yaws, indexing="ij")
    A, Lt, Y = (g.ravel() for g in grid)
    moves = (A > 0) | (Lt != 0) | (Y != yaw)
    A, Lt, Y = A[moves], Lt[moves], Y[moves]
    zero = np.zeros(len(A))
    body = np.column_stack(
        [pos[0] + A * u[0] + Lt * v[0], pos[1] + A * u[1] + Lt * v[1], zero, Y, zero, zero]
    )
    return Lattice(body, np.abs(Lt) / nominal_advance, A)
