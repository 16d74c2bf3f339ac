"""Stitching receding-horizon windows into one trajectory, and the result that reports them.

From each solved window (:mod:`hexopt.trajopt.receding`) only its kept part is used (a window
that failed and stopped the run: all of it): the knot arrays are concatenated (a seam knot's
acceleration and forces come from the later window, the interval into it from the earlier),
every seam is checked (:mod:`hexopt.trajopt.seams`), and one
:class:`~hexopt.io.trajectory_file.Trajectory` is made for the whole plan by the same rule as a
one-shot solve's (:func:`hexopt.trajopt.output.make_trajectory`), to be verified as one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.constraints import Violation
from hexopt.trajopt.diagnosis import Diagnosis
from hexopt.trajopt.optimize import PreparedProblem, TrajoptResult
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.output import make_trajectory
from hexopt.trajopt.schedule import KnotSchedule
from hexopt.trajopt.seams import SeamCheck, check_seam
from hexopt.trajopt.windows import Window, slice_schedule

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

#: Knot arrays of :func:`hexopt.trajopt.output.decode` that are stitched (rows = knots).
STITCHED = ("q", "v", "a", "forces", "tau", "feet", "com", "sample_forces")


@dataclass(frozen=True)
class WindowReport:
    """How one window's NLP went.

    Attributes:
        window: The window (phases, knots).
        status: The solver's return status; converged: success and no violated row.
        iterations: Solver iterations.
        times: Wall time per stage [s] (``build``, ``setup``, ``solve``, ...).
        objective: Final cost of the window's NLP.
        worst_violation: The most violated row, if any (global knot index).

    """

    window: Window
    status: str
    converged: bool
    iterations: int
    times: dict[str, float]
    objective: float
    worst_violation: str = ""

    def line(self, count: int) -> str:
        """``window 2/5 (phases 4-11 ...): Solve_Succeeded, 38 iterations, 3.1 s``."""
        verdict = "converged" if self.converged else f"NOT CONVERGED ({self.status})"
        text = (
            f"window {self.window.index + 1}/{count} ({self.window.describe()}): {verdict}, "
            f"{self.iterations} iterations, {self.times.get('solve', float('nan')):.2f} s"
        )
        return text + (f"; worst violation: {self.worst_violation}" if self.worst_violation else "")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        w = self.window
        return {
            "index": w.index,
            "phases": [w.first_phase, w.end_phase],
            "kept_phases": [w.first_phase, w.kept_end_phase],
            "knots": [w.first_knot, w.end_knot],
            "status": self.status,
            "converged": self.converged,
            "iterations": self.iterations,
            "times": self.times,
            "objective": self.objective,
            "worst_violation": self.worst_violation,
        }


@dataclass(frozen=True)
class RecedingResult(TrajoptResult):
    """A :class:`TrajoptResult` of the stitched trajectory, with its windows and seams.

    ``converged``: every window converged and every seam is continuous. ``iterations`` and
    ``times`` add up the windows; ``objective`` and ``cost_terms`` are sums of the windows'
    (each a mean over its own knots, the overlaps counted in both windows).
    """

    windows: tuple[WindowReport, ...] = ()
    seams: tuple[SeamCheck, ...] = ()
    n_windows: int = 0

    def summary(self) -> str:
        """The stitched verdict, then one line per window and per failed seam."""
        lines = [super().summary() + f" in {len(self.windows)} of {self.n_windows} windows"]
        lines += ["  " + w.line(self.n_windows) for w in self.windows]
        lines += [f"  {s}" for s in self.seams if not s.passed]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: :meth:`TrajoptResult.to_dict` plus ``windows`` and ``seams``."""
        return super().to_dict() | {
            "windows": [w.to_dict() for w in self.windows],
            "n_windows": self.n_windows,
            "seams": [s.to_dict() for s in self.seams],
        }


@dataclass
class SolvedWindow:
    """A solved window: its problem, final point ``w``, knot arrays and report.

    ``decoded``: :func:`hexopt.trajopt.output.decode` of ``w`` (window-local knot rows);
    ``violations``: its violated rows (global knot indices).
    """

    window: Window
    prepared: PreparedProblem
    w: NDArray[np.float64]
    decoded: dict[str, NDArray[np.float64]]
    report: WindowReport
    diagnosis: Diagnosis | None
    violations: tuple[Violation, ...]


def stitch(
    solved: list[SolvedWindow],
    full: KnotSchedule,
    n_windows: int,
    robot: Robot,
    terrain: HeightMap,
    options: TrajoptOptions,
    mu: float,
    robot_spec: str,
    schedule_time: float,
) -> RecedingResult:
    """One trajectory and result from the windows' kept parts (a failed last window: all of it).

    ``schedule_time``: wall time of the whole plan's schedule [s] (added to the times).
    """
    started = time.perf_counter()
    parts: dict[str, list[NDArray[np.float64]]] = {name: [] for name in STITCHED}
    for s in solved:
        keep = s.window.n_knots if s is solved[-1] else s.window.local(s.window.kept_end_knot)
        for name in STITCHED:
            parts[name].append(s.decoded[name][:keep])
    decoded = {name: np.concatenate(values) for name, values in parts.items()}
    covered = replace(solved[0].window, end_phase=solved[-1].window.end_phase)
    schedule = slice_schedule(full, covered)
    seams = tuple(_seams(solved, decoded, robot, schedule))
    reports = tuple(s.report for s in solved)
    converged = len(solved) == n_windows and all(r.converged for r in reports)
    converged = converged and all(seam.passed for seam in seams)
    failed = next((r for r in reports if not r.converged), None)
    if failed is not None:
        status = f"window {failed.window.index + 1} of {n_windows} failed: {failed.status}"
    elif not converged:
        status = "windows converged, seams discontinuous"
    else:
        status = solved[-1].report.status
    iterations = sum(r.iterations for r in reports)
    objective = float(sum(r.objective for r in reports))
    names = solved[0].prepared.nlp.cost_names
    cost_terms = {n: float(sum(s.decoded["costs"][i] for s in solved)) for i, n in
                  enumerate(names)}  # fmt: skip
    stats = {
        "name": f"{options.solver} (receding)",
        "status": status,
        "converged": converged,
        "iterations": iterations,
        "objective": objective,
        "windows": [r.to_dict() for r in reports],
        "n_windows": n_windows,
        "window_phases": options.window_phases,
        "overlap_phases": options.overlap_phases,
        "seams_passed": all(seam.passed for seam in seams),
    }
    trajectory = make_trajectory(robot, terrain, schedule, decoded, options, mu, robot_spec,
                                 stats)  # fmt: skip
    times: dict[str, float] = {"schedule": schedule_time}
    for r in reports:
        for key, value in r.times.items():
            times[key] = times.get(key, 0.0) + value
    times["output"] = time.perf_counter() - started
    violations = sorted((v for s in solved for v in s.violations), key=lambda v: -v.relative)
    return RecedingResult(
        trajectory=trajectory,
        status=status,
        converged=converged,
        iterations=iterations,
        times=times,
        violations=tuple(violations[:10]),
        objective=objective,
        cost_terms=cost_terms,
        solver=options.solver,
        stats={"windows": [r.to_dict() for r in reports]},
        unreachable_guess=tuple(
            (k + s.window.first_knot, leg)
            for s in solved
            for k, leg in s.prepared.guess.unreachable
        ),
        diagnosis=next((s.diagnosis for s in solved if s.diagnosis is not None), None),
        windows=reports,
        seams=seams,
        n_windows=n_windows,
    )


def _seams(
    solved: list[SolvedWindow], decoded: dict[str, NDArray], robot: Robot, schedule: KnotSchedule
) -> list[SeamCheck]:
    """Check every seam between consecutive solved windows."""
    out = []
    for before, after in zip(solved, solved[1:]):
        k = after.window.first_knot
        j = before.window.local(k)
        state = (before.decoded["q"][j], before.decoded["v"][j], before.decoded["forces"][j])
        out.append(check_seam(robot, schedule.t, decoded["q"], decoded["v"], decoded["a"],
                              decoded["forces"], k, state))  # fmt: skip
    return out
