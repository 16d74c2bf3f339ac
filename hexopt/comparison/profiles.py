r"""Dolan–Moré performance profiles of a sweep (time and iterations; verified runs only).

For problem :math:`p` and configuration :math:`s` let :math:`t_{p,s}` be the median solve CPU
time (or iteration count) over the repeats if *every* repeat converged (the solver's verdict)
and its trajectory passed verification (the verifier's), else :math:`\infty` (not converged,
not verified, stopped at a limit, refused, crashed, unavailable or lost all count as
unsolved). With :math:`r_{p,s} = t_{p,s} / \min_{s'} t_{p,s'}` the profile of :math:`s` is

.. math:: \rho_s(\tau) = \frac{|\{p : r_{p,s} \le \tau\}|}{n_p},

the fraction of problems :math:`s` solves within a factor :math:`\tau` of the best:
:math:`\rho_s(1)` is how often it wins, :math:`\rho_s(\infty)` how often it solves at all
(E. D. Dolan and J. J. Moré, Math. Program. 91, 2002).

The time is CPU time (:attr:`RunRecord.solve_cpu_s`), not wall time: on a machine shared with
other jobs, wall time measures the sharing as much as the solver.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexopt.comparison.records import RunRecord

METRICS = {"solve_cpu_s": "solve CPU time", "iterations": "iterations"}


def cost_table(
    records: Sequence[RunRecord], metric: str
) -> tuple[list[str], list[str], NDArray[np.float64]]:
    """Problems, solvers and ``t[p, s]`` (median of ``metric`` over verified repeats, else inf).

    Raises:
        ValueError: an unknown metric.
    """
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {', '.join(METRICS)}, got {metric!r}")
    problems = list(dict.fromkeys(r.problem for r in records))
    solvers = list(dict.fromkeys(r.solver for r in records))
    table = np.full((len(problems), len(solvers)), np.inf)
    for i, p in enumerate(problems):
        for j, s in enumerate(solvers):
            runs = [r for r in records if r.problem == p and r.solver == s]
            values = [float(getattr(r, metric)) for r in runs]
            solved = all(r.converged and r.verified for r in runs)
            if runs and solved and all(math.isfinite(v) for v in values):
                table[i, j] = max(float(np.median(values)), 1e-12)
    return problems, solvers, table


def performance_ratios(table: NDArray[np.float64]) -> NDArray[np.float64]:
    """``r[p, s] = t[p, s] / min_s t[p, s]``; inf where unsolved or nobody solved ``p``."""
    best = table.min(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = np.where(np.isfinite(best), table / best, np.inf)
    return np.where(np.isfinite(ratios), ratios, np.inf)


def profile(ratios: NDArray[np.float64], taus: NDArray[np.float64]) -> NDArray[np.float64]:
    """``rho[s, k]``: fraction of problems with ``r[p, s] <= taus[k]``."""
    return (ratios[:, :, None] <= taus[None, None, :]).mean(axis=0)


def plot_profiles(records: Sequence[RunRecord], path: str | Path, *, machine: str = "") -> Path:
    """Draw the time and iteration profiles side by side to ``path`` (PNG)."""
    from hexopt.viz.style import JOINT_COLOURS, new_figure, paper_style, save_figure

    with paper_style():
        figure = new_figure(7.0, 3.0)
        axes = figure.subplots(1, 2, sharey=True)
        for ax, (metric, label) in zip(axes, METRICS.items()):
            problems, solvers, table = cost_table(records, metric)
            ratios = performance_ratios(table)
            finite = ratios[np.isfinite(ratios)]
            top = max(2.0, 2.0 * float(finite.max())) if finite.size else 2.0
            taus = np.geomspace(1.0, top, 400)
            rho = profile(ratios, taus) if problems else np.zeros((0, taus.size))
            styles = ("-", "--", ":", "-.")
            for j, name in enumerate(solvers):
                ax.step(
                    taus, rho[j], where="post", label=name,
                    color=JOINT_COLOURS[j % len(JOINT_COLOURS)],
                    linestyle=styles[(j // len(JOINT_COLOURS)) % len(styles)],
                )  # fmt: skip
            ax.set_xscale("log", base=2)
            ax.set_xlim(1.0, top)
            ax.set_ylim(-0.02, 1.02)
            ax.set_xlabel(f"τ (within τ × the best {label})")
            ax.set_title(f"{label}, {len(problems)} problems", fontsize=8)
        axes[0].set_ylabel("fraction of problems solved\n(converged and verified)")
        axes[1].legend(frameon=False, fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
        if machine:
            figure.suptitle(f"performance profiles — {machine}", fontsize=8)
    return save_figure(figure, path, bbox_inches="tight")
