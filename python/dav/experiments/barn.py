"""Experiment ``barn``: the 300 worlds of the BARN benchmark, built into the package
(:mod:`dav.world.barn`), or a folder of converted ones (``--worlds DIR``: ``barn-NNN.yaml``).

The rules of the benchmark's README: a Jackal-sized robot (0.51 m x 0.43 m, 2 m/s) starts at
``start`` with the goal 10 m ahead; success within 1 m of it; failure on any collision or after
100 s (counted here from the start, slightly stricter than from the first 0.1 m of motion);
score = success * OT / clip(AT, c OT, 8 OT) with OT = path_length_m / 2, reported with the
challenge's clip c = 2 (``score``) and with c = 4, that of the published DWA figure
(``score_4ot``). The test subset is the 50 worlds 0, 6, ..., 294 with 10 runs each
(``--quick``: 5 worlds, 1 run).

The robot is told nothing of the world but its goal: the planner starts from an empty map (no
obstacle, no wall) and builds it from the laser as it goes, as move_base's costmap does, and
plans for the centre of a robot of the body's inscribed radius (``GridPlanner(inflation=...)``).
Three drivers follow that planner: the learned navigator (taught only on ``scenarios-16``, with
the Jackal's body and goal headings), the dynamic window baseline and the scripted teacher.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from dav.experiments.lessons import brain_with_headings
from dav.experiments.parallel import map_runs
from dav.experiments.runner import Context, Report
from dav.nav import presets
from dav.nav.drive import drive
from dav.nav.dwa import DynamicWindow
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.nav.planner import GridPlanner
from dav.world import load_world
from dav.world.barn import name_of
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator

JACKAL = RobotSpec.jackal()
PUBLISHED_DWA = {
    "success": 0.88,
    "collision": 0.048,
    "timeout": 0.072,
    "score_4ot": 0.1693,  # under the 4 OT clip
    "time": 33.47,
}


# The window's speed follows the clutter (chosen on the tuning worlds 1, 13, ..., 289, none of
# them in the test subset: success 0.60 there, against 0.16 at the body's top speed).
BARN_TEACHER = Oracle(JACKAL, margin=0.1)  # teaches the learned navigator, and drives itself
BARN_DWA = DynamicWindow(JACKAL, margin=0.05, horizon=1.0, slow_clearance=3.0, slowest=0.05)


def barn_world(index: int, folder: Path | None):
    """World ``index``: the package's, or ``folder``'s ``barn-NNN.yaml``."""
    name = name_of(index)
    return load_world(name if folder is None else folder / f"{name}.yaml")


def laser_planner(world) -> GridPlanner:
    """The planner of a robot told nothing but its goal: an empty map of the world's extent,
    filled from the laser as it drives, planning for the Jackal's inscribed radius."""
    empty = replace(world, walls=(), obstacles=())
    return presets.planner(empty, inflation=JACKAL.footprint.width / 2)


def one_run(args) -> dict:
    index, run, driver, brain_path, seed, folder = args
    world = barn_world(index, folder)
    sim = Simulator(world, seed=seed, robot=JACKAL)
    planner = laser_planner(world)
    goal = world.goals["G1"]
    if driver == "dwa":
        kw = {"brain": None, "controller": BARN_DWA}
    elif driver == "oracle":
        kw = {"brain": None, "controller": BARN_TEACHER}
    else:
        kw = {"brain": Brain.load(brain_path), "controller": None}
    r = drive(
        sim,
        kw["brain"],
        controller=kw["controller"],
        seconds=100.0,
        goal=goal,
        goal_radius=1.0,
        planner=planner,
        scope=5.0,
    )
    ot = world.benchmarks["barn"]["path_length_m"] / 2.0
    score = {c: float(r.success) * ot / float(np.clip(r.time, c * ot, 8 * ot)) for c in (2, 4)}
    return {
        "world": index,
        "run": run,
        "success": r.success,
        "collision": r.collisions > 0,
        "timeout": not r.success and r.collisions == 0,
        "time": r.time,
        "score": score[2],
        "score_4ot": score[4],
    }


TEST_WORLDS = list(range(0, 300, 6))  # the benchmark's 50-world test subset


def check_folder(folder: Path) -> None:
    """Raises ValueError naming the first test world that ``folder`` lacks."""
    for index in TEST_WORLDS:
        if not (folder / f"{name_of(index)}.yaml").is_file():
            raise ValueError(f"{folder} has no {name_of(index)}.yaml (the test subset needs it)")


def run(ctx: Context) -> Report:
    worlds = TEST_WORLDS[: 5 if ctx.quick else 50]
    runs = 1 if ctx.quick else 10
    with ctx.progress() as bar:
        brain = brain_with_headings(ctx, bar, robot=JACKAL, teacher=BARN_TEACHER)
        brain_path = ctx.out / "brain-barn.dav"
        brain.save(brain_path)
        metrics = {}
        for driver in ("learned", "dwa", "oracle"):
            jobs = [
                (w, k, driver, brain_path, ctx.seed * 100_000 + w * 10 + k, ctx.worlds)
                for w in worlds
                for k in range(runs)
            ]
            task = bar.add_task(f"BARN, {driver}", total=len(jobs))
            results = []
            for res in map_runs(one_run, jobs, workers=ctx.workers, ray_address=ctx.ray):
                results.append(res)
                bar.advance(task)
            per_world = {}
            for res in results:
                per_world.setdefault(res["world"], []).append(res)
            for key in ("success", "collision", "timeout", "score", "score_4ot"):
                metrics[f"{driver}_{key}"] = float(
                    np.mean([np.mean([r[key] for r in rs]) for rs in per_world.values()])
                )
            times = [r["time"] for r in results if r["success"]]
            metrics[f"{driver}_time"] = float(np.mean(times)) if times else float("nan")
    metrics["worlds"], metrics["runs_per_world"] = len(worlds), runs
    notes = {
        f"dwa_{k}": f"published DWA (move_base, Gazebo): {v}" for k, v in PUBLISHED_DWA.items()
    }
    return Report(metrics=metrics, thesis={}, notes=notes)
