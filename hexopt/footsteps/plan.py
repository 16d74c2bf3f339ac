"""The footstep plan: the contract between the footstep search and the trajectory optimiser.

A plan is a start state and a sequence of phases. During a phase the legs in ``swing_legs`` move
from their previous foothold to their new one while every other leg stays on its foothold; at the
end of the phase every leg is at ``phase.footholds[leg]`` and the body is at ``phase.body``.
Positions are world-frame [m]; angles [rad]; durations [s].
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import InputFileError

PLAN_FORMAT = "hexopt-footstep-plan/1"


@dataclass(frozen=True)
class BodyPose:
    """Base pose: position [m] of the base frame origin and roll, pitch, yaw [rad] (ZYX)."""

    position: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"position": list(self.position), "rpy": list(self.rpy)}

    @staticmethod
    def from_dict(data: dict[str, Any]) -> BodyPose:
        """Inverse of :meth:`to_dict`."""
        return BodyPose(tuple(map(float, data["position"])), tuple(map(float, data["rpy"])))  # type: ignore[arg-type]


@dataclass(frozen=True)
class Phase:
    """One phase of the plan.

    Attributes:
        duration: Length of the phase [s], > 0.
        swing_legs: Names of the legs in the air during the phase (empty: all feet down).
        footholds: ``[n_legs, 3]`` world position [m] of every foot at the END of the phase, in
            the plan's ``leg_names`` order (stance legs keep their previous foothold).
        foothold_costs: ``[n_legs]`` cost-map value of each of those footholds (0 good … 1 bad).
        body: Body pose at the END of the phase.
        step_height: Apex height [m] of the swing feet above the higher of lift-off and
            touch-down.

    """

    duration: float
    swing_legs: tuple[str, ...]
    footholds: NDArray[np.float64]
    foothold_costs: NDArray[np.float64]
    body: BodyPose
    step_height: float


@dataclass(frozen=True)
class FootstepPlan:
    """A footstep plan for one robot on one terrain.

    Attributes:
        robot: Robot name (shipped) or URDF path, as :func:`hexopt.robot.load_robot` takes it.
        leg_names: Leg order used by every ``[n_legs, ...]`` array.
        initial_footholds: ``[n_legs, 3]`` feet positions [m] before phase 0.
        initial_body: Body pose before phase 0.
        phases: The phases in order.
        terrain: Path of the terrain ``.npz`` the plan was made on (relative to the plan file
            when saved next to it).
        mu: Friction coefficient the plan assumes.
        meta: Free-form facts of the search (algorithm, nodes expanded, time, gait name).

    """

    robot: str
    leg_names: tuple[str, ...]
    initial_footholds: NDArray[np.float64]
    initial_body: BodyPose
    phases: tuple[Phase, ...]
    terrain: str
    mu: float
    meta: dict[str, Any]

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(sum(p.duration for p in self.phases))

    def footholds_before(self, k: int) -> NDArray[np.float64]:
        """``[n_legs, 3]`` footholds at the start of phase ``k``."""
        return self.initial_footholds if k == 0 else self.phases[k - 1].footholds

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the ``plan.json`` schema)."""
        return {
            "format": PLAN_FORMAT,
            "robot": self.robot,
            "leg_names": list(self.leg_names),
            "initial_footholds": np.asarray(self.initial_footholds).tolist(),
            "initial_body": self.initial_body.to_dict(),
            "terrain": self.terrain,
            "mu": self.mu,
            "meta": self.meta,
            "phases": [
                {
                    "duration": p.duration,
                    "swing_legs": list(p.swing_legs),
                    "footholds": np.asarray(p.footholds).tolist(),
                    "foothold_costs": np.asarray(p.foothold_costs).tolist(),
                    "body": p.body.to_dict(),
                    "step_height": p.step_height,
                }
                for p in self.phases
            ],
        }

    @staticmethod
    def from_dict(data: dict[str, Any]) -> FootstepPlan:
        """Inverse of :meth:`to_dict`."""
        return FootstepPlan(
            robot=data["robot"],
            leg_names=tuple(data["leg_names"]),
            initial_footholds=np.asarray(data["initial_footholds"], dtype=float),
            initial_body=BodyPose.from_dict(data["initial_body"]),
            terrain=data["terrain"],
            mu=float(data["mu"]),
            meta=dict(data.get("meta", {})),
            phases=tuple(
                Phase(
                    duration=float(p["duration"]),
                    swing_legs=tuple(p["swing_legs"]),
                    footholds=np.asarray(p["footholds"], dtype=float),
                    foothold_costs=np.asarray(p["foothold_costs"], dtype=float),
                    body=BodyPose.from_dict(p["body"]),
                    step_height=float(p["step_height"]),
                )
                for p in data["phases"]
            ),
        )

    def save(self, path: str | Path) -> Path:
        """Write ``plan.json`` atomically."""
        from hexopt.io.atomic import write_json_atomic

        return write_json_atomic(path, self.to_dict())

    @staticmethod
    def load(path: str | Path) -> FootstepPlan:
        """Read a plan written by :meth:`save`.

        Raises:
            InputFileError: missing file, not JSON, or not a hexopt footstep plan.

        """
        path = Path(path)
        if not path.is_file():
            raise InputFileError(path, "no such plan file")
        try:
            data = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InputFileError(path, f"not a JSON file ({exc})") from exc
        if not isinstance(data, dict) or data.get("format") != PLAN_FORMAT:
            raise InputFileError(
                path, "not a hexopt footstep plan", hint="make one with `hexopt footsteps`"
            )
        try:
            return FootstepPlan.from_dict(data)
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(path, f"malformed footstep plan: {exc!r}") from exc
