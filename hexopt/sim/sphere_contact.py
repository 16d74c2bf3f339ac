"""How a sphere foot meets the terrain where the plan put a point foot.

The trajectory NLP (and the verifier) model each foot as its frame origin resting on the
bilinear surface, pushed along the surface normal at that point. The real foot is a sphere of
radius ``r`` whose centre sits at a fixed offset from that origin. On flat ground the two
agree; on curved ground the sphere placed by the plan can cut into the terrain next to the
foothold (a concave spot: a dip, the foot of a bump or of a step) or rest on a point whose
normal differs from the bilinear one. This module measures both for a planned trajectory:

- **penetration** [m]: ``r − distance(sphere centre, surface)`` when positive: how far the
  planned sphere cuts into the terrain (MuJoCo pushes it out, i.e. moves the foot);
- **normal error** [rad]: angle between the plan's contact normal (bilinear normal at the
  foothold) and the sphere's (from its closest surface point to its centre);
- **cone excess**: planned stance forces outside the friction cone about the sphere's normal.

The surface is sampled on a local grid (:data:`SAMPLE_STEP`) around each sphere.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.io.trajectory_file import Trajectory
from hexopt.sim.model import sphere_centre_in_foot
from hexopt.terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

SAMPLE_STEP = 0.002  # [m] spacing of the surface samples around a sphere
BATCH = 200  # spheres searched at once
STRIDE = 5  # dense samples between two measured ones


@dataclass(frozen=True)
class SphereContactReport:
    """The sphere foot against the plan's point foot, over every planned stance sample.

    Attributes:
        penetration: ``[n, nf]`` penetration of the planned sphere [m] (0 when clear; nan in
            swing).
        normal_error: ``[n, nf]`` angle between the plan's and the sphere's normal [rad].
        cone_excess: ``[n, nf]`` tangential / normal force about the sphere's normal, minus μ
            (positive: the planned force would slide the real foot).

    """

    penetration: NDArray[np.float64]
    normal_error: NDArray[np.float64]
    cone_excess: NDArray[np.float64]

    def to_dict(self) -> dict[str, float]:
        """Maxima and 95th percentiles, for ``replay.json``."""
        out: dict[str, float] = {}
        for name in ("penetration", "normal_error"):
            values = getattr(self, name)
            finite = values[np.isfinite(values)]
            out[f"sphere_{name}_max"] = float(finite.max(initial=0.0))
            out[f"sphere_{name}_p95"] = float(np.percentile(finite, 95)) if finite.size else 0.0
        excess = self.cone_excess[np.isfinite(self.cone_excess)]
        out["sphere_cone_violation_fraction"] = float(np.mean(excess > 0)) if excess.size else 0.0
        return out


def closest_surface_points(
    terrain: HeightMap, centres: NDArray[np.float64], radius: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Closest points of the bilinear surface to ``centres`` ``[m, 3]`` and their distances.

    Meant for spheres that touch or cut the surface (a centre within ``radius`` of it): the
    closest point then lies within ``radius`` of the centre horizontally.

    The surface within ``radius`` (horizontally) of each centre is searched on a
    :data:`SAMPLE_STEP` grid, then twice more on grids ten times finer around the best sample
    (closest point found to about 2 µm).
    """
    x0, x1, y0, y1 = terrain.extent
    points = np.empty((len(centres), 3))
    distance = np.empty(len(centres))
    passes = [(radius, SAMPLE_STEP), (SAMPLE_STEP, SAMPLE_STEP / 10)]
    passes.append((SAMPLE_STEP / 10, SAMPLE_STEP / 100))
    for lo in range(0, len(centres), BATCH):
        centre = centres[lo : lo + BATCH]
        best = centre[:, :2]
        for reach, step in passes:
            offsets = np.arange(-reach, reach + 1e-12, step)
            du, dv = (a.ravel() for a in np.meshgrid(offsets, offsets))
            x = np.clip(best[:, :1] + du, x0, x1)
            y = np.clip(best[:, 1:2] + dv, y0, y1)
            surface = np.stack([x, y, terrain.height(x, y)], axis=-1)
            d = np.linalg.norm(surface - centre[:, None, :], axis=-1)
            j = np.argmin(d, axis=1)
            rows = np.arange(len(centre))
            best = surface[rows, j, :2]
            points[lo : lo + BATCH] = surface[rows, j]
            distance[lo : lo + BATCH] = d[rows, j]
    return points, distance


def sphere_contact_report(
    trajectory: Trajectory, robot: Robot, stride: int = STRIDE
) -> SphereContactReport:
    """Measure the planned spheres against the terrain at every ``stride``-th dense sample."""
    dense = trajectory.dense
    terrain = trajectory.terrain
    model, data = robot.model, robot.data()
    frames = robot.foot_frame_ids
    offsets = [sphere_centre_in_foot(robot, f) for f in frames]
    n, nf = dense.contact.shape
    penetration = np.full((n, nf), np.nan)
    normal_error = np.full((n, nf), np.nan)
    cone_excess = np.full((n, nf), np.nan)
    centres = np.zeros((n, nf, 3))
    for k in range(0, n, stride):
        pin.framesForwardKinematics(model, data, dense.q[k])
        for i, (f, d) in enumerate(zip(frames, offsets)):
            centres[k, i] = data.oMf[f].act(d)
    sampled = np.zeros_like(dense.contact)
    sampled[::stride] = dense.contact[::stride]
    stance = np.argwhere(sampled)
    if len(stance) == 0:
        return SphereContactReport(penetration, normal_error, cone_excess)
    c = centres[stance[:, 0], stance[:, 1]]
    points, distance = closest_surface_points(terrain, c, robot.foot_radius)
    sphere_normal = (c - points) / np.maximum(distance, 1e-12)[:, None]
    holds = dense.footholds[stance[:, 0], stance[:, 1]]
    plan_normal = terrain.normal(holds[:, 0], holds[:, 1])
    cosine = np.clip(np.sum(sphere_normal * plan_normal, axis=1), -1.0, 1.0)
    force = dense.forces[stance[:, 0], stance[:, 1]]
    normal_force = np.sum(force * sphere_normal, axis=1)
    tangential = np.linalg.norm(force - normal_force[:, None] * sphere_normal, axis=1)
    ratio = tangential / np.maximum(normal_force, 1e-9)
    rows, cols = stance[:, 0], stance[:, 1]
    penetration[rows, cols] = np.maximum(robot.foot_radius - distance, 0.0)
    normal_error[rows, cols] = np.arccos(cosine)
    cone_excess[rows, cols] = np.where(normal_force > 0, ratio - trajectory.mu, np.inf)
    return SphereContactReport(penetration, normal_error, cone_excess)
