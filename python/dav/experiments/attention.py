"""Experiment ``attention``: attention makes the learned navigator generalise (thesis 5.5.1).

Three IHDR trees learn at once from the same teacher on the 16 scenes of ``scenarios-16``: one
sees the post-attentional scan (eqs. 5.3-5.5), one the scan clipped at the attention threshold T
(every reading beyond T reads T: what attention does to far readings, without its near-reading
emphasis), one the raw scan, all three the scan widened (``WIDEN``). The attentive tree drives
from each scene's start towards its goal and the teacher (:func:`attention_teacher`, keeping
``BERTH``), steering along the planner's heading, imposes an action whenever the tree's is
wrong: each sample is an imposed, labelled action, as in the thesis. Then: a 10-bin
leave-one-out error of each tree's outputs (Table 5.2), and runs in ``corridor-obstacles`` (a
world never seen in training) from random starts anywhere in its corridors with any heading,
and from starts near the centreline facing along it; a run succeeds when it lasts 3 minutes
without a collision and covers at least 0.3 m/s on average (the thesis's robot "runs
continually": one that stops or spins does not succeed) (Table 5.3), the teacher itself driving
the same starts for reference, with a 10-minute run plotted for each tree (Fig. 5.9). The
brains are saved in the output folder.

The settings were chosen on the tuning split (``bench/attention_levers.py``: teaching seeds
from 1000, the starts of seed 1000, three corridor worlds of our own); the experiment reports
seeds 0, 1, ... in ``corridor-obstacles``, which no choice has seen.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from dav.experiments.lessons import teach
from dav.experiments.parallel import map_runs
from dav.experiments.runner import Context, Report
from dav.geometry import wrap
from dav.nav.drive import drive
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.nav.presets import THRESHOLD, avoidance_teacher, new_brain
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.sim import Simulator


def leave_one_out(
    log: dict, attention: float | None, reach: float | None = None, bins: int = 10
) -> np.ndarray:
    """Mean absolute error of (v, omega) over the held-out bins (each tree trained on the
    other nine, in the order the samples were taught)."""
    n = len(log["action"])
    folds = np.array_split(np.arange(n), bins)
    errors = []

    def sample(i: int) -> tuple:
        return log["scan"][i], log["velocity"][i], log["heading"][i]

    for held in folds:
        brain = new_brain(attention, reach=reach, widen=WIDEN)
        train = np.setdiff1d(np.arange(n), held)
        for i in train:
            brain.learn_one(*sample(i), log["action"][i])
        for i in held:
            errors.append(np.abs(brain.predict_one(*sample(i)) - log["action"][i]))
    return np.mean(errors, axis=0)


MIN_SPEED = 0.3  # m/s: the least average speed of a successful run


def free_starts(
    world, count: int, rng: np.random.Generator, anywhere: bool = True
) -> list[tuple[float, float, float]]:
    """Random poses with the footprint free and 0.5 m clear: ``anywhere`` in the corridors
    (within 1.5 m of the centreline of ``meta.loop``, the corridors' half width) with any
    heading, or else within 0.6 m of the centreline, facing either way along it (+-0.3 rad)."""
    loop = np.asarray(world.meta["loop"], dtype=np.float64)
    seg = np.diff(loop, axis=0)
    lengths = np.hypot(*seg.T)
    sim = Simulator(world, seed=0)
    starts = []
    while len(starts) < count:
        k = int(rng.choice(len(seg), p=lengths / lengths.sum()))
        u = seg[k] / lengths[k]
        side = 1.5 if anywhere else 0.6
        p = (
            loop[k]
            + rng.uniform(0, lengths[k]) * u
            + rng.uniform(-side, side) * np.array([-u[1], u[0]])
        )
        if anywhere:
            yaw = rng.uniform(-math.pi, math.pi)
        else:
            yaw = math.atan2(u[1], u[0]) + (math.pi if rng.random() < 0.5 else 0.0)
            yaw = wrap(yaw + rng.uniform(-0.3, 0.3))
        pose = (float(p[0]), float(p[1]), float(yaw))
        if not sim.blocked(np.array(pose)) and sim.index.clearance(pose[0], pose[1], 1.0) > 0.5:
            starts.append(pose)
    return starts


def one_run(args) -> tuple[bool, bool, float, float]:
    """(success, no collision, survival time, distance) of a run from ``pose``, driven by the
    brain saved at ``path``, or with None by the teacher that taught it."""
    path, pose, seed, seconds = args
    if path is None:
        driver = {"brain": None, "controller": attention_teacher()}
    else:
        driver = {"brain": Brain.load(path)}
    sim = Simulator(load_world("corridor-obstacles"), seed=seed, start=pose)
    r = drive(sim, seconds=seconds, **driver)
    moving = r.path_length >= MIN_SPEED * seconds
    return bool(r.success and moving), r.success, r.time, r.path_length


TREES = {"attention": (THRESHOLD, None), "clipped": (None, THRESHOLD), "raw": (None, None)}
# The teacher keeps 0.35 m from what it sees, not the avoidance teacher's 0.5 m: it then drives
# through a lane of 1.6 m beside an obstacle that 0.5 m turns it back from (tests/nav/
# test_oracle.py), and the tree it teaches shuttles less between the narrows that cut a loop
# into stretches (chosen on the tuning split, bench/attention_levers.py --world tuning-shuttles).
BERTH = 0.35
# Each reading the three trees sense is the nearest of the 2 WIDEN + 1 beams around it (Brain's
# widen, 25 degrees either side), so the trees differ by their attention only: a gap the body
# cannot pass reads closed (bench/attention_levers.py; 25 beams did worse than none). It is
# this experiment's choice, not dav train's: widened, a brain taught in the built-in ring
# collides there on its own (bench/attention_levers.py --ring).
WIDEN = 50


def attention_teacher() -> Oracle:
    """The experiment's teacher: the avoidance teacher, keeping ``BERTH``."""
    return replace(avoidance_teacher(), margin=BERTH)


def long_runs(paths: dict, start, seed: int, seconds: float, out) -> tuple:
    """Fig. 5.9: each tree driving ``seconds`` from ``start``, collisions counted, not
    stopped; returns the plot's path and the collisions of each tree."""
    world = load_world("corridor-obstacles")
    fig, axes = figure(ncols=len(paths), width=4.2, height=2.6)
    thesis_collisions = {"attention": "0", "clipped": "-", "raw": "2 in 3 min"}
    collisions = {}
    for ax, (name, path) in zip(axes, paths.items(), strict=True):
        sim = Simulator(world, seed=seed, start=start)
        r = drive(sim, Brain.load(path), seconds=seconds, stop_on_collision=False)
        draw_world(ax, world)
        draw_trajectory(ax, r.trajectory, lw=0.6, label="path driven")
        ax.plot(*start[:2], "o", color="tab:green", ms=4, label="this run's start")
        ax.legend(fontsize=6, loc="center")  # the corridors' inner block is empty
        ax.set_title(
            f"{name} tree: {seconds / 60:.0f} min, {r.collisions} collisions"
            f" (thesis: {thesis_collisions[name]})",
            fontsize=8,
        )
        collisions[name] = r.collisions
    return save(fig, out / "long_runs.png"), collisions


def run(ctx: Context) -> Report:
    samples = 600 if ctx.quick else 2000
    runs = 10 if ctx.quick else 100
    seconds = 60.0 if ctx.quick else 180.0
    brains = {name: new_brain(a, reach=r, widen=WIDEN) for name, (a, r) in TREES.items()}
    metrics: dict[str, float] = {}
    world = load_world("corridor-obstacles")
    start_sets = {
        "": free_starts(world, runs, ctx.rng(7)),
        "centreline_": free_starts(world, runs, ctx.rng(8), anywhere=False),
    }
    with ctx.progress() as bar:
        task = bar.add_task("teaching the three trees on scenarios-16", total=1)
        log = teach(list(brains.values()), ctx, samples, teacher=attention_teacher())
        bar.advance(task)
        paths = {}
        for name, brain in brains.items():
            paths[name] = ctx.out / f"brain-{name}.dav"
            brain.save(paths[name])
        task = bar.add_task("leave-one-out, 10 bins", total=len(brains))
        for name, brain in brains.items():
            v_err, omega_err = leave_one_out(log, brain.attention, brain.reach)
            metrics[f"loo_error_omega_{name}"], metrics[f"loo_error_v_{name}"] = omega_err, v_err
            bar.advance(task)
        drivers = paths | {"teacher": None}  # the teacher drives the same starts, for reference
        for prefix, starts in start_sets.items():
            for name, path in drivers.items():
                label = f"{runs} runs of {seconds:.0f} s, {name}, {prefix or 'free '}starts"
                task = bar.add_task(label, total=runs)
                jobs = [(path, s, ctx.seed * 1000 + i, seconds) for i, s in enumerate(starts)]
                outcomes = []
                for outcome in map_runs(one_run, jobs, workers=ctx.workers, ray_address=ctx.ray):
                    outcomes.append(outcome)
                    bar.advance(task)
                ok, lasted, survived, distance = np.array(outcomes, dtype=float).T
                metrics[f"success_{prefix}{name}"] = float(ok.mean())
                metrics[f"lasted_{prefix}{name}"] = float(lasted.mean())
                metrics[f"survival_{prefix}{name}"] = float(survived.mean())
                metrics[f"distance_{prefix}{name}"] = float(distance.mean())
    actions = log["action"]
    constant = np.mean(np.abs(actions - actions.mean(axis=0)), axis=0)
    metrics |= {
        "samples": len(log["action"]),
        "loo_error_omega_constant": float(constant[1]),
        "loo_error_v_constant": float(constant[0]),
        "runs": runs,
    }
    long_run = 600.0 if not ctx.quick else 120.0
    plot, collisions = long_runs(paths, start_sets[""][0], ctx.seed, long_run, ctx.out)
    metrics |= {f"long_run_collisions_{name}": n for name, n in collisions.items()}
    plots = [plot]
    thesis = {
        "success_attention": 0.91,
        "success_raw": 0.63,
        "samples": 1971,
    }
    notes = {
        "success_attention": (
            f"3 min without a collision and >= {MIN_SPEED} m/s on average, free starts (Table 5.3)"
        ),
        "loo_error_omega_attention": "not the thesis's measure: its Table 5.2 is a heading error",
        "lasted_attention": "3 min without a collision, moving or not (the old criterion)",
        "survival_attention": "mean seconds to the first collision (the run's length if none)",
        "distance_attention": "mean metres driven in a run",
        "success_teacher": "the scripted teacher itself, from the same starts",
    }
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
