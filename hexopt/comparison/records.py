"""One run of a comparison (problem × configuration × repeat) and what it measured.

Statuses: ``converged`` / the back-end's own status when it did not converge, ``cpu_limit``
(killed at its CPU-time limit), ``timeout`` (killed at the wall-time limit), ``refused`` (the
back-end cannot be set up for this NLP: :attr:`note` says why), ``crashed`` (the solver process
died), ``error`` (the task raised), ``unavailable`` (this installation cannot run the
configuration: :attr:`note` says why), ``lost`` (its Dask worker died twice). Only runs both
:attr:`RunRecord.converged` and :attr:`RunRecord.verified` count as solved in the profiles.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any


@dataclass(frozen=True)
class RunRecord:
    """The facts of one run (one row of ``results.csv``).

    Attributes:
        problem: Problem name (the problem file's stem).
        solver: Configuration name.
        repeat: Repeat index (0-based).
        status: See the module docstring.
        converged: The solver reported success (and, for CasADi, no constraint beyond its
            scale; for a peer, no dynamics gap).
        verified: ``hexopt verify``'s checks all passed on the written trajectory file.
        solve_s: Wall time of the solve alone [s].
        solve_cpu_s: CPU time of the solve alone (user + system, all threads of the solver
            process) [s]: the profiles' time, fair on a shared machine where wall time is not.
        cpu_s: CPU time of the whole solver process (plan, build, solve, output) [s].
        build_s: Time to schedule, guess, transcribe and set the solver up [s].
        wall_s: Wall time of the whole task (solver process start to verdict) [s].
        iterations: Solver iterations (-1 unknown).
        objective: Final cost (each solver's own cost function).
        max_violation: Solver-side worst constraint violation: CasADi: the worst violated row
            relative to its scale (0 when every row is within it); peers: the largest dynamics
            gap or constraint norm.
        function_s: Time of the solve spent evaluating the NLP's functions [s] (CasADi's
            ``t_wall_nlp_*``; empty for peers, which report none).
        solver_s: ``solve_s - function_s``: the solver's own work [s].
        failed_checks: Names of the failed verification checks, ``;``-separated.
        plan_id: Digest of the footstep plan solved (equal for every run of one problem).
        trajectory: File name of the trajectory under ``runs/`` (empty if none).
        worker: Dask worker that ran it.
        note: Free text: why unavailable, crash output, ...
    """

    problem: str
    solver: str
    repeat: int
    status: str
    converged: bool = False
    verified: bool = False
    solve_s: float = math.nan
    solve_cpu_s: float = math.nan
    cpu_s: float = math.nan
    build_s: float = math.nan
    wall_s: float = math.nan
    iterations: int = -1
    objective: float = math.nan
    max_violation: float = math.nan
    function_s: float = math.nan
    solver_s: float = math.nan
    failed_checks: str = ""
    plan_id: str = ""
    trajectory: str = ""
    worker: str = ""
    note: str = ""

    @property
    def key(self) -> tuple[str, str, int]:
        """``(problem, solver, repeat)``: what a resumed sweep skips when already recorded."""
        return (self.problem, self.solver, self.repeat)

    def to_row(self) -> dict[str, str]:
        """CSV row (strings; NaN as empty)."""
        row: dict[str, str] = {}
        for name, value in asdict(self).items():
            if isinstance(value, float) and math.isnan(value):
                row[name] = ""
            elif isinstance(value, float):
                row[name] = f"{value:.6g}"
            else:
                row[name] = str(value)
        return row

    @staticmethod
    def from_row(row: dict[str, str]) -> RunRecord:
        """Parse a CSV row written by :meth:`to_row`.

        Raises:
            ValueError: a missing column or a malformed value.
        """
        values: dict[str, Any] = {}
        for f in fields(RunRecord):
            text = row[f.name]
            if text is None:
                raise ValueError(f"column {f.name} missing")
            if f.type == "bool":
                if text not in ("True", "False"):
                    raise ValueError(f"{f.name}={text!r} is not True/False")
                values[f.name] = text == "True"
            elif f.type == "int":
                values[f.name] = int(text)
            elif f.type == "float":
                values[f.name] = float(text) if text else math.nan
            else:
                values[f.name] = text
        return RunRecord(**values)


COLUMNS = tuple(f.name for f in fields(RunRecord))
