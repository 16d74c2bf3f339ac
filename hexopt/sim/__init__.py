"""Physics in the loop: MuJoCo model of a robot on a height field, replay, step simulator.

The step simulator (:mod:`.stepping`) simulates one footstep at a time in many environments.

MuJoCo picks its OpenGL backend when it is first imported: ``MUJOCO_GL`` defaults to ``egl``
here (offscreen, no display), before any module of this package imports ``mujoco``.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

# ruff: noqa: E402

from hexopt.sim.controller import ReplayGains
from hexopt.sim.metrics import FallCriteria, ReplayMetrics, WalkCriteria
from hexopt.sim.model import SimModel, build_sim_model
from hexopt.sim.options import SimOptions
from hexopt.sim.replay import ReplayResult, replay_trajectory
from hexopt.sim.stepping import (
    StepCommand,
    StepOutcome,
    SteppingEnv,
    SteppingOptions,
    StepSimulator,
)

__all__ = [
    "FallCriteria",
    "ReplayGains",
    "ReplayMetrics",
    "ReplayResult",
    "SimModel",
    "SimOptions",
    "StepCommand",
    "StepOutcome",
    "StepSimulator",
    "SteppingEnv",
    "SteppingOptions",
    "WalkCriteria",
    "build_sim_model",
    "replay_trajectory",
]
