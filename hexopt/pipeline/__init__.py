"""Run a problem end to end: terrain → cost map → footsteps → trajectory NLP → verification.

:func:`run_problem` is what ``hexopt plan`` calls; :func:`customise_problem` applies the
command line's overrides (``--terrain``, ``--goal``, ``--out``).
"""

from hexopt.pipeline.outputs import OUTPUT_FILES, prepare_output, publish, staging_dir
from hexopt.pipeline.report import (
    StageTime,
    count_steps,
    format_summary,
    run_report,
    run_summary,
)
from hexopt.pipeline.run import (
    PICTURE_LEVELS,
    PipelineResult,
    check_endpoints,
    customise_problem,
    footprint_margins,
    run_problem,
    standing_feet,
)

__all__ = [
    "OUTPUT_FILES",
    "PICTURE_LEVELS",
    "PipelineResult",
    "StageTime",
    "check_endpoints",
    "count_steps",
    "customise_problem",
    "footprint_margins",
    "format_summary",
    "prepare_output",
    "publish",
    "run_problem",
    "run_report",
    "run_summary",
    "staging_dir",
    "standing_feet",
]
