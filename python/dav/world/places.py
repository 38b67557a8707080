"""Starts and goals given in a world's own frame, for worlds that have none of their own.

A world file's frame is the simulator's. A ROS map_server map's is its map frame, the one of
its YAML ``origin`` and the coordinates RViz shows; the simulator puts the map's lower-left
corner at (0, 0), so a point of the map frame is at (x, y) - origin in the simulator. A start
or a goal in an occupied or an unknown cell, or off the map, is refused with the reason.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from dav.world.model import World, WorldError
from dav.world.rosmap import ros_map_cells


def place(world: World, coords, what: str) -> np.ndarray:
    """``coords`` ((x, y) or (x, y, yaw), in the world's own frame) in the simulator's
    coordinates; ``what`` ("start", "goal") names it in errors."""
    c = np.asarray(coords, dtype=np.float64)
    if c.shape not in ((2,), (3,)) or not np.isfinite(c).all():
        raise WorldError(f"{what}: expected finite x,y or x,y,yaw, got {coords}")
    ros = world.meta.get("ros_map")
    where = ", ".join(f"{v:g}" for v in c[:2])
    if ros is not None:
        occupied, unknown, res, origin = ros_map_cells(world.source)
        local = c[:2] - np.asarray(origin)
        i, j = int(math.floor(local[1] / res)), int(math.floor(local[0] / res))
        ny, nx = occupied.shape
        x0, y0 = origin
        if not (0 <= i < ny and 0 <= j < nx):
            raise WorldError(
                f"{what}: ({where}) is off the map, which spans x {x0:g} to {x0 + nx * res:g}, "
                f"y {y0:g} to {y0 + ny * res:g} (the map frame of {world.source})"
            )
        for mask, kind in ((occupied, "occupied"), (unknown, "unknown")):
            if mask[i, j]:
                raise WorldError(f"{what}: ({where}) is in an {kind} cell of {world.source}")
        return np.concatenate([local, c[2:]])
    w, h = world.size
    if not (0 <= c[0] <= w and 0 <= c[1] <= h):
        raise WorldError(f"{what}: ({where}) is outside the world, 0..{w:g} x 0..{h:g}")
    solid = [shapely.Polygon(o.polygon) for o in world.obstacles]
    if solid and shapely.contains_xy(shapely.union_all(solid), c[0], c[1]):
        raise WorldError(f"{what}: ({where}) is inside an obstacle of {world.source}")
    return c
