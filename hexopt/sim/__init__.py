"""Physics in the loop: the MuJoCo model of a robot on a height field, replay of trajectories."""

from hexopt.sim.model import SimModel, build_sim_model
from hexopt.sim.options import SimOptions

__all__ = ["SimModel", "SimOptions", "build_sim_model"]
