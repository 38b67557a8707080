"""The path planner of thesis 5.3.3-5.3.4: planned headings on an occupancy grid.

The cost of a path (eqs. 5.9, 5.12, 5.13) is

    alpha sum c(s_n) + beta sum dist(s_n, s_n+1) + gamma sum |turn_n| + delta sum V(s_n),

with c(x) in [0, 1] the occupancy, V(x) the number of occupied cells within ``repulse_radius``
(the repulsive term) and the turning measured in radians between consecutive steps. The printed
curvature term, |theta_n-1 + theta_n+1 - 2 theta_n|, is the change of turning along the heading
sequence; it leaves a path that keeps turning the same way uncharged, so we charge the turning
itself (the discrete curvature), searching over (cell, direction) states. Occupied cells are
never entered (eq. 5.9 alone would let a path through a wall at cost 1 a cell). The search
(Dijkstra, in the Rust core) gives k(x) and b(x) for the whole grid; when the laser shows the
planned path obstructed, Algorithm 1 re-plans inside the laser envelope only.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.signal import fftconvolve

from dav import _core
from dav.geometry import relative, wrap
from dav.world.grid import OccupancyGrid

HEADINGS = np.arange(8) * (math.pi / 4)  # E, NE, N, NW, W, SW, S, SE (Fig. 5.5)


@dataclass(frozen=True)
class CostWeights:
    """alpha, beta, gamma, delta of eqs. 5.12-5.13; beta per metre, gamma per radian."""

    alpha: float = 1.0
    beta: float = 1.0
    gamma: float = 0.0
    delta: float = 0.0
    repulse_radius: float = 1.0  # T of V(x), metres

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "gamma", "delta", "repulse_radius"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"CostWeights.{name} must be finite and >= 0, got {v}")


def disk(radius_cells: float) -> np.ndarray:
    """The (row, col) offsets of the cells whose centres lie within the radius of a cell's,
    the cell's own included; none below one cell (no neighbour's centre is that near)."""
    r = int(math.floor(radius_cells))
    if r < 1:
        return np.empty((0, 2), dtype=np.intp)
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    inside = (xx**2 + yy**2) <= radius_cells**2
    return np.column_stack([yy[inside], xx[inside]])


def repulsion(occupied: np.ndarray, radius_cells: float) -> np.ndarray:
    """V(x): the occupied cells within the radius of each cell (eq. 5.13)."""
    offsets = disk(radius_cells)
    if not len(offsets):
        return np.zeros(occupied.shape)
    r = int(math.floor(radius_cells))
    kernel = np.zeros((2 * r + 1, 2 * r + 1))
    kernel[offsets[:, 0] + r, offsets[:, 1] + r] = 1.0
    return np.rint(fftconvolve(occupied.astype(np.float64), kernel, mode="same"))


def stamped(shape, rows: np.ndarray, cols: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """How many of the cells (rows, cols) have each cell of the grid within ``offsets`` of
    them: :func:`repulsion` of those cells alone, by counting (exact, and cheap for a few)."""
    rr = rows[:, None] + offsets[:, 0]
    cc = cols[:, None] + offsets[:, 1]
    ok = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
    flat = rr[ok] * shape[1] + cc[ok]
    return np.bincount(flat, minlength=shape[0] * shape[1]).reshape(shape)


def inflated(occupied: np.ndarray, radius_cells: float) -> np.ndarray:
    """The cells within ``radius_cells`` of an occupied cell (centre to centre), occupied ones
    included: where the centre of a robot of that radius cannot be."""
    if radius_cells < 1:  # no neighbour's centre is that near
        return occupied
    return repulsion(occupied, radius_cells) > 0


class GridPlanner:
    """Plans toward a goal on a copy of ``grid`` that it updates from laser scans.

    ``inflation`` (metres) plans for the centre of a robot of that radius, as move_base's
    costmap does with the robot's inscribed radius: cells nearer than it to an occupied cell
    are never entered, so that no plan leads through a gap the body cannot pass. 0 plans for
    a point, the thesis's planner (its costs, not its cells, keep the path off obstacles)."""

    def __init__(
        self, grid: OccupancyGrid, weights: CostWeights | None = None, *, inflation: float = 0.0
    ):
        if not (math.isfinite(inflation) and inflation >= 0):
            raise ValueError(f"inflation must be a length >= 0 in metres, got {inflation}")
        self.grid = OccupancyGrid(grid.occupied.copy(), grid.resolution, grid.origin)
        self.weights = weights or CostWeights()
        self.inflation = inflation
        res, occupied = grid.resolution, self.grid.occupied
        # V(x) and the cells never entered, kept for the laser's new cells to add to
        self._repulse = disk(self.weights.repulse_radius / res) if self.weights.delta > 0 else None
        self._repelled = (
            repulsion(occupied, self.weights.repulse_radius / res) if self.weights.delta > 0 else 0
        )
        self._inflate = disk(self.inflation / res)
        self.blocked = np.array(inflated(occupied, self.inflation / res), order="C")  # a copy
        self.core = _core.GridPlannerCore(
            self.cell_costs(), self.blocked, self.weights.beta * res, self.weights.gamma
        )
        self.goal: tuple[int, int] | None = None

    def cell_costs(self) -> np.ndarray:
        """c(x) + delta V(x) of eq. 5.13 for every cell (``blocked``: the cells never entered)."""
        w = self.weights
        cost = w.alpha * self.grid.occupied.astype(np.float64) + w.delta * self._repelled
        return np.ascontiguousarray(cost)

    def _occupy(self, rows: np.ndarray, cols: np.ndarray) -> None:
        """Marks free cells occupied and updates the costs around them only: V(x) counts, and
        the cells never entered are a union, so each new cell adds its disk to both (what
        :meth:`__init__` would give, without convolving the whole grid at every scan)."""
        shape = self.grid.shape
        rows, cols = np.divmod(np.unique(rows * shape[1] + cols), shape[1])  # once each
        self.grid.occupied[rows, cols] = True
        if self._repulse is not None:
            self._repelled += stamped(shape, rows, cols, self._repulse)
        self.blocked[rows, cols] = True
        if len(self._inflate):
            self.blocked |= stamped(shape, rows, cols, self._inflate) > 0
        self.core.update(self.cell_costs(), self.blocked)

    def cell(self, xy) -> tuple[int, int]:
        row, col = self.grid.cell_of(np.asarray(xy, dtype=np.float64)[:2])
        ny, nx = self.grid.shape
        if not (0 <= row < ny and 0 <= col < nx):
            raise ValueError(f"point {tuple(np.round(xy[:2], 3))} lies outside the grid")
        return int(row), int(col)

    def centre(self, cells) -> np.ndarray:
        cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        res, (ox, oy) = self.grid.resolution, self.grid.origin
        return np.column_stack([ox + (cells[:, 1] + 0.5) * res, oy + (cells[:, 0] + 0.5) * res])

    def plan(self, goal_xy) -> None:
        """Full-grid plan toward the goal (k(x), b(x) everywhere)."""
        self.goal = self.cell(goal_xy)
        self.core.plan(*self.goal)

    def _facing(self, pose) -> int | None:
        if self.weights.gamma == 0:
            return None
        return int(round(wrap(pose[2]) / (math.pi / 4))) % 8

    def heading(self, pose) -> float | None:
        """The planned heading at the robot's cell (world frame, radians), None if the goal
        cannot be reached from there. From a cell the inflation blocks (the body has come
        nearer an obstacle than the plan allows), the way out: see :meth:`way_out`."""
        cell = self.cell(pose)
        d = self.core.heading(*cell, self._facing(pose))
        if d >= 0:
            return float(HEADINGS[d])
        return self.way_out(pose) if self.blocked[cell] else None

    def way_out(self, pose) -> float | None:
        """The bearing (world frame) from the pose to the cell in sight (no occupied cell on the
        straight way), within the inflation radius and a cell more, whose cost to go plus beta
        times the distance to it is least; None when no such cell reaches the goal. A plan
        never enters a blocked cell, so a robot inside one would otherwise have no heading."""
        res = self.grid.resolution
        r = int(math.ceil(self.inflation / res)) + 1
        row, col = self.cell(pose)
        ny, nx = self.grid.shape
        r0, r1 = max(row - r, 0), min(row + r + 1, ny)
        c0, c1 = max(col - r, 0), min(col + r + 1, nx)
        k = self.cost_to_go()[r0:r1, c0:c1]
        centres = self.centre(np.indices(k.shape).reshape(2, -1).T + (r0, c0))
        here = np.asarray(pose[:2], dtype=np.float64)
        offsets = centres - here
        total = k.ravel() + self.weights.beta * np.hypot(offsets[:, 0], offsets[:, 1])
        # only cells in sight: the straight way to one crosses no occupied cell
        along = here + np.linspace(0.0, 1.0, 2 * r + 2)[:, None, None] * offsets
        rows, cols = self.grid.cell_of(along.reshape(-1, 2))
        rows, cols = np.clip(rows, 0, ny - 1), np.clip(cols, 0, nx - 1)
        hidden = self.grid.occupied[rows, cols].reshape(along.shape[:2]).any(axis=0)
        total[hidden] = np.inf
        if not np.isfinite(total).any():
            return None
        dx, dy = offsets[int(np.argmin(total))]
        return math.atan2(dy, dx)

    def path(self, pose, max_cells: int = 100_000) -> np.ndarray:
        """The planned path from the pose as cell centres (N, 2), empty if none."""
        cells = self.core.path(*self.cell(pose), self._facing(pose), max_cells)
        return self.centre(cells) if cells else np.empty((0, 2))

    def cost_to_go(self) -> np.ndarray:
        return self.core.cost_to_go()

    # -- what the laser shows ------------------------------------------------------------------

    def observe(self, pose, ranges: np.ndarray, bearings: np.ndarray, max_range: float) -> int:
        """Marks the cells where the laser hit something as occupied; returns how many were
        new. The costs are refreshed (the plan is kept until re-planned)."""
        hit = ranges < max_range
        a = pose[2] + bearings[hit]
        pts = np.column_stack(
            [pose[0] + ranges[hit] * np.cos(a), pose[1] + ranges[hit] * np.sin(a)]
        )
        rows, cols = self.grid.cell_of(pts)
        ny, nx = self.grid.shape
        ok = (rows >= 0) & (rows < ny) & (cols >= 0) & (cols < nx)
        rows, cols = rows[ok], cols[ok]
        new = ~self.grid.occupied[rows, cols]
        if self.goal is not None:
            new &= ~((rows == self.goal[0]) & (cols == self.goal[1]))
        count = int(np.count_nonzero(new))
        if count:
            self._occupy(rows[new], cols[new])
        return count

    def envelope(self, pose, ranges: np.ndarray, bearings: np.ndarray, scope: float) -> np.ndarray:
        """L(x): the free cells the laser sees, no farther than ``scope``: a cell is in when its
        centre lies within the field of view and nearer than the range of its nearest beam."""
        r = np.minimum(ranges, scope)
        reach = float(r.max())
        ny, nx = self.grid.shape
        (r0, c0), (r1, c1) = (
            self.grid.cell_of(np.asarray(pose[:2]) - reach),
            self.grid.cell_of(np.asarray(pose[:2]) + reach),
        )
        r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1, ny - 1), min(c1, nx - 1)
        inside = np.zeros(self.grid.shape, dtype=bool)
        if r0 > r1 or c0 > c1:
            return inside
        res, (ox, oy) = self.grid.resolution, self.grid.origin
        xs = ox + (np.arange(c0, c1 + 1) + 0.5) * res - pose[0]
        ys = oy + (np.arange(r0, r1 + 1) + 0.5) * res - pose[1]
        dx, dy = np.meshgrid(xs, ys)
        rel = relative(np.arctan2(dy, dx), pose[2])
        step = (bearings[-1] - bearings[0]) / (len(bearings) - 1)
        beam = np.clip(np.rint((rel - bearings[0]) / step).astype(int), 0, len(bearings) - 1)
        seen = (np.abs(rel - bearings[beam]) <= step / 2 + 1e-12) & (np.hypot(dx, dy) <= r[beam])
        inside[r0 : r1 + 1, c0 : c1 + 1] = seen & ~self.grid.occupied[r0 : r1 + 1, c0 : c1 + 1]
        row, col = self.cell(pose)
        inside[row, col] = not self.grid.occupied[row, col]
        return inside

    def obstructed(self, pose, scope: float) -> bool:
        """Is the planned path blocked within ``scope`` metres: does it stop at a cell now
        occupied before reaching the goal, or does no path leave the robot's cell?"""
        max_cells = int(4 * scope / self.grid.resolution) + 2
        cells = self.core.path(*self.cell(pose), self._facing(pose), max_cells)
        if not cells:
            return True
        if tuple(cells[-1]) == self.goal or len(cells) == max_cells:
            return False
        end = self.centre(cells[-1:])[0]
        return bool(np.hypot(*(end - np.asarray(pose[:2]))) <= scope)

    def replan(self, pose, ranges: np.ndarray, bearings: np.ndarray, scope: float) -> None:
        """Algorithm 1: new k and b inside the laser envelope, from k on its boundary. Where
        that leaves the robot no way (every boundary state's plan runs through what the laser
        has seen since, as when a map built from the laser fills in), the whole grid is
        re-planned: Algorithm 1 has nothing to start from there."""
        self.core.replan(np.ascontiguousarray(self.envelope(pose, ranges, bearings, scope)))
        if self.heading(pose) is None:
            self.core.plan(*self.goal)


class HeadingSmoother:
    """The circular mean of the last ``n`` planned headings (thesis 5.5.3 uses 10)."""

    def __init__(self, n: int = 10):
        self.recent: deque[float] = deque(maxlen=n)

    def __call__(self, heading: float) -> float:
        self.recent.append(heading)
        return math.atan2(
            sum(math.sin(h) for h in self.recent), sum(math.cos(h) for h in self.recent)
        )
