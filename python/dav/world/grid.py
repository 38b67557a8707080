"""Occupancy grids: a world rasterised at a resolution (the thesis uses 10 cm and 5 cm)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from dav.world.model import World


@dataclass(frozen=True)
class OccupancyGrid:
    """``occupied[row, col]`` covers x in origin_x + [col, col + 1) * resolution, likewise y
    by rows (row 0 at the bottom, as in a ROS map)."""

    occupied: np.ndarray  # bool (ny, nx)
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape

    def cell_of(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) of points (..., 2); may lie outside the grid."""
        xy = np.asarray(xy, dtype=np.float64)
        col = np.floor((xy[..., 0] - self.origin[0]) / self.resolution).astype(int)
        row = np.floor((xy[..., 1] - self.origin[1]) / self.resolution).astype(int)
        return row, col

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        ny, nx = self.shape
        xs = self.origin[0] + (np.arange(nx) + 0.5) * self.resolution
        ys = self.origin[1] + (np.arange(ny) + 0.5) * self.resolution
        return xs, ys


def _mark_segments(occ: np.ndarray, segs: np.ndarray, res: float, origin) -> None:
    """Marks every cell a segment passes through (dense sampling at a quarter cell)."""
    for x0, y0, x1, y1 in segs:
        n = int(np.ceil(np.hypot(x1 - x0, y1 - y0) / (0.25 * res))) + 1
        t = np.linspace(0.0, 1.0, n)
        col = np.floor((x0 + t * (x1 - x0) - origin[0]) / res).astype(int)
        row = np.floor((y0 + t * (y1 - y0) - origin[1]) / res).astype(int)
        # A wall on the far edge of the map belongs to the last cell.
        col[col == occ.shape[1]] -= 1
        row[row == occ.shape[0]] -= 1
        ok = (row >= 0) & (row < occ.shape[0]) & (col >= 0) & (col < occ.shape[1])
        occ[row[ok], col[ok]] = True


def rasterise(world: World, resolution: float, *, unknown: bool = False) -> OccupancyGrid:
    """The world's walls and obstacles as an occupancy grid covering ``world.size``.

    ``unknown=False`` gives the robot's prior map (obstacles marked ``known: false`` left out);
    ``unknown=True`` the true world. A cell is occupied when an obstacle covers its centre or
    any wall or obstacle edge passes through it, so thin walls are never lost.
    """
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be a positive length in metres, got {resolution}")
    nx = int(np.ceil(world.size[0] / resolution))
    ny = int(np.ceil(world.size[1] / resolution))
    occ = np.zeros((ny, nx), dtype=bool)
    grid = OccupancyGrid(occ, float(resolution))
    xs, ys = grid.centres()
    X, Y = np.meshgrid(xs, ys)
    for ob in world.obstacles:
        if not (ob.known or unknown):
            continue
        lo, hi = ob.polygon.min(axis=0), ob.polygon.max(axis=0)
        r0, c0 = grid.cell_of(lo)
        r1, c1 = grid.cell_of(hi)
        r0, c0 = max(r0, 0), max(c0, 0)
        r1, c1 = min(r1, ny - 1), min(c1, nx - 1)
        if r0 > r1 or c0 > c1:
            continue
        block = shapely.contains_xy(
            shapely.Polygon(ob.polygon), X[r0 : r1 + 1, c0 : c1 + 1], Y[r0 : r1 + 1, c0 : c1 + 1]
        )
        occ[r0 : r1 + 1, c0 : c1 + 1] |= block
    _mark_segments(occ, world.segments(unknown=unknown), resolution, grid.origin)
    return grid
