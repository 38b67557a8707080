"""Experiment ``crowd``: moving among walking people (thesis Example 2, Fig. 5.10).

As in the thesis's Example 2, the robot's only goal is to move safely: its brain maps the
laser map and its own speed to the command, with no heading (taught as the ``attention``
experiment teaches its attentive tree, on ``scenarios-16``), and it wanders the ``crowd``
corridor for 30 simulated minutes (3 with ``--quick``, still taught on 2,000 samples) while
eight people walk both ways. The figures are the collisions and the passes (runs from one end
of the corridor to the other), for the learned navigator, the dynamic window baseline and the
scripted teacher, all three wandering (heading straight ahead).
"""

from __future__ import annotations

import numpy as np

from dav.experiments.lessons import DRIVER_NAMES, drivers, teach
from dav.experiments.runner import Context, Report
from dav.nav import presets
from dav.nav.drive import drive
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.sim import Simulator

END = 2.0  # m: a pass ends within this distance of the corridor's far end


def passes(x: np.ndarray, length: float) -> int:
    """How many times the trajectory's x runs from one end of the corridor to the other (from
    within ``END`` of one end wall to within ``END`` of the other)."""
    ends = np.where(x < END, 0, np.where(x > length - END, 1, -1))
    visits = ends[ends >= 0]
    return int(np.count_nonzero(np.diff(visits))) if len(visits) else 0


def run(ctx: Context) -> Report:
    world = load_world("crowd")
    seconds = 180.0 if ctx.quick else 1800.0
    with ctx.progress() as bar:
        task = bar.add_task("teaching obstacle avoidance on scenarios-16", total=1)
        brain = presets.avoidance_brain()
        teach([brain], ctx, 2000)  # even --quick: 600 samples do not pass
        bar.advance(task)
        brain.save(ctx.out / "brain-crowd.dav")
        controllers = drivers(brain)
        task = bar.add_task(
            f"{seconds / 60:.0f} simulated minutes in the crowd", total=len(controllers)
        )
        metrics, trails = {}, {}
        for name, driver in controllers.items():
            sim = Simulator(world, seed=ctx.seed)
            r = drive(sim, **driver, seconds=seconds, stop_on_collision=False)
            trails[name] = r.trajectory
            metrics[f"{name}_collisions"] = float(r.collisions)
            metrics[f"{name}_passes"] = float(passes(r.trajectory[:, 0], world.size[0]))
            metrics[f"{name}_path_length"] = r.path_length
            metrics[f"{name}_min_clearance"] = r.min_clearance
            bar.advance(task)
    metrics["minutes"] = seconds / 60
    fig, axes = figure(ncols=1, width=9.0, height=2.2)
    draw_world(axes[0], world)
    for name in controllers:
        label = (
            f"{DRIVER_NAMES[name]}: {metrics[f'{name}_collisions']:.0f} collisions, "
            f"{metrics[f'{name}_passes']:.0f} passes (last minute shown)"
        )
        draw_trajectory(axes[0], trails[name][-600:], lw=0.7, label=label, color=None)
    axes[0].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[0].set_title(
        f"crowd, {seconds / 60:.0f} min (thesis: the learned navigator, no collision)", fontsize=8
    )
    plots = [save(fig, ctx.out / "crowd.png")]
    thesis = {"learned_collisions": 0.0}
    notes = {"learned_collisions": "thesis: no collision with the moving students"}
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
