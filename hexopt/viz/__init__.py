"""Pictures of a plan and a trajectory: top view, joints, forces, body, animation, 3-D view.

Each picture is a pure function from data to a :class:`matplotlib.figure.Figure` (or a file for
the animation and the 3-D view); :func:`save_figure` writes a figure atomically.
"""

from hexopt.viz.animation import render_animation
from hexopt.viz.body import plot_body_motion
from hexopt.viz.data import TrajectoryData, quaternion_to_rpy, swing_intervals, trajectory_data
from hexopt.viz.forces import plot_contact_forces
from hexopt.viz.joints import JointLimits, plot_joints
from hexopt.viz.skeleton import Skeleton, SkeletonModel, leg_joint_groups
from hexopt.viz.style import save_figure
from hexopt.viz.topview import plot_top_view, support_polygon
from hexopt.viz.view3d import build_view3d, write_view3d

__all__ = [
    "JointLimits",
    "Skeleton",
    "SkeletonModel",
    "TrajectoryData",
    "build_view3d",
    "leg_joint_groups",
    "plot_body_motion",
    "plot_contact_forces",
    "plot_joints",
    "plot_top_view",
    "quaternion_to_rpy",
    "render_animation",
    "save_figure",
    "support_polygon",
    "swing_intervals",
    "trajectory_data",
    "write_view3d",
]
