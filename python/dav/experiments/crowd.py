"""Experiment ``crowd``: moving among walking people (thesis Example 2, Fig. 5.10).

The robot goes back and forth along the ``crowd`` corridor for 30 simulated minutes (3 with
``--quick``), heading for the far end (the global motion a person would give; thesis: "a human
guides global motion but local motion is autonomous") while eight people walk both ways. The
figure is the number of collisions, for the learned navigator (taught on ``scenarios-16`` with
goal headings), the dynamic window baseline and the scripted teacher.
"""

from __future__ import annotations

import numpy as np

from dav.experiments.attention import brain_with_headings
from dav.experiments.attention import drivers as goal_drivers
from dav.experiments.runner import Context, Report
from dav.nav.drive import drive
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.sim import Simulator


def shuttle(sim, brain, controller, seconds: float, ends) -> dict:
    """Drives to one end, then the other, until ``seconds`` have passed."""
    collisions, passes, length, least, poses = 0, 0, 0.0, np.inf, []
    k = 1
    while sim.time < seconds - 1e-9:
        r = drive(
            sim,
            brain,
            controller=controller,
            seconds=min(120.0, seconds - sim.time),
            goal=ends[k],
            goal_radius=1.0,
            stop_on_collision=False,
        )
        collisions += r.collisions
        length += r.path_length
        least = min(least, r.min_clearance)
        poses.append(r.trajectory)
        if r.success:
            passes += 1
            k = 1 - k
        elif r.time < 1e-9:
            break
    return {
        "collisions": collisions,
        "passes": passes,
        "path_length": length,
        "min_clearance": float(least),
        "trajectory": np.vstack(poses),
    }


def run(ctx: Context) -> Report:
    world = load_world("crowd")
    ends = [np.array([1.5, 1.5]), np.array(world.goals["end"])]
    seconds = 180.0 if ctx.quick else 1800.0
    with ctx.progress() as bar:
        brain = brain_with_headings(ctx, bar)
        drivers = goal_drivers()
        task = bar.add_task(
            f"{seconds / 60:.0f} simulated minutes in the crowd", total=len(drivers)
        )
        metrics, trails = {}, {}
        for name, controller in drivers.items():
            sim = Simulator(world, seed=ctx.seed)
            out = shuttle(sim, brain if controller is None else None, controller, seconds, ends)
            trails[name] = out.pop("trajectory")
            for key, value in out.items():
                metrics[f"{name}_{key}"] = float(value)
            bar.advance(task)
    metrics["minutes"] = seconds / 60
    fig, axes = figure(ncols=1, width=9.0, height=2.2)
    draw_world(axes[0], world)
    for name in drivers:
        draw_trajectory(axes[0], trails[name][-600:], lw=0.7, label=name, color=None)
    axes[0].legend(fontsize=7)
    plots = [save(fig, ctx.out / "crowd.png")]
    thesis = {"learned_collisions": 0.0}
    notes = {"learned_collisions": "thesis: no collision with the moving students"}
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
