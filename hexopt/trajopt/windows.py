"""Receding-horizon windows over a footstep plan's phases (which knots each window solves, keeps).

A long plan is solved as a sequence of overlapping windows of ``window_phases`` phases, each
starting ``window_phases - overlap_phases`` phases after the previous one. Window ``i`` solves
its phases from the state the previous window reached at its first knot, and keeps only its
first ``window_phases - overlap_phases`` phases (the last window keeps everything): the overlap
is look-ahead, re-solved by the next window. :mod:`hexopt.trajopt.receding` solves and
stitches them.

Everything here is numeric bookkeeping on phase and knot indices; nothing solves anything.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from hexopt.errors import ConfigError

if TYPE_CHECKING:  # the options import this module; keep it free of the NLP's modules
    from hexopt.trajopt.schedule import KnotSchedule


@dataclass(frozen=True)
class RecedingConfig:
    """How a plan is cut into overlapping windows (``[trajopt]`` ``window_phases``, ...).

    Attributes:
        window_phases: Phases each window's NLP spans, >= 2.
        overlap_phases: Phases shared by consecutive windows (solved by both, kept from the
            later one), in ``[1, window_phases - 1]``. The overlap is the window's look-ahead:
            without it the kept part would end with nothing ahead of it.

    """

    window_phases: int
    overlap_phases: int = 2

    def __post_init__(self) -> None:
        for name in ("window_phases", "overlap_phases"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(
                    name, value, "must be an integer number of phases", hint="e.g. 8 (no quotes)"
                )
        if self.window_phases < 2:
            raise ConfigError(
                "window_phases",
                self.window_phases,
                "a receding-horizon window must span at least 2 phases",
                hint="use window_phases >= 2, or 0 for one NLP over the whole plan",
            )
        if not 1 <= self.overlap_phases < self.window_phases:
            raise ConfigError(
                "overlap_phases",
                self.overlap_phases,
                f"must be in [1, window_phases - 1] = [1, {self.window_phases - 1}]",
                hint="consecutive windows must share at least one phase and advance by one",
            )

    @property
    def stride_phases(self) -> int:
        """Phases between the starts of consecutive windows (those a window keeps)."""
        return self.window_phases - self.overlap_phases


@dataclass(frozen=True)
class Window:
    """One window of a plan, in phase and (global) knot indices.

    Attributes:
        index: Position of the window in the sequence (0 first).
        first_phase: First phase the window solves.
        end_phase: One past the last phase it solves.
        kept_end_phase: One past the last phase whose knots it keeps (the next window's
            ``first_phase``; ``end_phase`` for the last window).
        knots_per_phase: Knot intervals per phase.
        last: Whether this is the last window (it ends the plan).

    """

    index: int
    first_phase: int
    end_phase: int
    kept_end_phase: int
    knots_per_phase: int
    last: bool

    @property
    def first_knot(self) -> int:
        """Global index of the window's first knot (its fixed initial state, if not the first)."""
        return self.first_phase * self.knots_per_phase

    @property
    def end_knot(self) -> int:
        """One past the global index of the window's last knot."""
        return self.end_phase * self.knots_per_phase + 1

    @property
    def kept_end_knot(self) -> int:
        """One past the last global knot the window keeps (the next window's first knot)."""
        return self.kept_end_phase * self.knots_per_phase + int(self.last)

    @property
    def n_knots(self) -> int:
        """Knots of the window's NLP."""
        return self.end_knot - self.first_knot

    def local(self, knot: int) -> int:
        """Window-local index of global knot ``knot``."""
        return knot - self.first_knot

    def describe(self) -> str:
        """``phases 4-11 (keeps 4-9), knots 24-72``."""
        kept = f"keeps {self.first_phase}-{self.kept_end_phase - 1}"
        return (
            f"phases {self.first_phase}-{self.end_phase - 1} ({kept}), "
            f"knots {self.first_knot}-{self.end_knot - 1}"
        )


def split_windows(
    n_phases: int, config: RecedingConfig, knots_per_phase: int
) -> tuple[Window, ...]:
    """Cut ``n_phases`` phases into the windows of ``config``.

    The windows advance by :attr:`RecedingConfig.stride_phases`; the last one is the first
    that reaches the plan's end (so it may be shorter than ``window_phases``, never shorter
    than ``overlap_phases + 1``). A plan no longer than one window gives one window.

    Raises:
        ConfigError: the plan has no phases.

    """
    if n_phases < 1:
        raise ConfigError("plan.phases", n_phases, "the plan has no phases")
    windows: list[Window] = []
    first = 0
    while True:
        end = min(first + config.window_phases, n_phases)
        last = end == n_phases
        kept_end = end if last else first + config.stride_phases
        windows.append(Window(len(windows), first, end, kept_end, knots_per_phase, last))
        if last:
            return tuple(windows)
        first = kept_end


def slice_schedule(schedule: KnotSchedule, window: Window) -> KnotSchedule:
    """The knots of ``window`` out of the whole plan's ``schedule`` (global times kept).

    The window's last knot, when it is not the plan's, has every foot down and loaded (as the
    end of a plan has): it lies in the overlap, which the next window re-solves.
    """
    part = slice(window.first_knot, window.end_knot)
    return replace(
        schedule,
        **{
            name: getattr(schedule, name)[part]
            for name in ("t", "phase", "contact", "footholds", "swing_fraction", "swing_start",
                         "swing_reference", "apex", "body_position", "body_rpy")
        },
    )  # fmt: skip
