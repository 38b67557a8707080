"""ROS map_server maps (an image plus a YAML of resolution, origin and thresholds).

In map_server's trinary mode a cell is occupied above ``occupied_thresh``, free below
``free_thresh`` and unknown between them (-1 in the ROS occupancy grid). The simulator cannot
simulate what nobody has seen, so unknown cells are solid here, as for Nav2's planners unless
they are asked to ``allow_unknown``; the world's ``meta.ros_map.unknown_cells`` counts them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from dav.world.grid import OccupancyGrid
from dav.world.model import World, WorldError


def read_ros_map(path: str | Path) -> tuple[OccupancyGrid, int]:
    """Reads a map_server YAML and its image: p = (255 - v) / 255, or v / 255 with
    ``negate: 1``; solid when p > free_thresh (occupied or unknown). Returns the grid and the
    number of unknown cells."""
    occupied, unknown, res, origin = ros_map_cells(path)
    grid = OccupancyGrid(occupied | unknown, res, origin)
    return grid, int(unknown.sum())


def ros_map_cells(path: str | Path) -> tuple[np.ndarray, np.ndarray, float, tuple[float, float]]:
    """(occupied, unknown, resolution, origin) of a map_server map, the masks with row 0 at
    the bottom (the image's row 0 is its top)."""
    path = Path(path)
    try:
        meta = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise WorldError(f"{path}: not valid YAML: {e}") from None
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise WorldError(f"{path}: {key}: missing required key of a map_server map")
    res = meta["resolution"]
    if not isinstance(res, int | float) or res <= 0:
        raise WorldError(f"{path}: resolution: expected a positive number, got {res!r}")
    origin = meta["origin"]
    if not (isinstance(origin, list) and len(origin) == 3):
        raise WorldError(f"{path}: origin: expected [x, y, yaw], got {origin!r}")
    if origin[2] != 0:
        raise WorldError(f"{path}: origin: rotated maps (yaw = {origin[2]}) are not supported")
    image = path.parent / meta["image"]
    try:
        pixels = np.asarray(Image.open(image).convert("L"), dtype=np.float64)
    except (OSError, ValueError) as e:
        raise WorldError(f"{path}: image: cannot read {image}: {e}") from None
    p = pixels / 255.0 if meta.get("negate", 0) else (255.0 - pixels) / 255.0
    occupied_thresh = float(meta.get("occupied_thresh", 0.65))
    free_thresh = float(meta.get("free_thresh", 0.196))
    if not 0 <= free_thresh <= occupied_thresh <= 1:
        raise WorldError(
            f"{path}: free_thresh: expected 0 <= free_thresh ({free_thresh}) <= "
            f"occupied_thresh ({occupied_thresh}) <= 1"
        )
    occupied = p > occupied_thresh
    unknown = ~occupied & (p >= free_thresh)
    origin_xy = (float(origin[0]), float(origin[1]))
    return occupied[::-1].copy(), unknown[::-1].copy(), float(res), origin_xy


def grid_walls(grid: OccupancyGrid) -> list[np.ndarray]:
    """The boundaries between occupied and free cells, merged into maximal straight runs."""
    occ = np.pad(grid.occupied, 1)
    res, (ox, oy) = grid.resolution, grid.origin

    def runs(idx: np.ndarray) -> list[np.ndarray]:
        return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if len(idx) else []

    walls = []
    # Padded rows i, i + 1 are grid rows i - 1, i: their boundary is y = oy + i res.
    for i, row in enumerate(occ[1:, :] != occ[:-1, :]):
        for run in runs(np.flatnonzero(row)):
            y = oy + i * res
            walls.append(np.array([[ox + (run[0] - 1) * res, y], [ox + run[-1] * res, y]]))
    for j, col in enumerate((occ[:, 1:] != occ[:, :-1]).T):
        for run in runs(np.flatnonzero(col)):
            x = ox + j * res
            walls.append(np.array([[x, oy + (run[0] - 1) * res], [x, oy + run[-1] * res]]))
    return walls


def world_from_ros_map(path: str | Path) -> World:
    """A map_server map as a world whose walls are the occupied cells' boundaries.

    World coordinates start at the map's lower-left corner; the map's own origin is kept in
    ``meta["ros_map"]["origin"]`` (world = map - origin).
    """
    grid, unknown = read_ros_map(path)
    ny, nx = grid.shape
    local = OccupancyGrid(grid.occupied, grid.resolution)
    return World(
        name=Path(path).stem,
        size=(nx * grid.resolution, ny * grid.resolution),
        walls=tuple(grid_walls(local)),
        meta={"ros_map": {"origin": list(grid.origin), "unknown_cells": unknown}},
        source=str(path),
    )
