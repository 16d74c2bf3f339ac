"""What an RL run has learned so far, and its checkpoint file (``DIR/checkpoint.npz``).

The checkpoint holds the value's weights, the held-feet calibration of the learning loop, the
landed feet's features, whether they held and their per-foot returns, the truth cells sampled
from the training maps, the curve rows and the learning time, with the run's settings
(:meth:`.LearnerConfig.key`):
a run started again with the same settings continues from it; other settings are refused.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import InputFileError
from hexopt.io.atomic import write_npz_atomic
from hexopt.learning.reinforcement.value_function import LinearValue

CHECKPOINT = "checkpoint.npz"


@dataclass
class LearnerState:
    """Everything a run has learned so far (what the checkpoint holds)."""

    value: LinearValue
    scale: float = 0.0
    offset: float = 0.0
    foot_features: list[NDArray[np.float64]] = field(default_factory=list)
    foot_held: list[bool] = field(default_factory=list)
    foot_returns: list[float] = field(default_factory=list)
    truth_features: list[NDArray[np.float64]] = field(default_factory=list)
    truth_safe: list[bool] = field(default_factory=list)
    rows: list[dict[str, Any]] = field(default_factory=list)
    wall_time: float = 0.0

    @property
    def done(self) -> int:
        """Episodes done."""
        return len(self.rows)


def save_checkpoint(path: Path, key: dict[str, Any], state: LearnerState) -> None:
    """Write ``state`` and the run's settings ``key`` to ``path`` atomically."""
    n = state.value.n_features
    feats = np.stack(state.foot_features) if state.foot_features else np.zeros((0, n))
    write_npz_atomic(
        path,
        weights=state.value.weights,
        calibration=np.array([state.scale, state.offset]),
        foot_features=feats,
        foot_held=np.asarray(state.foot_held, dtype=bool),
        foot_returns=np.asarray(state.foot_returns, dtype=np.float64),
        truth_features=np.stack(state.truth_features) if state.truth_features else np.zeros((0, n)),
        truth_safe=np.asarray(state.truth_safe, dtype=bool),
        meta=np.array(
            json.dumps({"config": key, "rows": state.rows, "wall_time": state.wall_time})
        ),  # fmt: skip
    )


def load_checkpoint(path: Path, key: dict[str, Any], episodes: int) -> LearnerState | None:
    """The state in ``path`` (None if there is none) of a run of settings ``key``.

    Raises:
        InputFileError: not a checkpoint, written with other settings, or already holding
            more than ``episodes`` episodes.

    """
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            state = LearnerState(
                LinearValue(data["weights"]),
                float(data["calibration"][0]),
                float(data["calibration"][1]),
                list(data["foot_features"]),
                [bool(h) for h in data["foot_held"]],
                [float(g) for g in data["foot_returns"]],
                list(data["truth_features"]),
                [bool(h) for h in data["truth_safe"]],
                list(meta["rows"]),
                float(meta["wall_time"]),
            )
    except (KeyError, ValueError, OSError) as exc:
        raise InputFileError(path, f"not a hexopt RL checkpoint: {exc}") from exc
    if meta["config"] != key:
        raise InputFileError(
            path,
            "the checkpoint was written by a run with other settings",
            hint="use the same settings to continue it, or another --out",
        )
    if state.done > episodes:
        raise InputFileError(path, f"the checkpoint already has {state.done} episodes")
    return state
