"""Experiment ``navigate``: goal-directed navigation among unknown obstacles (thesis Fig. 5.11).

From the start (4.8, 3.0) of ``unknown-obstacles`` to G1-G4 on a 10 cm grid whose obstacles
are all unknown, re-planning within a 15 m sensing scope. Three drivers follow the planner's
heading: the learned navigator (an IHDR brain taught on ``scenarios-16`` with goal headings,
thesis Example 3), the dynamic window baseline and the scripted teacher itself. With
``--dynamics`` the drives (not the lessons) move the base through its dynamic model on
slipping tyres under the controller of Fig. 2.15 (``Simulator(dynamics=True)``).
"""

from __future__ import annotations

from dav.experiments.lessons import DRIVER_NAMES, brain_with_headings
from dav.experiments.lessons import drivers as goal_drivers
from dav.experiments.runner import Context, Report
from dav.nav import presets
from dav.nav.drive import drive
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.sim import Simulator

SCOPE = 15.0

GOAL_COLOURS = ("tab:blue", "tab:green", "tab:purple", "tab:brown")  # G1-G4


def run(ctx: Context) -> Report:
    world = load_world("unknown-obstacles")
    seconds = 150.0 if ctx.quick else 300.0
    with ctx.progress() as bar:
        brain = brain_with_headings(ctx, bar)
        brain.save(ctx.out / "brain-navigate.dav")
        drivers = goal_drivers(brain)
        goals = list(world.goals)
        task = bar.add_task("driving to G1-G4", total=len(drivers) * len(goals))
        metrics, trails = {}, {}
        for name, driver in drivers.items():
            for g in goals:
                planner = presets.planner(world)
                sim = Simulator(world, seed=ctx.seed, dynamics=ctx.dynamics)
                r = drive(
                    sim,
                    **driver,
                    seconds=seconds,
                    goal=world.goals[g],
                    planner=planner,
                    scope=SCOPE,
                )
                for key, value in r.summary().items():
                    if key != "imposed":
                        metrics[f"{name}_{g}_{key}"] = float(value)
                trails[(name, g)] = r.trajectory
                bar.advance(task)
        for name in drivers:
            metrics[f"{name}_goals_reached"] = sum(metrics[f"{name}_{g}_success"] for g in goals)
    fig, axes = figure(ncols=3, width=5.0, height=4.2)
    for ax, name in zip(axes, drivers, strict=True):
        draw_world(ax, world)
        for g, colour in zip(goals, GOAL_COLOURS, strict=True):
            reached = metrics[f"{name}_{g}_success"]
            how = f"reached in {metrics[f'{name}_{g}_time']:.0f} s" if reached else "not reached"
            draw_trajectory(ax, trails[(name, g)], lw=0.8, color=colour, label=f"to {g}: {how}")
        ax.legend(fontsize=6, loc="lower right")
        ax.set_title(
            f"{DRIVER_NAMES[name]}: {metrics[f'{name}_goals_reached']:.0f} of 4 goals"
            + (" (thesis: 4 of 4)" if name == "learned" else ""),
            fontsize=8,
        )
    plots = [save(fig, ctx.out / "navigate.png")]
    thesis = {"learned_goals_reached": 4.0}
    notes = {"learned_goals_reached": "thesis: all four (Fig. 5.11)"}
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
