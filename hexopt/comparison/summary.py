"""``summary.md`` of a sweep: the machine, the settings, counts per configuration, every run."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.comparison.records import RunRecord
from hexopt.io.atomic import write_text_atomic


def machine_line() -> str:
    """``nproc``, CPU model and Python of this machine, in one line."""
    from hexopt.benchmarking import machine_facts

    facts = machine_facts()
    return f"{facts['nproc']} × {facts['cpu']}, Python {facts['python']}, {facts['platform']}"


def _number(value: float, digits: str = ".2f") -> str:
    return "" if not math.isfinite(value) else format(value, digits)


def counts_table(records: Sequence[RunRecord]) -> str:
    """Per configuration: runs, converged, verified, problems solved, median solve CPU time."""
    from hexopt.comparison.profiles import cost_table

    problems, solvers, table = cost_table(records, "solve_cpu_s")
    lines = [
        "| configuration | runs | converged | verified | problems solved | median solve CPU [s] "
        "(verified) | stopped at a limit |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for j, name in enumerate(solvers):
        runs = [r for r in records if r.solver == name]
        times = [r.solve_cpu_s for r in runs if r.verified]
        median = float(np.median(times)) if times else math.nan
        solved = int((table[:, j] < math.inf).sum())
        limited = sum(r.status in ("cpu_limit", "timeout") for r in runs)
        lines.append(
            f"| {name} | {len(runs)} | {sum(r.converged for r in runs)} | "
            f"{sum(r.verified for r in runs)} | {solved} / {len(problems)} | {_number(median)} | "
            f"{limited} |"
        )
    return "\n".join(lines)


def runs_table(records: Sequence[RunRecord]) -> str:
    """Every run, one row each."""
    lines = [
        "| problem | configuration | repeat | status | converged | verified | solve CPU [s] | "
        "solve wall [s] | process CPU [s] | functions [s] | solver [s] | iterations | objective "
        "| max violation | failed checks | note |",
        "|" + " --- |" * 16,
    ]
    for r in records:
        note = r.note.replace("|", "/").replace("\n", " ")[:160]
        lines.append(
            f"| {r.problem} | {r.solver} | {r.repeat} | {r.status} | {r.converged} | "
            f"{r.verified} | {_number(r.solve_cpu_s)} | {_number(r.solve_s)} | "
            f"{_number(r.cpu_s)} | {_number(r.function_s)} | "
            f"{_number(r.solver_s)} | {r.iterations if r.iterations >= 0 else ''} | "
            f"{_number(r.objective, '.4g')} | {_number(r.max_violation, '.2g')} | "
            f"{r.failed_checks.replace(';', ', ')} | {note} |"
        )
    return "\n".join(lines)


def plan_consistency(records: Sequence[RunRecord]) -> str:
    """Whether every configuration of a problem solved the same footstep plan."""
    mixed = []
    for problem in dict.fromkeys(r.problem for r in records):
        ids = {r.plan_id for r in records if r.problem == problem and r.plan_id}
        if len(ids) > 1:
            mixed.append(problem)
    if mixed:
        return f"**Different footstep plans within a problem:** {', '.join(mixed)}."
    return "Every configuration of a problem solved the same footstep plan (equal plan digests)."


def _limits(options: Any) -> str:
    configured = sorted(
        {(c.name, c.cpu_limit_s) for c in options.configurations if c.cpu_limit_s is not None}
    )
    own = "; ".join(f"{name} {limit:g} s" for name, limit in configured)
    own = f" (the configurations' own limits for their solve: {own})" if own else ""
    return (
        f"Limits per run in the last invocation: CPU time {options.cpu_limit_s:g} s{own}"
        + f", wall time {options.timeout_s:g} s (a backstop). A resumed sweep keeps earlier "
        "rows; a stopped run's note names its own limit."
    )


def write_summary(records: Sequence[RunRecord], options: Any, path: str | Path) -> Path:
    """Write the summary of ``records`` (a sweep run with ``options``) to ``path``."""
    cluster = options.scheduler or f"local Dask cluster, {options.n_workers} worker processes"
    text = "\n\n".join(
        [
            "# Solver comparison",
            f"Machine: {options.machine}: {machine_line()}.  \n"
            f"Cluster: {cluster}; repeats: {options.repeats}. {_limits(options)}",
            "A problem counts as solved by a configuration only if every repeat converged and "
            "its trajectory file passed `hexopt verify`; `profiles.png` draws the Dolan–Moré "
            "profiles of solve CPU time (user + system time of the solver process during the "
            "solve: on a shared machine wall time measures the sharing) and of iterations on "
            "that basis.",
            plan_consistency(records),
            "## Per configuration",
            counts_table(records),
            "## Every run",
            runs_table(records),
        ]
    )
    return write_text_atomic(path, text + "\n")
