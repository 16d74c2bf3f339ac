"""Run a problem end to end: terrain → cost map → footsteps → trajectory NLP → verification.

:func:`run_pipeline` runs it in memory and returns a :class:`PlanResult`;
:meth:`PlanResult.write` writes what ``hexopt plan`` writes. :mod:`hexopt.pipeline.problem`
assembles a problem file into typed options; :func:`customise_problem` applies overrides
(``--terrain``, ``--goal``, ``--out``); :mod:`hexopt.pipeline.trajectory` is the one
optimise → verify → write path of ``hexopt plan`` and ``hexopt optimize``.
"""

from hexopt.pipeline.outputs import OUTPUT_FILES, prepare_output, publish, staging_dir
from hexopt.pipeline.plausibility import check_endpoints, footprint_margins, standing_feet
from hexopt.pipeline.problem import Problem, customise_problem, load_problem
from hexopt.pipeline.report import StageTime, count_steps, format_summary, run_report, run_summary
from hexopt.pipeline.result import PICTURE_LEVELS, PlanResult, WrittenRun
from hexopt.pipeline.run import run_pipeline
from hexopt.pipeline.trajectory import TrajectoryOutcome, optimize_and_verify

__all__ = [
    "OUTPUT_FILES",
    "PICTURE_LEVELS",
    "PlanResult",
    "Problem",
    "StageTime",
    "TrajectoryOutcome",
    "WrittenRun",
    "check_endpoints",
    "count_steps",
    "customise_problem",
    "footprint_margins",
    "format_summary",
    "load_problem",
    "optimize_and_verify",
    "prepare_output",
    "publish",
    "run_pipeline",
    "run_report",
    "run_summary",
    "staging_dir",
    "standing_feet",
]
