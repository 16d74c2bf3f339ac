"""hexopt.trajopt: the whole-body trajectory NLP (CasADi + the robot's symbolic twin).

Entry points: :func:`optimize_plan` (plan → :class:`TrajoptResult`), :class:`TrajoptOptions`;
trajectory files through :func:`write_trajectory` / :func:`load_trajectory`. Optimise → verify
→ write is :func:`hexopt.pipeline.trajectory.optimize_and_verify` (it uses the verifier, which
this package never imports).
"""

from hexopt.io.trajectory_file import Trajectory, load_trajectory, write_trajectory
from hexopt.trajopt.optimize import TrajoptResult, optimize_plan
from hexopt.trajopt.options import CostWeights, TrajoptOptions
from hexopt.trajopt.solvers import available_solvers
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.static import standing_trajectory

__all__ = [
    "CostWeights",
    "Trajectory",
    "TrajoptOptions",
    "TrajoptResult",
    "available_solvers",
    "load_trajectory",
    "optimize_plan",
    "standing_trajectory",
    "tripod_walk_plan",
    "write_trajectory",
]
