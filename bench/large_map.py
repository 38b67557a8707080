"""A building-sized ROS map: what loading it, the laser and the planner cost (issue 13.6).

A synthetic floor of 1,000 x 1,700 cells at 3 cm (30 m x 51 m; real building maps are this
large, the thesis's worlds are not): rooms 6 m wide with doors on both sides of a 3 m
corridor, furniture as random boxes, walls as ragged as a mapped wall (a third of the free
cells along them read occupied: tens of thousands of wall segments), an offset origin. The
budget of what runs every cycle is the 10 Hz mental cycle's 100 ms.

    python bench/large_map.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from _report import report
from PIL import Image

from dav.nav import presets
from dav.world import load_world
from dav.world.places import place
from dav.world.sim import Simulator

RES, ROWS, COLS = 0.03, 1000, 1700


def building(rng: np.random.Generator) -> np.ndarray:
    """Free 254, occupied 0, as map_saver writes; row 0 is the map's top."""
    free = np.ones((ROWS, COLS), dtype=bool)
    wall = int(round(0.15 / RES))
    free[:wall], free[-wall:], free[:, :wall], free[:, -wall:] = False, False, False, False
    mid0, mid1 = int(13.5 / RES), int(16.5 / RES)  # the corridor: y 13.5 .. 16.5 m
    for y in (mid0, mid1):
        free[y - wall // 2 : y + wall // 2 + 1] = False
    for x in np.arange(6.0, 51.0, 6.0):  # room walls every 6 m
        c = int(x / RES)
        free[:mid0, c - wall // 2 : c + wall // 2 + 1] = False
        free[mid1:, c - wall // 2 : c + wall // 2 + 1] = False
    for x in np.arange(2.0, 51.0, 6.0):  # a 1 m door into every room, both sides
        c0, c1 = int(x / RES), int((x + 1.0) / RES)
        for y in (mid0, mid1):
            free[y - wall : y + wall + 1, c0:c1] = True
    for _ in range(60):  # furniture
        r, c = rng.integers(wall, ROWS - 40), rng.integers(wall, COLS - 40)
        if not (mid0 - 40 < r < mid1 + 5):
            free[r : r + rng.integers(10, 30), c : c + rng.integers(10, 30)] = False
    # A mapped wall is ragged: a third of the free cells along it read occupied.
    near = np.zeros_like(free)
    near[1:] |= ~free[:-1]
    near[:-1] |= ~free[1:]
    near[:, 1:] |= ~free[:, :-1]
    near[:, :-1] |= ~free[:, 1:]
    free &= ~(near & free & (rng.random(free.shape) < 1 / 3))
    return np.where(free[::-1], 254, 0).astype(np.uint8)  # image row 0 = top


def timed(fn, repeats: int = 1):
    t = time.perf_counter()
    for _ in range(repeats):
        out = fn()
    return out, (time.perf_counter() - t) / repeats


def main() -> None:
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        Image.fromarray(building(rng)).save(folder / "floor.pgm")
        (folder / "floor.yaml").write_text(
            "image: floor.pgm\nresolution: 0.03\norigin: [-12.5, 40.0, 0.0]\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
        )
        world, load_s = timed(lambda: load_world(folder / "floor.yaml"))
        start = place(world, (-10.0, 55.0, 0.0), "start")  # in the corridor, map frame
        goal = place(world, (34.0, 48.0), "goal")  # in a room across the floor
        sim, sim_s = timed(lambda: Simulator(world, seed=0, start=start))
        planner, planner_s = timed(lambda: presets.planner(world))
        _, plan_s = timed(lambda: planner.plan(tuple(goal)), 3)
        path = planner.path(start)
        scan, scan_s = timed(lambda: sim.laser.measure(sim.index, sim.pose, sim.circles(),
                                                       sim.rng), 50)  # fmt: skip
        _, step_s = timed(lambda: sim.step((0.3, 0.0), 0.1), 50)
        _, replan_s = timed(lambda: planner.replan(sim.pose, scan, sim.laser.bearings, 15.0), 5)
    rows = {
        "map cells": f"{ROWS} x {COLS} at {RES} m",
        "wall segments": len(world.segments()),
        "load the map (s)": load_s,
        "build the simulator (s)": sim_s,
        "build the planner, 10 cm cells (s)": planner_s,
        "plan to the goal (ms)": 1e3 * plan_s,
        "planned path (m)": float(np.sum(np.hypot(*np.diff(path, axis=0).T))),
        "one 361-beam scan (ms)": 1e3 * scan_s,
        "one 10 Hz simulator step (ms)": 1e3 * step_s,
        "local re-plan in 15 m (ms)": 1e3 * replan_s,
    }
    report(rows, "a building-sized ROS map", Path("results/bench/large_map.json"))


if __name__ == "__main__":
    main()
