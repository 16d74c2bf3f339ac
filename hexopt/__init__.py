"""hexopt: whole-body reference trajectories for legged robots on rough terrain.

The pipeline, one package per stage: :mod:`hexopt.terrain` (height maps), :mod:`hexopt.features`
(terrain templates), :mod:`hexopt.learning` (foothold cost models), :mod:`hexopt.robot` (URDF →
Pinocchio → CasADi twin), :mod:`hexopt.gait`, :mod:`hexopt.footsteps` (discrete search),
:mod:`hexopt.trajopt` (the NLP), :mod:`hexopt.verify` (independent Pinocchio/OSQP checks),
:mod:`hexopt.io` (files) and :mod:`hexopt.viz` (plots).
"""

from hexopt.errors import HexoptError

__version__ = "0.1.0"

__all__ = ["HexoptError", "__version__"]
