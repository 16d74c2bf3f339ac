"""The exit statuses of the ``hexopt`` command: the only place they are defined.

Errors carry no exit codes (:mod:`hexopt.errors`); the command line maps each error type, and
each run verdict, to a status here.
"""

from __future__ import annotations

from hexopt.errors import (
    HexoptError,
    NotConvergedError,
    PlanningError,
    SimulationFailedError,
    VerificationError,
)

#: Exit status of a run that succeeded.
EXIT_OK = 0
#: Exit status of each error type (the first match in order wins); any other error: 2.
EXIT_CODES: tuple[tuple[type[HexoptError], int], ...] = (
    (PlanningError, 3),
    (NotConvergedError, 4),
    (VerificationError, 5),
    (SimulationFailedError, 6),
)
#: Exit status of bad input (problem file, terrain, options, output folder) and of argparse.
EXIT_BAD_INPUT = 2
#: Exit status after Ctrl-C.
EXIT_INTERRUPTED = 130
#: Exit status of a run's verdict (:attr:`hexopt.pipeline.result.PlanResult.verdict`).
VERDICT_CODES = {
    "verified-walks": EXIT_OK,
    "verified": EXIT_OK,
    "not-converged": 4,
    "verification-failed": 5,
    "verified-fails-in-simulation": 6,
}


def exit_code(error: HexoptError) -> int:
    """The exit status of ``error``: by its type (:data:`EXIT_CODES`), else 2 (bad input)."""
    for kind, code in EXIT_CODES:
        if isinstance(error, kind):
            return code
    return EXIT_BAD_INPUT
