"""Gait options: the ``[gait]`` table of a problem file, validated at construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError, ProblemFileError

GAIT_TYPES = ("tripod", "ripple", "wave", "sequence")


@dataclass(frozen=True)
class GaitOptions:
    """How the legs take turns.

    Attributes:
        type: ``"tripod"`` (duty factor 0.5), ``"ripple"`` (≈ 0.67), ``"wave"`` (≈ 0.83) or
            ``"sequence"`` (the swing groups given in ``sequence``).
        cycle_time: Duration of one gait cycle [s]: every leg swings once per cycle.
        step_height: Apex height [m] of a swing foot above the higher of lift-off and
            touch-down.
        sequence: For ``type = "sequence"``: the legs that swing together, phase by phase,
            by leg name (e.g. ``[["lf", "rr"], ["rf", "lr"]]``); an empty group is a phase
            with every foot down.
        min_stance_legs: Fewest feet that must stay down in any phase; ``None`` means 3 for
            robots with six or more legs and half the legs otherwise.

    """

    type: str = "tripod"
    cycle_time: float = 1.2
    step_height: float = 0.05
    sequence: tuple[tuple[str, ...], ...] = ()
    min_stance_legs: int | None = None

    def __post_init__(self) -> None:
        if self.type not in GAIT_TYPES:
            raise ConfigError("gait.type", self.type, "unknown gait", hint=f"one of {GAIT_TYPES}")
        if not _positive(self.cycle_time):
            raise ConfigError("gait.cycle_time", self.cycle_time, "must be a positive duration [s]")
        if not (_finite(self.step_height) and 0.0 <= self.step_height <= 1.0):
            raise ConfigError(
                "gait.step_height", self.step_height, "must be in [0, 1] m", hint="e.g. 0.05"
            )
        sequence = tuple(tuple(str(leg) for leg in group) for group in self.sequence)
        object.__setattr__(self, "sequence", sequence)
        if self.type == "sequence" and not sequence:
            raise ConfigError(
                "gait.sequence",
                self.sequence,
                'type = "sequence" needs the swing groups',
                hint='e.g. sequence = [["lf", "rm", "lr"], ["rf", "lm", "rr"]]',
            )
        if self.type != "sequence" and sequence:
            raise ConfigError(
                "gait.sequence",
                self.sequence,
                f"is only used with type = 'sequence', not {self.type!r}",
                hint='set type = "sequence" or drop sequence',
            )
        if self.min_stance_legs is not None and (
            isinstance(self.min_stance_legs, bool)
            or not isinstance(self.min_stance_legs, int)
            or self.min_stance_legs < 1
        ):
            raise ConfigError(
                "gait.min_stance_legs", self.min_stance_legs, "must be a positive integer"
            )

    @staticmethod
    def from_dict(table: dict[str, Any], source: str | Path = "<gait>") -> GaitOptions:
        """Options from a problem file's ``[gait]`` table.

        Raises:
            ProblemFileError: unknown key, wrong type or value out of range.

        """
        return options_from_table(GaitOptions, table, source, "gait")


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _positive(value: Any) -> bool:
    return _finite(value) and value > 0


def options_from_table(cls: Any, table: dict[str, Any], source: str | Path, section: str) -> Any:
    """Build the frozen options dataclass ``cls`` from a TOML table.

    Lists become tuples (recursively); unknown keys, wrong types and out-of-range values are
    :class:`~hexopt.errors.ProblemFileError` naming the file, ``section.key`` and what is
    accepted.

    Raises:
        ProblemFileError: the table does not describe valid options.

    """
    if not isinstance(table, dict):
        raise ProblemFileError(source, f"[{section}] must be a table", key=section)
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise ProblemFileError(
            source,
            f"unknown key {section}.{unknown[0]}",
            key=f"{section}.{unknown[0]}",
            hint=f"[{section}] accepts: {', '.join(known)}",
        )
    values = {key: _tuplify(value) for key, value in table.items()}
    try:
        return cls(**values)
    except ConfigError as error:
        raise ProblemFileError(
            source, f"[{section}] {error.message}", key=error.field, hint=error.hint
        ) from error
    except TypeError as error:
        raise ProblemFileError(
            source, f"[{section}] has a value of the wrong type: {error}", key=section
        ) from error


def _tuplify(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuplify(v) for v in value)
    return value
