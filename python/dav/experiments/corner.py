"""Experiment ``corner``: Dav's run round a corridor corner (thesis Example 4, Fig. 5.12).

``corner-37x24`` on a 5 cm grid: the walls are on the map, the other obstacles are not; the
look-ahead scope is 10 m; the pose comes from the Kalman filter fusing odometry with the
beacons the laser sees. Drivers as in ``navigate``: the learned navigator (taught on
``scenarios-16`` with goal headings), the dynamic window baseline and the scripted teacher.
"""

from __future__ import annotations

from dav.experiments.lessons import DRIVER_NAMES, brain_with_headings
from dav.experiments.lessons import drivers as goal_drivers
from dav.experiments.runner import Context, Report
from dav.nav.drive import drive
from dav.nav.localize import PoseFilter
from dav.nav.planner import CostWeights, GridPlanner
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.grid import rasterise
from dav.world.sim import Simulator


def run(ctx: Context) -> Report:
    world = load_world("corner-37x24")
    goal = world.goals["G"]
    seconds = 150.0 if ctx.quick else 300.0
    with ctx.progress() as bar:
        brain = brain_with_headings(ctx, bar)
        drivers = goal_drivers(brain)
        task = bar.add_task("driving round the corner", total=len(drivers))
        metrics, trails = {}, {}
        for name, driver in drivers.items():
            planner = GridPlanner(rasterise(world, 0.05), CostWeights(beta=1.0, delta=0.02))
            sim = Simulator(world, seed=ctx.seed)
            ekf = PoseFilter(world.start, world.landmarks)
            r = drive(
                sim,
                **driver,
                seconds=seconds,
                goal=goal,
                planner=planner,
                scope=10.0,
                localizer=ekf,
            )
            for key, value in r.summary().items():
                if key != "imposed":
                    metrics[f"{name}_{key}"] = float(value)
            trails[name] = r.trajectory
            bar.advance(task)
    fig, axes = figure(ncols=3, width=5.0, height=3.6)
    for ax, name in zip(axes, drivers, strict=True):
        draw_world(ax, world)
        draw_trajectory(ax, trails[name], label="path driven")
        ax.legend(fontsize=6, loc="lower right")
        ax.set_title(
            f"{DRIVER_NAMES[name]}: {'reached' if metrics[f'{name}_success'] else 'not reached'}"
            f", {metrics[f'{name}_collisions']:.0f} collisions"
            + ("\n(thesis: reached, no collision)" if name == "learned" else ""),
            fontsize=8,
        )
    plots = [save(fig, ctx.out / "corner.png")]
    thesis = {"learned_success": 1.0, "learned_collisions": 0.0}
    notes = {"learned_success": "thesis: reached, no collision (Fig. 5.12)"}
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
