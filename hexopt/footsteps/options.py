"""Planner options: the ``[planner]`` table of a problem file, validated at construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError
from hexopt.gait.options import options_from_table


@dataclass(frozen=True)
class PlannerOptions:
    """Options of the footstep search (beam search over body-pose lattice × footholds).

    Attributes:
        beam_width: Nodes kept per search layer (one layer per gait phase); 1 is greedy.
        max_phases: Give up after this many phases [-].
        stall_phases: A branch whose best distance to the goal has not shrunk by 1 cm for
            this many phases is a dead end (the search backtracks).
        max_expansions: Give up after expanding this many nodes in all.
        max_backtracks: Give up after backing up from this many dead ends.
        reserve: Children kept per layer for backtracking, in units of ``beam_width``.
        stride: Nominal horizontal foot displacement of one step [m], the longest step
            taken where footholds allow; ``None`` takes the robot's default
            (:meth:`LegGeometry.default_stride`). The body advances up to
            ``stride / n_phases`` per phase at this stride.
        max_stride: Cap [m] on the longest step the search stretches to where no foothold
            lies within ``stride`` (gaps, missing stones); ``None``: each leg's own reach
            (80 % of its reachable length along x, see :mod:`hexopt.footsteps.step_length`).
        stretch_levels: Step-length levels tried between ``stride`` and the longest step,
            one after the other, only when the shorter ones leave no way forward (0: never
            stretch).
        advance_fractions: Body advances per phase tried, as fractions of the largest one.
        lateral_offsets: Sideways body offsets per phase tried, as fractions of the largest
            advance.
        max_turn: Largest yaw change per phase [rad].
        candidates_per_leg: Footholds kept per swing leg and body pose before combining: the
            best ``candidates_per_leg - 1`` by score and the one furthest ahead.
        nms_radius: Non-maximum-suppression radius of foothold candidates [m].
        max_foothold_cost: Cells costlier than this are never stepped on (cost map in [0, 1]).
        edge_margin: Extra distance [m] candidates keep from the invalid border of the cost map.
        map_margin: Distance [m] candidates always keep from the map edge (≥ half a patch).
        stability_margin: Least distance [m] of the centre of mass inside every support polygon.
        min_foot_distance: Least horizontal distance [m] between any two feet.
        max_step_height: Largest height change [m] of one foot in one step.
        swing_clearance: Least height [m] of a swing foot's arc (apex ``gait.step_height``
            above the higher foothold) above the terrain at mid-swing, scaled by the arc's
            parabola towards lift-off and touch-down.
        body_height: Body height above the mean foothold height [m]; ``None`` takes the
            robot's standing height.
        w_foothold: Weight of the cost-map value of each new foothold.
        w_stability: Weight of ``max(0, 2·stability_margin - margin) / stability_margin``.
        w_nominal: Weight of the squared distance of a new foothold from the leg's nominal
            foothold, per (stride/2)².
        w_phase: Cost of one phase (effort: fewer, longer steps are cheaper).
        w_stretch: Weight of each step's length beyond ``stride``, per ``stride``, and of each
            body advance beyond the nominal one, per nominal advance (keep it above
            ``w_phase`` so nominal steps stay preferred wherever they work).
        w_turn: Weight of a yaw change [1/rad].
        w_lateral: Weight of a sideways body step, per largest advance.
        w_heading: Weight of facing away from the goal [1/rad] (the body turns to walk
            forwards; near the goal, of differing from the goal's yaw if it has one).
        refine_body: Refine every body pose with the OSQP body QP after the search.
        reach_resolution: Cell size of the reachable-region grids [m].

    """

    beam_width: int = 4
    max_phases: int = 400
    stall_phases: int = 8
    max_expansions: int = 2000
    max_backtracks: int = 16
    reserve: int = 2
    stride: float | None = None
    max_stride: float | None = None
    stretch_levels: int = 3
    advance_fractions: tuple[float, ...] = (1.0, 0.6, 0.3)
    lateral_offsets: tuple[float, ...] = (0.0, -0.5, 0.5)
    max_turn: float = 0.15
    candidates_per_leg: int = 4
    nms_radius: float = 0.03
    max_foothold_cost: float = 0.6
    edge_margin: float = 0.0
    map_margin: float = 0.06
    stability_margin: float = 0.02
    min_foot_distance: float = 0.08
    max_step_height: float = 0.12
    swing_clearance: float = 0.01
    body_height: float | None = None
    w_foothold: float = 4.0
    w_stability: float = 1.0
    w_nominal: float = 0.5
    w_phase: float = 1.0
    w_stretch: float = 2.0
    w_turn: float = 1.0
    w_lateral: float = 0.5
    w_heading: float = 2.0
    refine_body: bool = True
    reach_resolution: float = 0.01

    def __post_init__(self) -> None:
        ints = ("beam_width", "max_phases", "stall_phases", "candidates_per_leg")
        for name in (*ints, "max_expansions", "max_backtracks"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"planner.{name}", value, "must be a positive integer")
        positive = ["nms_radius", "stability_margin", "reach_resolution", "max_step_height"]
        nonneg = ["max_turn", "edge_margin", "min_foot_distance", "w_foothold", "w_stability"]
        nonneg += ["swing_clearance", "map_margin"]
        nonneg += ["w_nominal", "w_phase", "w_turn", "w_lateral", "w_heading", "w_stretch"]
        optional = ("stride", "max_stride", "body_height")
        for name in positive + nonneg + list(optional):
            value = getattr(self, name)
            if value is None and name in optional:
                continue
            if not _number(value):
                raise ConfigError(f"planner.{name}", value, "must be a finite number")
            if name in nonneg and value < 0 or name not in nonneg and value <= 0:
                raise ConfigError(
                    f"planner.{name}", value, "must be " + (">= 0" if name in nonneg else "> 0")
                )
        if not (_number(self.max_foothold_cost) and 0.0 <= self.max_foothold_cost <= 1.0):
            raise ConfigError(
                "planner.max_foothold_cost", self.max_foothold_cost, "must be in [0, 1]"
            )
        for name in ("advance_fractions", "lateral_offsets"):
            value = getattr(self, name)
            if not isinstance(value, tuple) or not value or not all(map(_number, value)):
                raise ConfigError(f"planner.{name}", value, "must be a non-empty list of numbers")
        if not all(0.0 <= a <= 1.0 for a in self.advance_fractions):
            raise ConfigError(
                "planner.advance_fractions", self.advance_fractions, "must lie in [0, 1]"
            )
        for name in ("reserve", "stretch_levels"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ConfigError(f"planner.{name}", value, "must be an integer >= 0")
        if not isinstance(self.refine_body, bool):
            raise ConfigError("planner.refine_body", self.refine_body, "must be true or false")

    @staticmethod
    def from_dict(table: dict[str, Any], source: str | Path = "<planner>") -> PlannerOptions:
        """Options from a problem file's ``[planner]`` table.

        Raises:
            ProblemFileError: unknown key, wrong type or value out of range.

        """
        return options_from_table(PlannerOptions, table, source, "planner")

    def to_dict(self) -> dict[str, Any]:
        """JSON/TOML-ready form (``None`` fields left out)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items() if v is not None}


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
