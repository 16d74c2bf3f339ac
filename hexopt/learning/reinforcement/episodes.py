"""One episode of the RL learner: walk a random terrain choosing footsteps by the value function.

At each step the footstep search's expansion (:class:`~hexopt.footsteps.search.FootstepSearch`,
with the cost map of the current extracted model) proposes the children of the current state —
body poses × swing-leg footholds that are reachable, collision-free and statically stable;
the episode takes the child of highest value ``V`` (:mod:`.value_function`), or with
probability ``ε`` explores: a child drawn uniformly with some swing feet moved to random nearby
cells, holes and edges included (:attr:`EpisodeConfig.epsilon`). The step is simulated
(:class:`~hexopt.sim.stepping.SteppingEnv`), its reward computed (:mod:`.rewards`) and the
state recorded. The episode ends at a fall, at the goal (goal-directed variant), when the
expansion has no child (stuck), or after ``max_steps``.

Besides the states and rewards, every landed swing foot is recorded with the features of its
foothold and whether it **held** (stayed within ``hold_tolerance`` of where it was put down,
slipped less than that and touches the ground): the data that scales the learned terrain value to a
cost (:mod:`.extraction`), and its per-foothold return (:class:`~.rewards.FootCredit`: whether
its foot held, at landing and — if ``foot_gamma > 0`` — discounted while it stands there): the
targets of the ``"foot"`` credit (:mod:`.learner`).

:class:`Episode` is stepped from outside (:meth:`Episode.command`, then
:meth:`Episode.record`) so that many episodes run in lockstep with one vectorised
:meth:`~hexopt.sim.stepping.StepSimulator.step_many` call per step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import PlanningError
from hexopt.footsteps.candidates import foothold_candidates
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.search import FootstepSearch, Goal, SearchNode, SearchStats
from hexopt.learning.reinforcement.rewards import FootCredit, RewardConfig, foot_reward
from hexopt.learning.reinforcement.value_function import LinearValue, state_vector
from hexopt.sim.stepping import StepCommand, StepOutcome, SteppingEnv
from hexopt.terrain.heightmap import HeightMap

#: Planner options of the learner's expansion: every cell may be tried (cost ≤ 1) and holes
#: as deep as a leg reaches (the reach maps still apply).
LEARNER_PLANNER = PlannerOptions(max_foothold_cost=1.0, max_step_height=0.25, refine_body=False)


@dataclass(frozen=True)
class EpisodeConfig:
    """How an episode runs.

    Attributes:
        epsilon: Probability of exploring: a uniformly random child, each of whose swing feet
            is moved with probability ½ to a random candidate cell within ``explore_radius``
            (any cell: the search's own filters would never let the robot learn what a hole
            or an edge does to it).
        explore_radius: Radius [m] of the exploring foothold draw.
        max_steps: Steps before the episode stops.
        goal_x: Goal ``x`` [m] of the goal-directed variant (start at the origin, facing +x;
            beyond the farthest trench of :mod:`hexopt.terrain.families`, which ends by 1.2 m).
        goal_tolerance: Goal radius [m].
        children: Children of the expansion the value function chooses among.
        hold_tolerance: Landing error and slip [m] below which a foot held.
        placement_error: Standard deviation [m] of the horizontal error with which a swing
            foot is put down (each axis): the controller aims at the foothold plus this
            error, as a real robot would (the oracle's placement margin is 1 cm too).

    """

    epsilon: float = 0.3
    explore_radius: float = 0.08
    max_steps: int = 30
    goal_x: float = 1.4
    goal_tolerance: float = 0.08
    children: int = 64
    hold_tolerance: float = 0.02
    placement_error: float = 0.01


@dataclass
class EpisodeRecord:
    """What an episode saw: per step its state vector, reward and outcome; the feet it landed.

    Attributes:
        states: ``[T, n + 2]`` state vectors of the states reached.
        rewards: ``[T]`` rewards of the steps into them.
        foot_features: ``[F, n]`` features of the footholds landed on.
        foot_held: ``[F]`` whether each held.
        foot_credit: Per-foothold returns ``[F]`` (:class:`~.rewards.FootCredit`).
        success: Reached the goal (goal-directed) or survived ``max_steps`` (wander).
        fell: Whether it ended in a fall.
        end: ``"goal"``, ``"fall"``, ``"stuck"`` or ``"steps"``.
        progress: Distance walked towards the goal [m].

    """

    states: list[NDArray[np.float64]] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    foot_features: list[NDArray[np.float64]] = field(default_factory=list)
    foot_held: list[bool] = field(default_factory=list)
    foot_credit: FootCredit = field(default_factory=lambda: FootCredit(0.5))
    success: bool = False
    fell: bool = False
    end: str = ""
    progress: float = 0.0


class Episode:
    """An episode on one terrain (module doc).

    Args:
        terrain: The height map.
        features: ``[ny, nx, n]`` template features of every cell (NaN where undefined).
        cost: ``[ny, nx]`` cost map of the current extracted model (for the expansion).
        value: The current value function.
        env: The simulated robot on this terrain.
        geom: The robot's search geometry.
        gait: The contact schedule.
        rewards: Reward terms (and the variant).
        config: Episode settings.
        rng: This episode's random generator.

    """

    def __init__(
        self,
        terrain: HeightMap,
        features: NDArray,
        cost: NDArray[np.float64],
        value: LinearValue,
        env: SteppingEnv,
        geom: Any,
        gait: Any,
        rewards: RewardConfig,
        config: EpisodeConfig,
        rng: np.random.Generator,
    ) -> None:
        self.terrain, self.features, self.value, self.env = terrain, features, value, env
        self.gait, self.rewards, self.cfg, self.rng = gait, rewards, config, rng
        valid = np.isfinite(features).all(axis=2)
        cands = foothold_candidates(
            terrain, np.where(valid, cost, 1.0), valid, max_cost=1.0,
            nms_radius=LEARNER_PLANNER.nms_radius, map_margin=LEARNER_PLANNER.map_margin,
        )  # fmt: skip
        self.search = FootstepSearch(
            terrain, np.where(valid, cost, 1.0), valid, cands, geom, gait, LEARNER_PLANNER
        )
        self.use_goal = rewards.variant == "goal"
        x_end = terrain.extent[1] - 0.35
        self.goal = Goal(config.goal_x if self.use_goal else x_end, 0.0, config.goal_tolerance)
        self.record_ = EpisodeRecord(foot_credit=FootCredit(rewards.foot_gamma))
        self.done = False
        try:
            self.node: SearchNode = self.search.start_node(0.0, 0.0, 0.0, self.goal)
        except PlanningError:
            self._finish("stuck", fell=False, success=False)
            return
        self.start_dist = self.node.dist
        self.explorable = self._explorable()
        env.reset(self.node.body, self.node.feet)
        self._pending: SearchNode | None = None

    def _foot_features(self, feet: NDArray[np.float64]) -> NDArray[np.float64]:
        iy, ix = self.terrain.cell_of(feet[:, 0], feet[:, 1])
        return np.nan_to_num(np.asarray(self.features[iy, ix], dtype=np.float64))

    def _state(self, node: SearchNode) -> NDArray[np.float64]:
        return state_vector(-node.dist, self._foot_features(node.feet), self.use_goal)

    def _finish(self, end: str, *, fell: bool, success: bool) -> None:
        self.done = True
        rec = self.record_
        rec.end, rec.fell, rec.success = end, fell, success

    def _explorable(self) -> NDArray[np.float64]:
        """``[M, 3]`` every valid cell at least the search's map margin from the edge."""
        valid = np.isfinite(self.features).all(axis=2)
        border = max(1, int(np.ceil(LEARNER_PLANNER.map_margin / self.terrain.resolution)))
        inner = np.zeros_like(valid)
        inner[border:-border, border:-border] = True
        iy, ix = np.nonzero(valid & inner)
        x, y = self.terrain.position_of(iy, ix)
        return np.stack([x, y, self.terrain.heights[iy, ix]], axis=1)

    def _explore(self, child: SearchNode, swing: NDArray[np.bool_]) -> SearchNode:
        """``child`` with swing feet moved to random nearby cells (exploration).

        Each swing foot moves with probability ½ to a cell drawn uniformly among the valid
        cells within ``explore_radius`` of its foothold — any cell, holes and edges included.
        (Not only among the search's candidates: those are at most one cell per 3 cm block,
        the cheapest of the current cost, and a candidate is suppressed next to a cheaper one,
        so a 3.5 cm gap between stones next to a cheap stone top rarely has one. Measured on
        12 training stones episodes at ε = 0.6, from a zero value: 11 of 372 landed feet on
        hole cells drawing among candidates, 13 of 450 among all cells — the same share while
        the cost is still nearly uniform; the change matters once it has learned.)
        """
        points = self.explorable
        feet = child.feet.copy()
        for leg in np.flatnonzero(swing):
            if self.rng.random() >= 0.5:
                continue
            near = np.flatnonzero(
                np.hypot(*(points[:, :2] - feet[leg, :2]).T) <= self.cfg.explore_radius
            )
            if len(near):
                feet[leg] = points[near[int(self.rng.integers(len(near)))]]
        return SearchNode(child.phase, feet, child.feet_cost, child.body, child.g, child.f,
                          child.margin, child.dist, child.parent)  # fmt: skip

    def command(self) -> StepCommand | None:
        """The next step (None if the episode is over or the expansion has no child)."""
        if self.done:
            return None
        cfg = self.cfg
        phase = self.node.phase
        children = self.search.expand([self.node], self.goal, SearchStats(), self.cfg.children)
        if not children:
            self._finish("stuck", fell=False, success=False)
            return None
        swing = self.gait.swing_mask(phase)
        if self.rng.random() < cfg.epsilon:
            child = self._explore(children[int(self.rng.integers(len(children)))], swing)
        else:
            values = self.value.value(np.stack([self._state(c) for c in children]))
            child = children[int(np.argmax(values))]
        self._pending = child
        aim = child.feet.copy()
        aim[swing, :2] += self.rng.normal(0.0, cfg.placement_error, (int(swing.sum()), 2))
        return StepCommand(
            swing=swing,
            feet_after=aim,
            body_before=self.node.body,
            body_after=child.body,
            duration=float(self.gait.phase_durations[phase % self.gait.n_phases]),
            step_height=float(self.gait.step_height),
        )

    def record(self, outcome: StepOutcome) -> None:
        """Take the simulated outcome of the step :meth:`command` returned."""
        child, rec, cfg = self._pending, self.record_, self.cfg
        assert child is not None and not self.done
        swing = self.gait.swing_mask(self.node.phase)
        at_goal = child.dist <= self.goal.tolerance  # wander: the far end of the map
        rec.states.append(self._state(child))
        rec.rewards.append(self.rewards.reward(outcome.stability, outcome.fell, at_goal))
        held = (outcome.foot_landing_error < cfg.hold_tolerance) & outcome.foot_contact
        held &= outcome.foot_slip < cfg.hold_tolerance
        rec.foot_features.extend(self._foot_features(child.feet[swing]))
        rec.foot_held.extend(bool(h) for h in held[swing])
        rec.foot_credit.step(swing, foot_reward(
            outcome.foot_slip, outcome.foot_landing_error, outcome.foot_contact,
            cfg.hold_tolerance,
        ))  # fmt: skip
        self.node, self._pending = child, None
        rec.progress = float(self.start_dist - child.dist)
        if outcome.fell:
            self._finish("fall", fell=True, success=False)
        elif at_goal:
            self._finish("goal", fell=False, success=True)
        elif len(rec.rewards) >= cfg.max_steps:
            self._finish("steps", fell=False, success=not self.use_goal)
