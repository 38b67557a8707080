"""Experiment ``attention``: attention makes the learned navigator generalise (thesis 5.5.1).

Two IHDR trees learn at once from the same teacher on the 16 scenes of ``scenarios-16``: one
sees the post-attentional scan (eqs. 5.3-5.5), the other the raw scan. The attentive tree
drives from each scene's start towards its goal and the teacher, steering along the planner's
heading, imposes an action whenever the tree's is wrong: each sample is an imposed, labelled
action, as in the thesis. Then: a 10-bin leave-one-out error of each tree's
outputs (Table 5.2), and runs from random free starts in ``corridor-obstacles`` (a world never
seen in training), a run succeeding after 3 minutes without a collision (Table 5.3), with a
10-minute run plotted for each tree (Fig. 5.9). Both brains are saved in the output folder.
"""

from __future__ import annotations

import math

import numpy as np

from dav.experiments.lessons import teach
from dav.experiments.parallel import map_runs
from dav.experiments.runner import Context, Report
from dav.geometry import wrap
from dav.nav.drive import drive
from dav.nav.navigator import Brain
from dav.nav.presets import THRESHOLD, new_brain
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.sim import Simulator


def leave_one_out(log: dict, attention: float | None, bins: int = 10) -> np.ndarray:
    """Mean absolute error of (v, omega) over the held-out bins (each tree trained on the
    other nine, in the order the samples were taught)."""
    n = len(log["action"])
    folds = np.array_split(np.arange(n), bins)
    errors = []

    def sample(i: int) -> tuple:
        return log["scan"][i], log["velocity"][i], log["heading"][i]

    for held in folds:
        brain = new_brain(attention)
        train = np.setdiff1d(np.arange(n), held)
        for i in train:
            brain.learn_one(*sample(i), log["action"][i])
        for i in held:
            errors.append(np.abs(brain.predict_one(*sample(i)) - log["action"][i]))
    return np.mean(errors, axis=0)


def free_starts(world, count: int, rng: np.random.Generator) -> list[tuple[float, float, float]]:
    """Random poses in the corridor (within 0.6 m of its centreline, ``meta.loop``), facing
    either way along it, with the footprint free."""
    loop = np.asarray(world.meta["loop"], dtype=np.float64)
    seg = np.diff(loop, axis=0)
    lengths = np.hypot(*seg.T)
    sim = Simulator(world, seed=0)
    starts = []
    while len(starts) < count:
        k = int(rng.choice(len(seg), p=lengths / lengths.sum()))
        u = seg[k] / lengths[k]
        p = (
            loop[k]
            + rng.uniform(0, lengths[k]) * u
            + rng.uniform(-0.6, 0.6) * np.array([-u[1], u[0]])
        )
        yaw = math.atan2(u[1], u[0]) + (math.pi if rng.random() < 0.5 else 0.0)
        pose = (float(p[0]), float(p[1]), wrap(yaw + rng.uniform(-0.3, 0.3)))
        if not sim.blocked(np.array(pose)) and sim.index.clearance(pose[0], pose[1], 1.0) > 0.5:
            starts.append(pose)
    return starts


def one_run(args) -> tuple[bool, int, float]:
    path, pose, seed, seconds = args
    brain = Brain.load(path)
    sim = Simulator(load_world("corridor-obstacles"), seed=seed)
    sim.reset(pose)
    r = drive(sim, brain, seconds=seconds)
    return r.success, r.collisions, r.time


def run(ctx: Context) -> Report:
    samples = 600 if ctx.quick else 2000
    runs = 10 if ctx.quick else 100
    seconds = 60.0 if ctx.quick else 180.0
    brains = {"attention": new_brain(THRESHOLD), "no_attention": new_brain(None)}
    with ctx.progress() as bar:
        task = bar.add_task("teaching both trees on scenarios-16", total=1)
        log = teach(list(brains.values()), ctx, samples)
        bar.advance(task)
        paths = {}
        for name, brain in brains.items():
            paths[name] = ctx.out / f"brain-{name.replace('_', '-')}.dav"
            brain.save(paths[name])
        task = bar.add_task("leave-one-out, 10 bins", total=2)
        loo = {}
        for name, brain in brains.items():
            loo[name] = leave_one_out(log, brain.attention)
            bar.advance(task)
        world = load_world("corridor-obstacles")
        starts = free_starts(world, runs, ctx.rng(7))
        success, survival = {}, {}
        for name in brains:
            task = bar.add_task(f"{runs} runs of {seconds:.0f} s, {name}", total=runs)
            jobs = [(paths[name], s, ctx.seed * 1000 + i, seconds) for i, s in enumerate(starts)]
            outcomes = []
            for outcome in map_runs(one_run, jobs, workers=ctx.workers, ray_address=ctx.ray):
                outcomes.append(outcome)
                bar.advance(task)
            success[name] = float(np.mean([ok for ok, _, _ in outcomes]))
            survival[name] = float(np.mean([time for _, _, time in outcomes]))
    actions = log["action"]
    constant = np.mean(np.abs(actions - actions.mean(axis=0)), axis=0)
    metrics = {
        "samples": len(log["action"]),
        "loo_error_omega_constant": float(constant[1]),
        "loo_error_v_constant": float(constant[0]),
        "loo_error_omega_attention": float(loo["attention"][1]),
        "loo_error_omega_no_attention": float(loo["no_attention"][1]),
        "loo_error_v_attention": float(loo["attention"][0]),
        "loo_error_v_no_attention": float(loo["no_attention"][0]),
        "success_attention": success["attention"],
        "success_no_attention": success["no_attention"],
        "survival_attention": survival["attention"],
        "survival_no_attention": survival["no_attention"],
        "runs": runs,
    }
    long_run = 600.0 if not ctx.quick else 120.0
    fig, axes = figure(ncols=2, width=6.0, height=3.5)
    for ax, (name, path) in zip(axes, paths.items(), strict=True):
        sim = Simulator(world, seed=ctx.seed)
        sim.reset(starts[0])
        r = drive(sim, Brain.load(path), seconds=long_run, stop_on_collision=False)
        draw_world(ax, world)
        draw_trajectory(ax, r.trajectory, lw=0.6, label="path driven")
        ax.legend(fontsize=6, loc="lower right")
        thesis_collisions = {"attention": "0", "no_attention": "2 in 3 min"}[name]
        ax.set_title(
            f"tree {name.replace('_', ' ')}: {long_run / 60:.0f} min, {r.collisions} collisions"
            f" (thesis: {thesis_collisions})",
            fontsize=8,
        )
        metrics[f"long_run_collisions_{name}"] = r.collisions
    plots = [save(fig, ctx.out / "long_runs.png")]
    thesis = {
        "loo_error_omega_attention": 0.05,
        "loo_error_omega_no_attention": 0.09,
        "loo_error_v_attention": 0.005,
        "loo_error_v_no_attention": 0.007,
        "success_attention": 0.91,
        "success_no_attention": 0.63,
        "samples": 1971,
    }
    notes = {
        "loo_error_omega_attention": "thesis: heading error on [0, pi] (Table 5.2)",
        "success_attention": "3 minutes without a collision (Table 5.3)",
        "survival_attention": "mean seconds to the first collision (the run's length if none)",
    }
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
