"""hexopt.robot: robot models (URDF → Pinocchio), legs, limits, inverse kinematics, CasADi twin."""

from hexopt.robot.description import RobotDescription, find_description, shipped_robots
from hexopt.robot.legs import Leg, LegIKResult
from hexopt.robot.loading import load_robot, robot_from_description
from hexopt.robot.robot import Robot
from hexopt.robot.twin import SymbolicTwin

__all__ = [
    "Leg",
    "LegIKResult",
    "Robot",
    "RobotDescription",
    "SymbolicTwin",
    "find_description",
    "load_robot",
    "robot_from_description",
    "shipped_robots",
]
