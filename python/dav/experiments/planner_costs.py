"""Experiment ``planner-costs``: the cost functions of the grid planner (thesis Fig. 5.6).

(a)-(d): plans on ``planner-30x25`` at 10 cm (its U-shaped obstacle on the map) under eq. 5.9
alone, plus the length term, plus turning, plus the repulsive term (eqs. 5.12, 5.13), with each
path's length, total turning and least clearance. (e)-(f): the U-shaped obstacle is unknown;
the robot follows the planned heading (driven by the scripted teacher, which also keeps it off
obstacles), adds what its laser sees to the grid and re-plans inside its 15 m sensing scope
whenever the path is obstructed (Algorithm 1).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt

from dav.experiments.runner import Context, Report
from dav.geometry import wrap
from dav.nav.drive import drive
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.nav.planner import CostWeights, GridPlanner
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.grid import rasterise
from dav.world.sim import Simulator

CASES = {
    "a": ("eq. 5.9: occupancy only", CostWeights(alpha=1.0, beta=0.0)),
    "b": ("+ length", CostWeights(alpha=1.0, beta=1.0)),
    "c": ("+ turning", CostWeights(alpha=1.0, beta=1.0, gamma=0.5)),
    "d": (
        "+ repulsion",
        CostWeights(alpha=1.0, beta=1.0, gamma=0.5, delta=0.3, repulse_radius=1.0),
    ),
}


def path_figures(path: np.ndarray, clearance_map: np.ndarray, planner: GridPlanner) -> dict:
    steps = np.diff(path, axis=0)
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    turning = np.abs(wrap(np.diff(headings)))
    rows, cols = planner.grid.cell_of(path)
    return {
        "length": float(np.hypot(*steps.T).sum()),
        "turning": float(turning.sum()),
        "clearance": float(clearance_map[rows, cols].min()),
    }


def run(ctx: Context) -> Report:
    world = load_world("planner-30x25")
    full = rasterise(world, 0.1, unknown=True)
    clearance_map = distance_transform_edt(~full.occupied) * full.resolution
    start, goal = world.start, world.goals["goal"]
    metrics, paths = {}, {}
    for key, (_, weights) in CASES.items():
        planner = GridPlanner(full, weights)
        planner.plan(goal)
        path = planner.path(start)
        paths[key] = path
        for name, value in path_figures(path, clearance_map, planner).items():
            metrics[f"{key}_{name}"] = value

    # (e)-(f): the U-shaped obstacle unknown, re-planning within 15 m while driving.
    prior = rasterise(world, 0.1, unknown=False)
    planner = GridPlanner(prior, CASES["d"][1])
    sim = Simulator(world, seed=ctx.seed)
    replans = []

    def watch(cycle):
        r = cycle.result
        if r.new_scan and planner.obstructed(r.pose, 15.0):
            replans.append(r.pose.copy())

    planned_first = None
    planner.plan(goal)
    planned_first = planner.path(start)
    result = drive(
        sim,
        Brain(),
        seconds=300 if not ctx.quick else 150,
        goal=goal,
        planner=planner,
        teacher=Oracle(),
        on_cycle=watch,
    )
    metrics["f_reached"] = float(result.success)
    metrics["f_time"] = result.time
    metrics["f_path_length"] = result.path_length
    metrics["f_min_clearance"] = result.min_clearance
    metrics["f_collisions"] = result.collisions

    fig, axes = figure(ncols=3, width=4.2, height=3.8)
    fig2, axes2 = figure(ncols=3, width=4.2, height=3.8)
    panels = list(axes) + list(axes2)
    extent = (0, full.shape[1] * full.resolution, 0, full.shape[0] * full.resolution)
    for ax, (key, (title, _)) in zip(panels, CASES.items(), strict=False):
        ax.imshow(full.occupied, origin="lower", extent=extent, cmap="Greys")
        ax.plot(*paths[key].T, color="tab:red", lw=1.2, label="planned path")
        m = metrics
        ax.set_title(
            f"({key}) {title}\nlength {m[f'{key}_length']:.1f} m, turning "
            f"{m[f'{key}_turning']:.1f} rad, clearance {m[f'{key}_clearance']:.2f} m",
            fontsize=7,
        )
    ax = panels[4]
    ax.imshow(prior.occupied, origin="lower", extent=extent, cmap="Greys")
    ax.plot(*planned_first.T, color="tab:red", lw=1.2, label="planned path")
    ax.set_title("(e) first plan, U-shaped obstacle unknown", fontsize=7)
    ax = panels[5]
    ax.imshow(planner.grid.occupied, origin="lower", extent=extent, cmap="Greys")
    ax.plot(*result.trajectory[:, :2].T, color="tab:blue", lw=1.2, label="driven path")
    if replans:
        ax.plot(*np.array(replans)[:, :2].T, "x", color="tab:orange", ms=4, label="re-plans")
    ax.set_title(
        f"(f) driven path and updated grid, {len(replans)} re-plans (thesis: reached)", fontsize=7
    )
    for a in panels:
        a.set(xlabel="x (m)", ylabel="y (m)")
        a.tick_params(labelsize=6)
        a.legend(fontsize=6, loc="upper left")
    plots = [save(fig, ctx.out / "costs_a_to_c.png"), save(fig2, ctx.out / "costs_d_to_f.png")]
    metrics["f_replans"] = len(replans)
    notes = {"f_reached": "thesis: reached, Fig. 5.6 (f)"}
    return Report(metrics=metrics, thesis={"f_reached": 1.0}, notes=notes, plots=plots)
