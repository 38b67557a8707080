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

from dav.experiments.parallel import map_runs
from dav.experiments.runner import Context, Report
from dav.learn import IHDRRegressor
from dav.nav.context import Context as ContextVector
from dav.nav.drive import drive
from dav.nav.dwa import DynamicWindow
from dav.nav.navigator import Brain, relative
from dav.nav.planner import CostWeights, GridPlanner, HeadingSmoother
from dav.plotting import figure, save
from dav.teach.oracle import Oracle
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.grid import rasterise
from dav.world.sim import Simulator

THRESHOLD = 2.0  # T of eq. 5.5, metres (the thesis gives none)
# Teaching obstacle avoidance, the teacher keeps 0.5 m between the robot and what it sees (the
# oracle's default is 0.2 m): the thesis's trainers had to keep objects away from the laser's
# blind spots beside the robot (5.6), and a tree's actions are never exactly the teacher's, so
# the room the teacher leaves is the room the tree has to err in: over 40 starts, success 0.17
# with a 0.2 m teacher against 0.97 with 0.5 m (`bench/attention_levers.py`).
# Its brains are not told the heading, so it turns on the spot towards the open side, never
# towards a heading they cannot see (success 0.92 instead of 0.97 at seed 0 when it did).
TEACHER = Oracle(tolerance_v=0.15, tolerance_omega=0.2, margin=0.5, turn_to_heading=False)
# Teaching goal-directed navigation, it keeps the default 0.2 m: goals lie near obstacles
# (Fig. 5.11), and a brain taught with 0.5 m stalls short of them (navigate, seeds 0-7: 5 of
# 32 goals, against 32 of 32; `bench/navigate_levers.py`).
GOAL_TEACHER = Oracle(tolerance_v=0.15, tolerance_omega=0.2)
VELOCITY_WEIGHT = 0.2  # of the context's velocity part (eq. 5.1 weighs every part alike)


def new_brain(attention: float | None, reach: float | None = None) -> Brain:
    """A navigation brain: nearest-prototype leaves, because a teacher's actions are
    multimodal (an obstacle can be passed on either side) and a local regression would average
    the two ways into the obstacle; the thesis's retrieval likewise picks one primed context.
    The velocity part of the context weighs 0.2: at eq. 5.1's weight of 1 the velocity counts
    as much as the whole scan and the tree tends to go on doing what it does (success over 40
    starts 0.82 at 1, 0.97 at 0.2, ``bench/attention_levers.py``), as on the wall-following
    loop. ``reach`` cuts the readings the brain senses (see :func:`brain_with_headings`)."""
    context = ContextVector(weights={"v": VELOCITY_WEIGHT})
    tree = IHDRRegressor(n_f=32, leaf_model="nn")
    return Brain(tree=tree, attention=attention, context=context, reach=reach)


def teach(
    brains: list[Brain],
    ctx: Context,
    samples: int,
    give_heading: bool = False,
    body: dict | None = None,
    teacher: Oracle = TEACHER,
) -> dict[str, list]:
    """Teaches on every scene in turn until ``samples`` actions have been imposed.

    The first brain drives (it performs while it learns); the teacher intervenes when its
    action is unsafe or off the mark, and every brain learns each imposed action, so both trees
    see the same labelled samples, gathered where the driving brain's own mistakes lead (as
    the thesis's trainers corrected the robot). The teacher steers towards the scene's goal
    along the planner's heading; the brains are told that heading only with ``give_heading``
    (Example 1 learns obstacle avoidance alone, without goal headings: Example 3 adds them).
    ``body`` passes another footprint and limits to the simulator (with a matching teacher).
    Returns the labelled samples (raw scans, velocities, headings as the brains saw them,
    actions) for the cross-validation.
    """
    world = load_world("scenarios-16")
    planner = GridPlanner(rasterise(world, 0.1), CostWeights(beta=1.0, delta=0.05))
    scenes = world.meta["scenarios"]
    log = {"scan": [], "velocity": [], "heading": [], "action": []}
    episode = 0
    while len(log["action"]) < samples:
        scene = scenes[episode % len(scenes)]
        goal = world.goals[scene["goal"]]
        planner.plan(goal)
        sim = Simulator(world, seed=ctx.seed * 1000 + episode, **(body or {}))
        result = sim.reset(scene["start"])
        smoother = HeadingSmoother(10)
        for _ in range(300):  # at most 30 s a visit
            if len(log["action"]) >= samples:
                break
            planned = planner.heading(result.pose)
            intent = 0.0 if planned is None else relative(smoother(planned), result.pose[2])
            heading = intent if give_heading else 0.0
            velocity = (result.velocity[0], result.velocity[2])
            x, _, _ = brains[0].features(result.scan, velocity, heading)
            action = brains[0].act(x)
            lesson = teacher.intervene(
                action, result.scan, sim.laser.bearings, sim.laser.max_range, intent, velocity
            )
            if lesson is not None:
                for brain in brains:
                    brain.learn(result.scan, velocity, heading, lesson)
                for key, value in zip(log, (result.scan, velocity, heading, lesson), strict=True):
                    log[key].append(np.asarray(value, dtype=np.float64))
                action = lesson
            result = sim.step(action)
            if math.hypot(*(np.asarray(goal) - result.pose[:2])) < 0.5 or result.collision:
                break
        episode += 1
    return {k: np.array(v) for k, v in log.items()}


def brain_with_headings(ctx: Context, bar, teacher: Oracle = GOAL_TEACHER, **options) -> Brain:
    """A brain taught on scenarios-16 with goal headings in its context (thesis Example 3),
    as the goal-directed experiments use it: 2,000 samples, 600 with ``--quick``.

    It senses no farther than the attention threshold (``reach`` = T). With nothing nearer
    than T, eq. 5.5 attends to every reading, and the raw scan of an open room, readings of
    2-50 m, lies far from all of the 2,000 contexts taught in the narrow scenes (8 of them
    see nothing within 2 m): the nearest prototype is then chosen by the far walls, not by the
    heading, and the robot overshoots or circles its goal. Cut at T, every open view is the
    same and the heading decides: ``navigate`` over seeds 0-7 reached 29 of 32 goals as
    measured, 32 of 32 cut at T (cut at 4 m: 29, with 3 collisions)."""
    task = bar.add_task("teaching a brain on scenarios-16 with goal headings", total=1)
    brain = new_brain(THRESHOLD, reach=THRESHOLD)
    samples = 600 if ctx.quick else 2000
    teach([brain], ctx, samples, give_heading=True, teacher=teacher, **options)
    bar.advance(task)
    return brain


def drivers(brain: Brain, **body) -> dict[str, dict]:
    """The drivers the navigation experiments compare, as the keyword arguments that make
    :func:`drive` use each: the learned navigator (``brain``), the dynamic window baseline and
    the scripted teacher itself (``body``: another footprint and limits for both)."""
    return {
        "learned": {"brain": brain},
        "dwa": {"brain": None, "controller": DynamicWindow(**body)},
        "oracle": {"brain": None, "controller": Oracle(**body)},
    }


def leave_one_out(log: dict, attention: float | None, bins: int = 10) -> np.ndarray:
    """Mean absolute error of (v, omega) over the held-out bins (each tree trained on the
    other nine, in the order the samples were taught)."""
    n = len(log["action"])
    folds = np.array_split(np.arange(n), bins)
    errors = []
    for held in folds:
        brain = new_brain(attention)
        train = np.setdiff1d(np.arange(n), held)
        for i in train:
            brain.learn(log["scan"][i], log["velocity"][i], log["heading"][i], log["action"][i])
        for i in held:
            x, _, _ = brain.features(log["scan"][i], log["velocity"][i], log["heading"][i])
            errors.append(np.abs(brain.act(x) - log["action"][i]))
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
        pose = (float(p[0]), float(p[1]), math.remainder(yaw + rng.uniform(-0.3, 0.3), math.tau))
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
        draw_trajectory(ax, r.trajectory, lw=0.6)
        ax.set_title(
            f"{name.replace('_', ' ')}: {long_run / 60:.0f} min, {r.collisions} collisions",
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
