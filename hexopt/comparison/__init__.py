"""hexopt.comparison: solver-comparison sweeps on Dask, with performance profiles.

``hexopt experiments solvers`` runs every problem × solver configuration
(:mod:`~hexopt.comparison.configurations`) as a Dask task (:mod:`~hexopt.comparison.sweep`),
each in its own solver process with a wall-time limit (:mod:`~hexopt.comparison.run_task`),
verifies every trajectory file it writes, streams the records to ``results.csv``
(:mod:`~hexopt.comparison.results_csv`) and draws Dolan–Moré profiles
(:mod:`~hexopt.comparison.profiles`) and a summary (:mod:`~hexopt.comparison.summary`). The peers
outside CasADi (Crocoddyl, mim-solvers) live in :mod:`hexopt.comparison.peers`.
"""

from hexopt.comparison.configurations import (
    DEFAULT_CONFIGURATIONS,
    SolverConfiguration,
    all_configurations,
    select_configurations,
)
from hexopt.comparison.records import RunRecord
from hexopt.comparison.sweep import SweepOptions, run_sweep

__all__ = [
    "DEFAULT_CONFIGURATIONS",
    "RunRecord",
    "SolverConfiguration",
    "SweepOptions",
    "all_configurations",
    "run_sweep",
    "select_configurations",
]
