"""hexopt.verify: independent checks of a trajectory file (numeric Pinocchio + OSQP)."""

from hexopt.verify.report import Check, VerificationReport
from hexopt.verify.verify import verify_trajectory

__all__ = ["Check", "VerificationReport", "verify_trajectory"]
