"""hexopt.trajopt: the whole-body trajectory NLP (CasADi + the robot's symbolic twin).

Entry points: :func:`optimize_plan` (plan → :class:`TrajoptResult`), :func:`optimize_to_files`
(optimise, write, verify the written file, report), :class:`TrajoptOptions`; trajectory files
through :func:`write_trajectory` / :func:`load_trajectory`.
"""

from hexopt.io.trajectory_file import Trajectory, load_trajectory, write_trajectory
from hexopt.trajopt.optimize import TrajoptResult, optimize_plan
from hexopt.trajopt.options import CostWeights, TrajoptOptions
from hexopt.trajopt.run import OptimizeOutcome, optimize_to_files
from hexopt.trajopt.solvers import available_solvers
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.static import standing_trajectory

__all__ = [
    "CostWeights",
    "OptimizeOutcome",
    "Trajectory",
    "TrajoptOptions",
    "TrajoptResult",
    "available_solvers",
    "load_trajectory",
    "optimize_plan",
    "optimize_to_files",
    "standing_trajectory",
    "tripod_walk_plan",
    "write_trajectory",
]
