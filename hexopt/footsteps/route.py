"""A coarse body route around ground the robot cannot stand over, to guide the search.

The beam search ranks states by their distance to the goal, so on its own it walks straight at
the goal and gives up when the straight way is blocked (a trench with a bridge to one side, a
wall of bad ground). Before the search, a **passability map** marks where the body may stand: at
body position ``b`` facing each of the ``HEADINGS`` yaws, every leg's nominal foothold has a
safe cell (a cell that may be stepped on) within half that leg's longest step
(:mod:`hexopt.footsteps.step_length`): a leg can always reach ground that close. If the straight
segment from the start to the goal stays on cells passable facing along it (the body walks
forwards; a hexapod may stand across a trench it cannot walk over), there is no route and the
search is exactly the straight one. Otherwise Dijkstra's algorithm (8-connected grid of
``ROUTE_CELL`` cells, scipy) finds the shortest passable path to the goal, shortened to the
waypoints that see each other (line of sight on the passability map). The search then measures
each state's distance to go as ``min_k |b − P_k| + L_k`` over the waypoints ``P_k`` visible from
``b`` (``L_k``: route length from ``P_k`` to the goal) and walks and turns toward the minimising
waypoint. If no passable path exists the route is dropped and the search fails with its usual
report.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hexopt.footsteps.candidates import shifted
from hexopt.terrain.heightmap import HeightMap

#: Body yaws [rad] tried when deciding whether the body may stand at a cell.
HEADINGS = tuple(np.linspace(-np.pi, np.pi, 8, endpoint=False))

#: Cell size [m] of the route grid (coarser than the height map: the route only guides).
ROUTE_CELL = 0.02

#: Cell size [m] of the table of waypoints in line of sight.
VISIBILITY_CELL = 0.04


@dataclass(frozen=True, eq=False)
class Route:
    """A passable route to the goal and the passability map it was found on.

    Attributes:
        passable: ``[headings, ny, nx]`` (height-map grid) True where the body may stand
            facing each of :data:`HEADINGS`.
        waypoints: ``[n, 2]`` world positions [m] along the route; the last is the goal.
        remaining: ``[n]`` route length [m] from each waypoint to the goal.
        origin: World ``(x, y)`` [m] of cell (0, 0) of ``passable`` and ``to_go``.
        resolution: Cell size [m] of ``passable``.
        to_go: ``[my, mx]`` route distance [m] from each cell of the coarse grid to the goal
            (Dijkstra; inf where no passable path leads).
        cell: Cell size [m] of ``to_go``.
        visible: ``[my, mx, n]`` whether each waypoint is in line of sight from each coarse
            cell (computed once, so guiding a state is a look-up).

    """

    passable: NDArray[np.bool_]
    waypoints: NDArray[np.float64]
    remaining: NDArray[np.float64]
    origin: NDArray[np.float64]
    resolution: float
    to_go: NDArray[np.float64]
    cell: float
    visible: NDArray[np.bool_]

    def guide(self, xy: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Distance to go [m] and walking direction (unit ``[B, 2]``) of body positions.

        Args:
            xy: ``[B, 2]`` body positions [m].

        Returns:
            ``(dist [B], direction [B, 2])``: via the best waypoint in line of sight; where
            none is, the coarse grid's distance to go and its steepest descent; where that is
            infinite too, straight to the goal, plus the whole route's length (worse than any
            state on the route).
        """
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        gaps = self.waypoints[None, :, :] - xy[:, None, :]  # [B, n, 2]
        total = np.linalg.norm(gaps, axis=-1) + self.remaining[None, :]
        total = np.where(self._visible(xy), total, np.inf)
        best = np.argmin(total, axis=1)
        rows = np.arange(len(xy))
        dist = total[rows, best]
        direction = gaps[rows, best]
        grid_dist, descent = self._descent(xy)
        use_grid = grid_dist < dist
        dist = np.where(use_grid, grid_dist, dist)
        direction = np.where(use_grid[:, None], descent, direction)
        lost = ~np.isfinite(dist)
        to_goal = self.waypoints[-1] - xy
        dist = np.where(lost, np.linalg.norm(to_goal, axis=1) + self.remaining[0], dist)
        direction = np.where(lost[:, None], to_goal, direction)
        norm = np.linalg.norm(direction, axis=1, keepdims=True)
        return dist, direction / np.maximum(norm, 1e-9)

    def _cells(self, xy: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Nearest coarse cells ``(iy, ix)`` of positions ``[B, 2]`` [m] (clipped to the grid)."""
        my, mx = self.to_go.shape
        ix = np.clip(np.rint((xy[:, 0] - self.origin[0]) / self.cell), 0, mx - 1).astype(int)
        iy = np.clip(np.rint((xy[:, 1] - self.origin[1]) / self.cell), 0, my - 1).astype(int)
        return iy, ix

    def _descent(self, xy: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Coarse-grid distance to go ``[B]`` and the direction ``[B, 2]`` to its lowest cell.

        The lowest of the 8 neighbours and the cell itself (zero direction if that is it).
        """
        my, mx = self.to_go.shape
        iy, ix = self._cells(xy)
        offsets = np.array([(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
        ny_ = np.clip(iy[:, None] + offsets[None, :, 0], 0, my - 1)
        nx_ = np.clip(ix[:, None] + offsets[None, :, 1], 0, mx - 1)
        around = self.to_go[ny_, nx_]  # [B, 9]
        low = np.argmin(around, axis=1)
        direction = offsets[low][:, ::-1].astype(float)
        return self.to_go[iy, ix], direction

    def _visible(self, xy: NDArray[np.float64]) -> NDArray[np.bool_]:
        """``[B, n]`` whether each waypoint is in line of sight from each position's cell."""
        iy, ix = self._cells(xy)
        return self.visible[iy, ix]


def segments_passable(
    passable: NDArray[np.bool_],
    origin: NDArray[np.float64],
    resolution: float,
    a: NDArray[np.float64],
    b: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """``[A, B]`` whether the body may walk from ``a[i]`` to ``b[j]`` [m] on ``passable``.

    Every cell under the segment is passable (``passable [headings, ny, nx]``) facing along
    it, or every cell facing against it.
    """
    delta = b[None, :, :] - a[:, None, :]
    span = np.linalg.norm(delta, axis=-1).max(initial=0.0)
    forward = heading_index(delta)[..., None]
    backward = (forward + len(HEADINGS) // 2) % len(HEADINGS)
    s = np.linspace(0.0, 1.0, max(2, int(np.ceil(span / resolution)) + 1))
    pts = a[:, None, None, :] + s[None, None, :, None] * (b[None, :, None, :] - a[:, None, None, :])
    ny, nx = passable.shape[1:]
    ix = np.clip(np.rint((pts[..., 0] - origin[0]) / resolution), 0, nx - 1).astype(np.int64)
    iy = np.clip(np.rint((pts[..., 1] - origin[1]) / resolution), 0, ny - 1).astype(np.int64)
    return passable[forward, iy, ix].all(axis=-1) | passable[backward, iy, ix].all(axis=-1)


def passability(
    terrain: HeightMap,
    safe: NDArray[np.bool_],
    nominal_xy: NDArray[np.float64],
    radii: NDArray[np.float64],
) -> NDArray[np.bool_]:
    """``[len(HEADINGS), ny, nx]`` where the body may stand facing each of :data:`HEADINGS`.

    Args:
        terrain: The height map (grid).
        safe: ``[ny, nx]`` cells a foot may be placed on.
        nominal_xy: ``[n_legs, 2]`` nominal footholds in the base frame [m].
        radii: ``[n_legs]`` how far [m] each leg may reach for a safe cell.

    """
    res = terrain.resolution
    if not safe.any():
        return np.zeros((len(HEADINGS), *terrain.shape), bool)
    gap = ndimage.distance_transform_edt(~safe) * res  # distance [m] to the nearest safe cell
    near = [gap <= r + 1e-9 for r in np.asarray(radii, dtype=float)]
    out = np.ones((len(HEADINGS), *terrain.shape), bool)
    for h, yaw in enumerate(HEADINGS):
        c, s = np.cos(yaw), np.sin(yaw)
        for leg, (x, y) in enumerate(np.asarray(nominal_xy, dtype=float)):
            dx, dy = c * x - s * y, s * x + c * y
            out[h] &= shifted(near[leg], int(round(dy / res)), int(round(dx / res)), 0.0) > 0.5
    return out


def heading_index(delta: NDArray[np.float64]) -> NDArray[np.int64]:
    """Index of the :data:`HEADINGS` entry nearest the direction of each ``delta [..., 2]``."""
    angle = np.arctan2(delta[..., 1], delta[..., 0])
    step = 2 * np.pi / len(HEADINGS)
    return np.rint((angle - HEADINGS[0]) / step).astype(np.int64) % len(HEADINGS)


def find_route(
    terrain: HeightMap,
    passable: NDArray[np.bool_],
    start: tuple[float, float],
    goal: tuple[float, float],
) -> Route | None:
    """The passable route from ``start`` to ``goal`` [m], or None.

    None when the straight segment is passable (no route needed), when the start or goal
    cell is not passable, or when no passable path joins them.
    """
    res = terrain.resolution
    origin = np.asarray(terrain.origin, dtype=float)
    a, b = np.array([start], dtype=float), np.array([goal], dtype=float)
    if segments_passable(passable, origin, res, a, b)[0, 0]:
        return None
    step = max(1, int(round(ROUTE_CELL / res)))
    coarse = passable[:, ::step, ::step]
    ny, nx = coarse.shape[1:]
    cell = res * step

    def index(p: tuple[float, float]) -> int:
        ix = int(np.clip(round((p[0] - origin[0]) / cell), 0, nx - 1))
        iy = int(np.clip(round((p[1] - origin[1]) / cell), 0, ny - 1))
        return iy * nx + ix

    source, target = index(goal), index(start)
    standing = coarse.any(axis=0)
    if not standing.flat[source] or not standing.flat[target]:
        return None
    graph = _grid_graph(coarse, cell)
    dist, pred = dijkstra(graph, indices=source, return_predecessors=True)
    if not np.isfinite(dist[target]):
        return None
    path = [target]
    while path[-1] != source:
        path.append(int(pred[path[-1]]))
    iy, ix = np.divmod(np.array(path), nx)
    points = np.column_stack([origin[0] + cell * ix, origin[1] + cell * iy])
    points[0], points[-1] = a[0], b[0]
    waypoints = _shortcut(points, passable, origin, res)[1:]  # the start is not a waypoint
    legs = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    remaining = np.concatenate([np.cumsum(legs[::-1])[::-1], [0.0]])
    visible = _visibility(passable, origin, res, waypoints, (ny, nx), cell)
    to_go = dist.reshape(ny, nx)
    return Route(passable, waypoints, remaining, origin, res, to_go, cell, visible)


def _visibility(
    passable: NDArray[np.bool_],
    origin: NDArray[np.float64],
    res: float,
    waypoints: NDArray[np.float64],
    shape: tuple[int, int],
    cell: float,
) -> NDArray[np.bool_]:
    """``[*shape, n]`` line of sight from each coarse cell to each waypoint.

    Computed on a ``VISIBILITY_CELL`` grid and spread to the ``cell`` grid (nearest).
    """
    my, mx = shape
    k = max(1, int(round(VISIBILITY_CELL / cell)))
    sy, sx = -(-my // k), -(-mx // k)
    xs, ys = origin[0] + k * cell * np.arange(sx), origin[1] + k * cell * np.arange(sy)
    centres = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    chunks = np.array_split(centres, max(1, len(centres) // 500))
    seen = np.concatenate([segments_passable(passable, origin, res, c, waypoints) for c in chunks])
    seen = seen.reshape(sy, sx, len(waypoints))
    iy = np.minimum(np.rint(np.arange(my) / k).astype(int), sy - 1)
    ix = np.minimum(np.rint(np.arange(mx) / k).astype(int), sx - 1)
    return seen[iy[:, None], ix[None, :]]


def _shortcut(
    points: NDArray[np.float64], passable: NDArray[np.bool_], origin: NDArray, res: float
) -> NDArray[np.float64]:
    """Keep the points of a path from which the next kept one is in line of sight."""
    kept, i = [0], 0
    while i < len(points) - 1:
        seen = segments_passable(passable, origin, res, points[i : i + 1], points[i + 1 :])[0]
        j = i + 1 + int(np.flatnonzero(seen).max()) if seen.any() else i + 1
        kept.append(j)
        i = j
    return points[kept]


def _grid_graph(passable: NDArray[np.bool_], cell: float) -> coo_matrix:
    """8-connected graph of the cells, an edge where the body may walk along it [m].

    ``passable [headings, ny, nx]``: an edge joins two cells where both are passable facing
    along the edge (or against it).
    """
    ny, nx = passable.shape[1:]
    ids = np.arange(ny * nx).reshape(ny, nx)
    rows, cols, weights = [], [], []
    half = len(HEADINGS) // 2
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = ids[: ny - dy, max(0, -dx) : nx - max(0, dx)].ravel()
        b = ids[dy:, max(0, dx) : nx - max(0, -dx)].ravel()
        h = int(heading_index(np.array([dx, dy], dtype=float)))
        ok = np.zeros(len(a), bool)
        for k in (h, (h + half) % len(HEADINGS)):
            mask = passable[k].ravel()
            ok |= mask[a] & mask[b]
        rows += [a[ok], b[ok]]
        cols += [b[ok], a[ok]]
        weights += [np.full(2 * int(ok.sum()), cell * np.hypot(dx, dy))]
    r, c = np.concatenate(rows), np.concatenate(cols)
    return coo_matrix((np.concatenate(weights), (r, c)), shape=(ny * nx, ny * nx)).tocsr()
