"""The RL learner: episodes on random terrains → value function → terrain cost (a model file).

:func:`learn` runs ``episodes`` episodes (:mod:`.episodes`) in batches of ``parallel``
environments stepped together (:class:`~hexopt.sim.stepping.StepSimulator`). Episode ``i``
draws its family and terrain seed from ``numpy.random.default_rng([seed, i])``, so a run is
reproducible and does not depend on how it was split by interruptions. Every episode of a batch
uses the value function as it stood before the batch; at the batch's end each episode's
returns (:mod:`.returns`: goal-directed sums, or discounted wander sums) update the value by
gradient descent (:meth:`~.value_function.LinearValue.fitted`), in episode order, and the
terrain value is re-scaled to a cost (:mod:`.extraction`) for the next batch's search.

After each batch the state is written to ``DIR/checkpoint.npz`` (:mod:`.checkpoint`); a run
started again with the same ``--out`` and settings continues from it. At the end:
``DIR/model.json`` (the extracted cost, an L1-LR model file, scaled by
:func:`final_calibration`), ``DIR/curve.csv`` and ``DIR/curve.png``.
"""

from __future__ import annotations

import functools
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.special import expit

from hexopt.errors import ConfigError
from hexopt.io.atomic import ensure_output_dir
from hexopt.learning.model import FeatureSpec
from hexopt.learning.model_io import save_model
from hexopt.learning.reinforcement.accuracy import judged_cells
from hexopt.learning.reinforcement.cell_features import cell_features, feature_count
from hexopt.learning.reinforcement.checkpoint import (
    CHECKPOINT,
    LearnerState,
    load_checkpoint,
    save_checkpoint,
)
from hexopt.learning.reinforcement.curve import plot_curve, success_rates, write_curve_csv
from hexopt.learning.reinforcement.episodes import Episode, EpisodeConfig, EpisodeRecord
from hexopt.learning.reinforcement.extraction import calibrate, calibrate_truth, extract_model
from hexopt.learning.reinforcement.returns import discounted_returns, goal_returns
from hexopt.learning.reinforcement.rewards import RewardConfig
from hexopt.learning.reinforcement.terrain_sets import check_families, training_terrain
from hexopt.learning.reinforcement.value_function import LinearValue
from hexopt.terrain.families import FamilyTerrain

CALIBRATIONS = ("truth", "held")
CREDITS = ("foot", "state")
#: Features of the value: the default L1-LR model's robust template features (the seed's 115
#: templates over a 31 × 31 cm patch sampled every 3 cells, heights relative to the centre
#: clipped at ±3 cm, h = 50 m⁻²). A floor wider than the patch looks like flat ground to any
#: patch feature; the seed's 11 × 11 cm patch is narrower than a trench or a gap where stones
#: are missing. Measured (a linear logistic fit on the exact truth of 4 + 4 tuning maps of
#: stones ≥ 9 cm and trenches ≤ 12 cm, other parameters over the families' whole ranges, AUC
#: on the other half): 11 × 11 templates at h = 1 m⁻² 0.896, these features 0.995 — the upper
#: bound of what a cost linear in them can rank.
DEFAULT_BANK, DEFAULT_H = "115", 50.0


def value_features(resolution: float) -> FeatureSpec:
    """The feature spec of the value function (and of the extracted model) at ``resolution``."""
    return FeatureSpec.robust(DEFAULT_BANK, DEFAULT_H, resolution)


@dataclass(frozen=True)
class LearnerConfig:
    """Settings of an RL run.

    Attributes:
        variant: ``"wander"`` (default) or ``"goal"`` (:mod:`.rewards`, :mod:`.returns`).
            With ``credit="state"`` (seed 0, 12 held-out maps, tutorial 8) wander's terrain
            value ranked stone holes below stone tops with AUC 0.87 after 20 episodes and 0.94
            after 40; goal-directed's ranked holes at or above safe cells (extracted cost 0.5
            everywhere): its undiscounted returns credit rough-ground states for the goal bonus
            that follows them. With ``credit="foot"`` (default) the terrain weights learn from
            the feet alone and both variants rank well (tuning stones AUC: wander 40 episodes
            0.992, goal 20 episodes 0.996).
        episodes: Episodes in all.
        families: Terrain families drawn from (:mod:`hexopt.terrain.families`, training seeds:
            :mod:`.terrain_sets`).
        seed: Seed of the whole run.
        parallel: Environments simulated together (one batch).
        learning_rate: Normalised gradient step ``α`` in (0, 2).
        epochs: Gradient steps per episode (each regression of :func:`update`). 1000: measured
            offline on the footholds of a 20-episode foot-credit run (seed 0) and 6 tuning
            stones maps, the AUC of ``θ`` fitted from zero with 10 / 100 / 1000 / 5000 steps was
            0.868 / 0.978 / 0.995 / 0.998 — normalised gradient descent on correlated template
            features converges slowly, and 10 steps an episode left the ranking unfinished.
        robot: Robot name or description path.
        resolution: Terrain resolution [m/cell].
        rewards: Reward terms (its ``variant`` is overridden by ``variant``).
        episode: Episode settings.
        calibration: Data the written model's 0.5 line is fitted to (:mod:`.extraction`):
            ``"truth"`` (default): the exact safe and hole cells of the training episodes' own
            maps; ``"held"``: which simulated feet held (what the learning loop's search uses
            either way).
        truth_cells: Safe and hole cells (each) sampled per training map for ``"truth"``.
        credit: What the terrain weights ``θ`` learn from (:func:`update`): ``"foot"``
            (default) — every landed foot's own discounted return (:class:`~.rewards.FootCredit`),
            all footholds of the run so far; ``"state"`` — the states' returns, as the issue
            first describes it (a state's return is shared by its six feet).

    """

    variant: str = "wander"
    episodes: int = 20
    families: tuple[str, ...] = ("stones", "trench", "rubble")
    seed: int = 0
    parallel: int = 2
    learning_rate: float = 0.3
    epochs: int = 1000
    robot: str = "snake_monster"
    resolution: float = 0.01
    rewards: RewardConfig = field(default_factory=RewardConfig)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    calibration: str = "truth"
    truth_cells: int = 300
    credit: str = "foot"

    def __post_init__(self) -> None:
        object.__setattr__(self, "families", check_families(tuple(self.families)))
        if self.credit not in CREDITS:
            raise ConfigError("credit", self.credit, f"must be one of {', '.join(CREDITS)}")
        if self.calibration not in CALIBRATIONS:
            raise ConfigError(
                "calibration", self.calibration, f"must be one of {', '.join(CALIBRATIONS)}"
            )
        object.__setattr__(self, "rewards", RewardConfig(**{**asdict(self.rewards),
                                                            "variant": self.variant}))  # fmt: skip
        for name in ("episodes", "parallel", "epochs", "truth_cells"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(name, value, "must be a positive integer")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError("seed", self.seed, "must be an integer >= 0")
        if not 0 < self.learning_rate < 2:
            raise ConfigError("learning_rate", self.learning_rate, "must lie in (0, 2)")

    def key(self) -> dict[str, Any]:
        """What a checkpoint must match to be continued.

        Everything but ``episodes`` and ``calibration`` (which only changes how the written
        model is scaled: a finished run can be written again with the other one).
        """
        data = asdict(self)
        data.pop("episodes")
        data.pop("calibration")
        return json.loads(json.dumps(data))


def _returns(config: LearnerConfig, rewards: list[float]) -> NDArray[np.float64]:
    if config.variant == "goal":
        return goal_returns(rewards)
    return discounted_returns(rewards, config.rewards.gamma)


def update(state: LearnerState, config: LearnerConfig, record: EpisodeRecord) -> None:
    """Learn from one finished episode: value by its returns, then the cost calibration.

    ``credit="state"``: all of ``w`` by gradient descent on the episode's state returns.
    ``credit="foot"``: ``θ`` by ``epochs`` gradient steps from zero on the per-foothold returns
    of every foot landed so far (:meth:`~.value_function.LinearValue.terrain_fitted`; the
    number of steps from zero is the fit's regularisation: measured offline on the footholds
    of a 40-episode run, continuing from the previous episode's θ — 40 000 steps in all —
    gave tuning-stones AUC 0.909, 1000 steps from zero 0.983), then ``w_goal`` (goal
    variant) and ``b`` on the episode's state returns with ``θ`` fixed.
    """
    state.foot_features.extend(record.foot_features)
    state.foot_held.extend(record.foot_held)
    state.foot_returns.extend(record.foot_credit.returns)
    rate, epochs = config.learning_rate, config.epochs
    if config.credit == "foot" and state.foot_features:
        unfitted = np.r_[state.value.w_goal, np.zeros(state.value.n_features), state.value.bias]
        state.value = LinearValue(unfitted).terrain_fitted(
            np.stack(state.foot_features), state.foot_returns, rate, epochs
        )
    if record.states:
        returns = _returns(config, record.rewards)
        free = None
        if config.credit == "foot":
            free = np.zeros(state.value.weights.size, bool)
            free[[0, -1]] = [config.variant == "goal", True]
        state.value = state.value.fitted(np.stack(record.states), returns, rate, epochs, free)
    if state.foot_features:
        u = state.value.terrain_value(np.stack(state.foot_features))
        state.scale, state.offset = calibrate(u, state.foot_held)


def final_calibration(config: LearnerConfig, state: LearnerState) -> tuple[float, float]:
    """``(scale, offset)`` of the written model: fitted to ``config.calibration``'s data.

    ``"truth"`` is :func:`~.extraction.calibrate_truth` on the terrain values of the training
    maps' sampled safe and hole cells; without both kinds (no training family with holes) it
    falls back to the held-feet fit of the learning loop.
    """
    safe = np.asarray(state.truth_safe, dtype=bool)
    if config.calibration == "truth" and safe.any() and not safe.all():
        return calibrate_truth(state.value.terrain_value(np.stack(state.truth_features)), safe)
    return state.scale, state.offset


class _World:
    """The robot, its search geometry and gait, and the simulator, shared by all episodes."""

    def __init__(self, config: LearnerConfig) -> None:
        from hexopt.footsteps.walker import LegGeometry
        from hexopt.gait.options import GaitOptions
        from hexopt.gait.schedule import make_gait
        from hexopt.robot import load_robot
        from hexopt.sim.stepping import SteppingOptions, StepSimulator

        self.robot = load_robot(config.robot)
        self.geom = LegGeometry.from_robot(self.robot)
        self.gait = make_gait(GaitOptions(), self.robot.leg_names, self.robot.hip_positions)
        self.sim = StepSimulator(SteppingOptions(workers=config.parallel))
        self.spec = value_features(config.resolution)
        self.scaling = feature_scaling(self.spec, config.families, config.resolution)


@functools.lru_cache(maxsize=8)
def feature_scaling(
    spec: FeatureSpec, families: tuple[str, ...], resolution: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mean and standard deviation ``([n], [n])`` of the features on reference terrains.

    One map of each training family (seed 0). The value function sees standardised features
    ``(φ − mean) / std``: the raw template features are strongly correlated and far from
    zero-mean, which makes plain gradient descent crawl; standardising keeps the value linear
    in the features (the extracted model folds the scaling into its weights). Cached per
    process (the arrays are read-only).
    """
    blocks = []
    for family in families:
        features = cell_features(training_terrain(family, 0, resolution).heightmap, spec)
        blocks.append(features[np.isfinite(features).all(axis=2)].astype(np.float64))
    stacked = np.concatenate(blocks)
    mean, std = stacked.mean(axis=0), np.maximum(stacked.std(axis=0), 1e-6)
    mean.setflags(write=False)
    std.setflags(write=False)
    return mean, std


def truth_sample(
    ft: FamilyTerrain, features: NDArray, n: int, rng: np.random.Generator
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Features of up to ``n`` safe and ``n`` hole cells of a training map, and which are safe.

    The cells are those the accuracy measure judges (:func:`~.accuracy.judged_cells`); the
    features ``[m, n_features]`` are the value's (standardised) ones.
    """
    valid = np.isfinite(features).all(axis=2)
    picks, safe = [], []
    for mask, is_safe in zip(judged_cells(ft, valid), (True, False)):
        cells = np.argwhere(mask)
        cells = cells[rng.permutation(len(cells))[:n]]
        picks.append(np.asarray(features[cells[:, 0], cells[:, 1]], dtype=np.float64))
        safe += [is_safe] * len(cells)
    return np.concatenate(picks), np.asarray(safe, dtype=bool)


def _episode(
    world: _World, config: LearnerConfig, state: LearnerState, index: int
) -> tuple[Episode, dict[str, Any], tuple[NDArray[np.float64], NDArray[np.bool_]]]:
    rng = np.random.default_rng([config.seed, index])
    family = config.families[int(rng.integers(len(config.families)))]
    terrain_seed = int(rng.integers(2**31))
    ft = training_terrain(family, terrain_seed, config.resolution)
    terrain = ft.heightmap
    mean, std = world.scaling
    features = (cell_features(terrain, world.spec) - mean) / std
    truth = truth_sample(
        ft, features, config.truth_cells, np.random.default_rng([config.seed, index, 1])
    )
    u = np.nan_to_num(features) @ state.value.theta
    cost = expit(-(state.scale * u + state.offset))
    env = world.sim.make_env(world.robot, terrain)
    episode = Episode(
        terrain, features, cost, state.value, env, world.geom, world.gait,
        config.rewards, config.episode, rng,
    )  # fmt: skip
    return episode, {"family": family, "terrain_seed": terrain_seed}, truth


def _row(index: int, info: dict[str, Any], record: EpisodeRecord, config: LearnerConfig) -> dict:
    returns = _returns(config, record.rewards) if record.rewards else np.zeros(1)
    held = np.asarray(record.foot_held, dtype=float)
    return {
        "episode": index,
        **info,
        "steps": len(record.rewards),
        "return": float(returns[0]),
        "success": bool(record.success),
        "fell": bool(record.fell),
        "end": record.end,
        "progress_m": round(record.progress, 4),
        "feet_held_fraction": float(held.mean()) if held.size else float("nan"),
    }


def run_batch(world: _World, config: LearnerConfig, state: LearnerState, indices: range) -> None:
    """Run the episodes ``indices`` in lockstep and learn from them, in order."""
    made = [_episode(world, config, state, i) for i in indices]
    episodes = [e for e, _, _ in made]
    while True:
        active = [(e, c) for e in episodes if (c := e.command()) is not None]
        if not active:
            break
        outcomes = world.sim.step_many([e.env for e, _ in active], [c for _, c in active])
        for (episode, _), outcome in zip(active, outcomes):
            episode.record(outcome)
    for index, (episode, info, (truth_features, truth_safe)) in zip(indices, made):
        update(state, config, episode.record_)
        state.truth_features.extend(truth_features)
        state.truth_safe.extend(bool(t) for t in truth_safe)
        state.rows.append(_row(index, info, episode.record_, config))
    rates = success_rates([r["success"] for r in state.rows])
    for row, rate in zip(state.rows, rates):
        row["success_rate"] = rate


def learn(
    config: LearnerConfig,
    out: str | Path,
    *,
    progress: bool = True,
    on_batch: Callable[[LearnerState], None] | None = None,
) -> tuple[LearnerState, Path]:
    """Run (or continue) an RL run into folder ``out``; return its state and the model path.

    Raises:
        InputFileError: ``out`` holds a checkpoint of a run with other settings.
        OutputError: ``out`` cannot be written.

    """
    from hexopt.progress import progress_bar

    folder = ensure_output_dir(out)
    checkpoint = folder / CHECKPOINT
    world = _World(config)
    state = load_checkpoint(checkpoint, config.key(), config.episodes) or LearnerState(
        LinearValue.zeros(feature_count(world.spec))
    )
    bar = progress_bar(
        total=config.episodes, initial=state.done, desc=f"learn rl ({config.variant})",
        unit="episode", disable=not progress,
    )  # fmt: skip
    try:
        while state.done < config.episodes:
            t0 = time.perf_counter()
            start = state.done
            indices = range(start, min(config.episodes, start + config.parallel))
            run_batch(world, config, state, indices)
            state.wall_time += time.perf_counter() - t0
            save_checkpoint(checkpoint, config.key(), state)
            bar.update(len(indices))
            bar.set_postfix_str(f"success {state.rows[-1]['success_rate']:.0%}")
            if on_batch is not None:
                on_batch(state)
    finally:
        bar.close()
        world.sim.close()
    return state, write_outputs(folder, config, state, world.spec, world.scaling)


def command_line(config: LearnerConfig) -> str:
    """The ``hexopt learn rl`` options that reproduce a run of ``config`` (its provenance).

    Settings the command line does not offer are only named when they differ from the
    defaults (``LearnerConfig`` fields, as ``name=value``).
    """
    line = (
        f"hexopt learn rl --variant {config.variant} --episodes {config.episodes} "
        f"--terrains {','.join(config.families)} --seed {config.seed} "
        f"--parallel {config.parallel} --robot {config.robot} "
        f"--calibration {config.calibration} --credit {config.credit}"
    )
    default = LearnerConfig(variant=config.variant)
    others = [
        f"{name}={getattr(config, name)!r}"
        for name in ("learning_rate", "epochs", "resolution", "rewards", "episode", "truth_cells")
        if getattr(config, name) != getattr(default, name)
    ]
    return line + (f" (API settings: {', '.join(others)})" if others else "")


def write_outputs(
    folder: Path,
    config: LearnerConfig,
    state: LearnerState,
    spec: FeatureSpec,
    scaling: tuple[NDArray[np.float64], NDArray[np.float64]],
) -> Path:
    """Write ``model.json``, ``curve.csv`` and ``curve.png`` of a finished run."""
    held = np.asarray(state.foot_held, dtype=float)
    scale, offset = final_calibration(config, state)
    info = {
        "trained_by": "hexopt learn rl",
        "command": command_line(config),
        "variant": config.variant,
        "credit": config.credit,
        "epochs": config.epochs,
        "episodes": state.done,
        "families": list(config.families),
        "seed": config.seed,
        "robot": config.robot,
        "w_goal": state.value.w_goal,
        "value_bias": state.value.bias,
        "calibration": {
            "data": config.calibration,
            "scale": scale,
            "offset": offset,
            "held_scale": state.scale,
            "held_offset": state.offset,
            "truth_cells": len(state.truth_safe),
        },
        "feet_landed": int(held.size),
        "feet_held_fraction": float(held.mean()) if held.size else None,
        "success_rate_last_10": state.rows[-1]["success_rate"] if state.rows else None,
        "wall_time_s": round(state.wall_time, 1),
    }
    model = extract_model(state.value, spec, scaling, scale, offset, f"rl-{config.variant}", info)
    path = save_model(model, folder / "model.json")
    write_curve_csv(state.rows, folder / "curve.csv")
    title = f"hexopt learn rl --variant {config.variant}: {state.done} episodes"
    plot_curve(state.rows, folder / "curve.png", title)
    return path
