"""Experiment ``wall-following``: Dav's range-based navigation along a loop (thesis 4.3.1).

1. Teaching on ``msu-floor2`` (Fig. 4.4): the robot drives the loop on what it has learned
   while the scripted teacher stands by. Near each of the five corners (within
   ``CORNER_RADIUS``) the teacher demonstrates, imposing its action every cycle until the
   corner holds its quota of samples (400); elsewhere it imposes only when the robot's action
   is wrong, the straight sections' quota being 215 (thesis: 2,215 samples, 215 on the
   straights, 400 at each corner). The context is the range image and the velocity, no
   heading: the loop is followed from what the laser sees (settings:
   :meth:`dav.nav.navigator.Brain.for_teaching`). Teaching stops when every quota is full,
   or after an hour of simulated time.
2. Leave one corner out (Fig. 4.7): the samples fall into six bins (five corners, the
   straights); each corner's bin is predicted by a tree taught on the other five.
3. Floor to floor (Fig. 4.8): on ``msu-floor3`` the teacher drives the loop and labels every
   cycle with its action (the thesis's 4,747 manually labelled samples); the floor-2 brain
   predicts them.
4. Autonomous runs on ``msu-floor3`` (Fig. 4.9): the brain alone drives the loop (laps,
   time per pass, minimum clearance, collisions), and a long run among passers-by walking the
   loop the other way and stepping aside to pass the robot (thesis: 3.5 hours, no collision).

Errors are Euclidean distances between the true and predicted (v, omega). The thesis does not
define its "normalized mean square error"; it states the output ranges (v in [0, 1], omega in
[-pi/2, pi/2]) just before it, so ``*_nmse`` is the mean square error of the outputs scaled by
those ranges, beside the thesis's figure. The stricter ``*_nmse_variance`` divides the mean
square error by the spread of the outputs, mean |y - mean y|^2 (scaled alike), taken over the
whole data set of the test (all the taught samples, or all the floor-3 labels; the spread
within one corner's bin is too small to normalise by): 1 is no better than the mean action.
``--quick`` scales the quotas and the durations down by ten and more.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import shapely

from dav.experiments.runner import Context, Report
from dav.nav.drive import Episode
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.nav.route import Route
from dav.plotting import figure, save
from dav.world import load_world
from dav.world.draw import draw_trajectory, draw_world
from dav.world.model import Person
from dav.world.sim import Simulator

CORNER_RADIUS = 3.0  # m: a sample this close to a corner belongs to that corner's bin
QUOTAS = {"straight": 215} | {f"corner{k}": 400 for k in range(1, 6)}
OUTPUT_SCALE = np.array([1.0, math.pi])  # ranges of v and omega (thesis 4.3.1)


class QuotaTeacher:
    """The scripted teacher of step 1: demonstrates near corners until their quota is full,
    corrects only wrong actions elsewhere; remembers the bin of every sample it gives."""

    def __init__(self, sim: Simulator, corners: dict[str, np.ndarray], quotas: dict[str, int]):
        self.sim, self.corners, self.quotas = sim, corners, quotas
        self.oracle = Oracle()
        self.counts = dict.fromkeys(quotas, 0)
        self.bins: list[str] = []

    def bin_of(self, pose) -> str:
        for name, c in self.corners.items():
            if math.hypot(pose[0] - c[0], pose[1] - c[1]) <= CORNER_RADIUS:
                return name
        return "straight"

    @property
    def full(self) -> bool:
        return all(self.counts[b] >= q for b, q in self.quotas.items())

    def intervene(self, robot_action, ranges, bearings, max_range, heading, velocity):
        b = self.bin_of(self.sim.pose)
        if b != "straight" and self.counts[b] < self.quotas[b]:
            lesson = self.oracle.action(ranges, bearings, max_range, heading, velocity)
        else:
            lesson = self.oracle.intervene(
                robot_action, ranges, bearings, max_range, heading, velocity
            )
        if lesson is not None:
            self.counts[b] += 1
            self.bins.append(b)
        return lesson


def teach(world, seconds: float, quotas: dict[str, int], seed: int, brain: Brain | None = None):
    """Step 1: returns the brain (default: ``Brain.for_teaching(loop=True)``), the samples
    (z, velocity, action), their bins and the run."""
    sim = Simulator(world, seed=seed)
    brain = brain if brain is not None else Brain.for_teaching(loop=True)
    corners = {k: np.asarray(v) for k, v in world.goals.items() if k.startswith("corner")}
    teacher = QuotaTeacher(sim, corners, quotas)
    route = Route(world.meta["loop"])
    run = Episode(sim, brain, route=route, heading_in_context=False, teacher=teacher)
    samples = []
    while sim.time < seconds and not teacher.full:
        c = run.cycle()
        if c.source == "teacher":
            samples.append((c.scan, c.velocity, c.action))
    return brain, samples, teacher.bins, run


def fresh_brain(samples) -> Brain:
    brain = Brain.for_teaching(loop=True)
    for ranges, v, a in samples:
        brain.learn_one(ranges, v, 0.0, a)
    return brain


def errors(brain: Brain, samples) -> tuple[np.ndarray, np.ndarray]:
    """(true, predicted) actions of the samples, by the brain."""
    true = np.array([a for _, _, a in samples])
    pred = np.array([brain.predict_one(r, v, 0.0) for r, v, _ in samples])
    return true, pred


def nmse(true: np.ndarray, pred: np.ndarray, population: np.ndarray | None = None) -> dict:
    """{"nmse": range-scaled MSE, "nmse_variance": that over the range-scaled spread of
    ``population`` (default: ``true``)} (see the module docstring)."""
    t, p = true / OUTPUT_SCALE, pred / OUTPUT_SCALE
    pop = t if population is None else population / OUTPUT_SCALE
    mse = float(np.mean(np.sum((t - p) ** 2, axis=1)))
    spread = float(np.mean(np.sum((pop - pop.mean(axis=0)) ** 2, axis=1)))
    return {"nmse": mse, "nmse_variance": mse / spread}


def label(world, n: int, seed: int):
    """Step 3: the teacher drives the loop; every cycle is a labelled sample (scan, v, action)."""
    sim = Simulator(world, seed=seed)
    route = Route(world.meta["loop"])
    run = Episode(sim, None, controller=Oracle(), route=route)
    samples = []
    for _ in range(n):
        r = run.result
        velocity = (float(r.velocity[0]), float(r.velocity[2]))
        c = run.cycle()
        samples.append((r.scan, velocity, c.action))
    return samples


def passers_by(loop, n: int, rng: np.random.Generator, offset: float = 0.6) -> tuple:
    """People walking the loop the other way, ``offset`` to the side of its centre line, who
    step aside (up to 1 m) to get past the robot, as passers-by do."""
    ring = shapely.LinearRing(loop).offset_curve(offset, join_style="mitre")
    pts = np.asarray(ring.coords)[::-1]
    line = shapely.LineString(pts)
    people = []
    for k in range(n):
        s = line.length * k / n
        start = np.asarray(line.interpolate(s).coords[0])
        after = [p for p in pts if line.project(shapely.Point(p)) > s]
        before = [p for p in pts if line.project(shapely.Point(p)) <= s]
        path = np.vstack([start, *after, *before[1:], start])
        people.append(Person(path=path, speed=float(rng.uniform(0.5, 0.9)), sidestep=1.0))
    return tuple(people)


def autonomous(world, brain: Brain, seconds: float, seed: int, laps: float | None = None):
    """Step 4: the brain alone on the loop; collisions are counted, not stopped at."""
    sim = Simulator(world, seed=seed)
    route = Route(world.meta["loop"])
    run = Episode(sim, brain, route=route, heading_in_context=False)
    lap_times = []
    while sim.time < seconds and (laps is None or route.laps < laps):
        run.cycle()
        if route.laps >= len(lap_times) + 1:
            lap_times.append(sim.time)
    return run, route, lap_times


def histograms(axes, true: np.ndarray, pred: np.ndarray, case: str, scores: dict, thesis):
    """The errors of v (m/s) and of omega (rad/s) apart, titled with the range-scaled MSE
    beside the thesis's figure, flagged when no better than the mean action."""
    worse = scores["nmse_variance"] >= 1.0
    for ax, k, unit, name in zip(axes, (0, 1), ("m/s", "rad/s"), ("v", "omega"), strict=True):
        err = np.abs(true[:, k] - pred[:, k])
        ax.hist(err, bins=np.linspace(0, max(0.1, float(err.max())), 31), color="0.4")
        ax.set(xlabel=f"|true - predicted {name}| ({unit})", ylabel="samples")
        ax.set_title(
            f'{case}: {name}\nrange-scaled MSE {scores["nmse"]:.4f} (thesis "nMSE" {thesis})'
            + ("\nWORSE THAN THE MEAN ACTION" if worse else ""),
            fontsize=8,
            color="tab:red" if worse else "black",
        )


def run(ctx: Context) -> Report:
    floor2, floor3 = load_world("msu-floor2"), load_world("msu-floor3")
    scale = 0.1 if ctx.quick else 1.0
    quotas = {k: max(1, round(q * scale)) for k, q in QUOTAS.items()}
    n_labelled = 500 if ctx.quick else 4747
    long_seconds = 300.0 if ctx.quick else 3.5 * 3600
    metrics: dict[str, float] = {}
    with ctx.progress() as bar:
        task = bar.add_task("teaching on msu-floor2", total=None)
        cap = 600.0 if ctx.quick else 3600.0
        brain, samples, bins, taught = teach(floor2, cap, quotas, ctx.seed)
        bar.update(task, total=1, completed=1)
        metrics["samples"] = len(samples)
        for b in QUOTAS:
            metrics[f"samples_{b}"] = bins.count(b)
        metrics["teaching_minutes"] = taught.sim.time / 60
        metrics["teaching_collisions"] = taught.collisions

        corners = [b for b in QUOTAS if b != "straight"]
        everything = np.array([a for _, _, a in samples])
        task = bar.add_task("leave one corner out", total=len(corners))
        loo_true, loo_pred = [], []
        for c in corners:
            train = [s for s, b in zip(samples, bins, strict=True) if b != c]
            test = [s for s, b in zip(samples, bins, strict=True) if b == c]
            if test:
                t, p = errors(fresh_brain(train), test)
                loo_true.append(t)
                loo_pred.append(p)
                metrics[f"loo_{c}_nmse"] = nmse(t, p, everything)["nmse"]
            bar.advance(task)
        loo_true, loo_pred = np.vstack(loo_true), np.vstack(loo_pred)
        loo_dist = np.linalg.norm(loo_true - loo_pred, axis=1)
        metrics |= {f"loo_{k}": v for k, v in nmse(loo_true, loo_pred, everything).items()}
        metrics["loo_mean_error"] = float(loo_dist.mean())

        task = bar.add_task("labelled samples on msu-floor3", total=1)
        labelled = label(floor3, n_labelled, ctx.seed + 1)
        t3, p3 = errors(brain, labelled)
        floor3_dist = np.linalg.norm(t3 - p3, axis=1)
        metrics["floor3_samples"] = len(labelled)
        metrics |= {f"floor3_{k}": v for k, v in nmse(t3, p3).items()}
        metrics["floor3_mean_error"] = float(floor3_dist.mean())
        bar.advance(task)

        task = bar.add_task("driving msu-floor3 alone", total=1)
        alone, route, lap_times = autonomous(floor3, brain, 1800.0, ctx.seed + 2, laps=2.0)
        metrics["floor3_laps"] = route.laps
        metrics["floor3_pass_minutes"] = lap_times[0] / 60 if lap_times else math.nan
        metrics["floor3_collisions"] = alone.collisions
        metrics["floor3_min_clearance"] = alone.least
        bar.advance(task)

        task = bar.add_task(f"{long_seconds / 3600:.2f} h among passers-by", total=1)
        crowd = dataclasses.replace(floor3, people=passers_by(floor3.meta["loop"], 6, ctx.rng(3)))
        long_run, long_route, _ = autonomous(crowd, brain, long_seconds, ctx.seed + 3)
        metrics["long_run_hours"] = long_run.sim.time / 3600
        metrics["long_run_laps"] = long_route.laps
        metrics["long_run_collisions"] = long_run.collisions
        metrics["long_run_min_clearance"] = long_run.least
        bar.advance(task)

    fig, axes = figure(ncols=4, width=3.3, height=3.4)
    scores = {k: metrics[f"loo_{k}"] for k in ("nmse", "nmse_variance")}
    histograms(axes[:2], loo_true, loo_pred, "leave one corner out", scores, 0.117)
    scores = {k: metrics[f"floor3_{k}"] for k in ("nmse", "nmse_variance")}
    histograms(axes[2:], t3, p3, "floor 2 -> floor 3", scores, 0.086)
    plots = [save(fig, ctx.out / "error-histograms.png")]
    fig, axes = figure(ncols=2, width=5.5, height=4.0)
    draw_world(axes[0], floor2)
    draw_trajectory(axes[0], np.array(taught.poses), label="driven while taught")
    axes[0].set_title(f"teaching on msu-floor2: {len(samples)} samples (thesis 2,215)", fontsize=9)
    draw_world(axes[1], floor3)
    draw_trajectory(axes[1], np.array(alone.poses), label="driven by the brain alone")
    axes[1].set_title(
        f"msu-floor3 alone: {route.laps:.2f} laps, {alone.collisions} collisions "
        "(thesis: the loop, none)",
        fontsize=9,
    )
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
    plots.append(save(fig, ctx.out / "trajectories.png"))
    brain.save(ctx.out / "brain-floor2")

    thesis = {
        "samples": 2215,
        "samples_straight": 215,
        "loo_nmse": 0.117,
        "floor3_nmse": 0.086,
        "floor3_collisions": 0,
        "floor3_min_clearance": 0.5,
        "floor3_pass_minutes": 37.0,
        "long_run_hours": 3.5,
        "long_run_collisions": 0,
    } | {f"samples_corner{k}": 400 for k in range(1, 6)}
    notes = {
        "loo_nmse": "range-scaled MSE; the thesis does not define its nMSE (see loo_nmse_variance)",
        "floor3_nmse": "range-scaled MSE (see floor3_nmse_variance)",
        "floor3_pass_minutes": "thesis floor is 136 x 116 m; ours 50 x 30 m, so not comparable",
        "floor3_min_clearance": "thesis: about 50 cm in the worst case, a narrow corridor",
    }
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
