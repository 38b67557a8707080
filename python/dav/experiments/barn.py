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
plans for the centre of a robot of the body's inscribed radius and the teacher's creep margin
(:data:`PLANNED_RADIUS`, ``GridPlanner(inflation=...)``).
Five drivers follow that planner: the learned navigator, the same brain slowing down where its
context lies far from anything taught or its nearest lessons disagree on the turn (``cautious``:
:class:`~dav.nav.caution.Caution`), the same brain behind the motor gate's innate veto
(``guarded``: :class:`~dav.nav.guard.Guard` at its horizon and margin, with the passing arc
nearest to the brain's action when no primed action passes), the dynamic window baseline and
the scripted teacher.

The learned navigator is taught as the learning-based entries of the benchmark are, on the 250
worlds outside the test subset (:data:`TRAINING_WORLDS`; ``--quick``: 12 of them, one pass): in
each, in turn, the brain drives from the start towards the goal on the same laser-built plan
while the teacher imposes its action whenever the brain's is unsafe or off the mark (thesis
5.4's on-line teaching; in the learning literature, DAgger's states visited by the learner), a
visit ending at the goal, at a collision, after 100 s or once the robot has stood for 4 s
(:data:`STOOD`). The teacher's stands are executed but not learned (:data:`LEARNS_STANDS`).
Then the brain rehearses (:data:`REHEARSALS`): one pass more without the teacher, driving
behind the innate veto and learning each action the veto released instead of its own.
Its settings (the brain's attention threshold and reach, the passes over the worlds, the
standing that ends a visit, whether stands are learned, the veto's fallback, the caution's
distance, the scan's nearness and widening) were chosen by
``bench/barn_tuning.py``, on a brain taught on 225 of those worlds and driven on the other 25
(:data:`TUNING_WORLDS`).
"""

from __future__ import annotations

import csv
import functools
import math
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from dav.experiments.lessons import visit_scene
from dav.experiments.parallel import map_runs
from dav.experiments.runner import Context, Report
from dav.nav import presets
from dav.nav.caution import Caution
from dav.nav.drive import Episode, drive
from dav.nav.dwa import DynamicWindow
from dav.nav.guard import Guard
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.nav.planner import GridPlanner
from dav.plotting import figure, save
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


# Chosen on BARN's tuning split (bench/barn_tuning.py; none of its worlds is in the test
# subset). The teacher keeps 0.1 m and creeps through a gap at 0.05 m, leaves a place where
# it stands nearer than that by an arc that comes no nearer (where the brain drove it), and
# lets through a brain's action only within 0.12 m/s and 0.18 rad/s of its own; the window's
# speed follows the clutter and, able to move, it moves.
BARN_TEACHER = Oracle(  # teaches, and drives itself (where its tolerances play no part)
    JACKAL, margin=0.1, creep_margin=0.05, tolerance_v=0.12, tolerance_omega=0.18, no_nearer=True
)
BARN_DWA = DynamicWindow(
    JACKAL, margin=0.05, horizon=1.0, slow_clearance=3.0, slowest=0.05, keep_moving=True
)
# The planner plans for the centre of a body that keeps the teacher's creep margin: a plan
# through a gap only the bare body fits leaves the teacher circling at its mouth.
PLANNED_RADIUS = JACKAL.footprint.width / 2 + BARN_TEACHER.creep_margin
BARN_GUARD = Guard(JACKAL, nearest=True)  # the innate veto; when no primed action passes,
# the passing arc nearest to the brain's (bench/barn_tuning.py --guards)
# The brain driving alone slows down where its context lies farther than 0.4 from anything
# taught, as it does before most of its collisions, and by half again where its 5 nearest
# lessons turn both ways (bench/barn_tuning.py --cautions, and --widenings for the distance
# of the widened brain).
BARN_CAUTION = Caution(distance=0.4, neighbours=5)


def barn_world(index: int, folder: Path | None):
    """World ``index``: the package's, or ``folder``'s ``barn-NNN.yaml``."""
    name = name_of(index)
    return load_world(name if folder is None else folder / f"{name}.yaml")


def laser_planner(world) -> GridPlanner:
    """The planner of a robot told nothing but its goal: an empty map of the world's extent,
    filled from the laser as it drives, planning for a body of :data:`PLANNED_RADIUS`."""
    empty = replace(world, walls=(), obstacles=())
    return presets.planner(empty, inflation=PLANNED_RADIUS)


TEST_WORLDS = list(range(0, 300, 6))  # the benchmark's 50-world test subset
TRAINING_WORLDS = [w for w in range(300) if w % 6]  # the 250 others, to teach on
TUNING_WORLDS = list(range(1, 300, 12))  # 25 training worlds held out while choosing settings
TEACHING_PASSES = 2  # over the training worlds (bench/barn_tuning.py)
SECONDS = 100.0  # the benchmark's time limit, and a teaching visit's
# A teaching visit also ends once the robot has stood this long (s): boxed in, the teacher
# has nothing to teach but standing (bench/barn_tuning.py).
STOOD = 4.0
# After the teacher's passes, one more in which the brain drives behind the innate veto and
# learns each action it released instead of its own (bench/barn_tuning.py --rehearsals).
REHEARSALS = 1
# The teacher's stands are held, not taught: where the teacher stands the robot is boxed in,
# and a brain that learned it stands wherever it comes to rest (bench/barn_tuning.py).
LEARNS_STANDS = False
# The brain senses its scan as nearness 1/r: a nearest-prototype brain then tells apart the
# scenes that differ near it, where collisions are decided (bench/barn_tuning.py).
NEARNESS = 1.0
# Each reading the brain senses is the nearest of the 2 WIDEN + 1 beams around it (Brain's
# widen, 25 degrees either side): a gap the body cannot pass reads closed, so contexts differ
# by where the body can go (bench/barn_tuning.py --widenings).
WIDEN = 50


def standing_for(run: Episode, seconds: float | None):
    """``enough()`` for :func:`visit_scene`: whether the robot has stood still (no speed, no
    turn) for the last ``seconds``; never with None."""
    cycles, still = math.inf if seconds is None else round(seconds / run.dt), 0

    def enough() -> bool:
        nonlocal still
        v, _, w = run.result.velocity
        still = still + 1 if abs(v) < 0.01 and abs(w) < 0.01 else 0
        return still >= cycles

    return enough


def teach_on_worlds(
    brain: Brain,
    worlds,
    *,
    passes: int,
    seed: int,
    folder: Path | None = None,
    on_visit=None,
    stood: float | None = STOOD,
    learns_stands: bool = LEARNS_STANDS,
    rehearsals: int = REHEARSALS,
) -> Brain:
    """Teaches ``brain`` on each of ``worlds`` in turn, ``passes`` times over (see the module
    docstring); the simulators' seeds are drawn from ``seed``. A visit ends early once the
    robot has stood for ``stood`` seconds (None: never); the teacher's stands are learned only
    with ``learns_stands``. Then ``rehearsals`` passes more without the teacher, the brain
    driving behind the innate veto and learning each action it released instead of its own
    (``Episode(learns_vetoes=True)``). ``on_visit(episode)`` is called after each visit
    (progress, and the :class:`~dav.nav.drive.Episode`'s counts)."""
    for p in range(passes + rehearsals):
        lessons = (
            {"teacher": BARN_TEACHER}
            if p < passes
            else {"guard": BARN_GUARD, "learns_vetoes": True}
        )
        for w in worlds:
            world = barn_world(w, folder)
            sim = Simulator(world, seed=seed * 1_000_000 + p * 1000 + w, robot=JACKAL)
            run = Episode(
                sim,
                brain,
                goal=world.goals["G1"],
                goal_radius=1.0,
                planner=laser_planner(world),
                scope=5.0,
                learns_stands=learns_stands,
                **lessons,
            )
            visit_scene(run, int(SECONDS / run.dt), standing_for(run, stood))
            if on_visit is not None:
                on_visit(run)
    return brain


@functools.lru_cache(maxsize=1)
def _loaded(path: str, stamp: tuple[int, int]) -> Brain:
    return Brain.load(path)


def taught_brain(path) -> Brain:
    """The brain saved at ``path``, loaded once a process for all its runs (loading one of 250
    worlds' lessons costs more than a run): a drive without a teacher leaves it as it was.
    ``stamp`` (the file's time and size) makes a file saved again load again."""
    info = os.stat(path)
    return _loaded(str(path), (info.st_mtime_ns, info.st_size))


def drive_world(index, driver, brain_path, seed, folder, on_cycle=None):
    """One run of ``driver`` in world ``index`` by the benchmark's rules: (its world, its
    :class:`RunResult`); ``on_cycle`` sees every cycle."""
    world = barn_world(index, folder)
    sim = Simulator(world, seed=seed, robot=JACKAL)
    planner = laser_planner(world)
    goal = world.goals["G1"]
    brain = controller = guard = caution = None
    if driver == "dwa":
        controller = BARN_DWA
    elif driver == "oracle":
        controller = BARN_TEACHER
    else:
        brain = taught_brain(brain_path)
        guard = BARN_GUARD if driver == "guarded" else None
        caution = BARN_CAUTION if driver == "cautious" else None
    r = drive(
        sim,
        brain,
        controller=controller,
        guard=guard,
        caution=caution,
        seconds=SECONDS,
        goal=goal,
        goal_radius=1.0,
        planner=planner,
        scope=5.0,
        on_cycle=on_cycle,
    )
    return world, r


def one_run(args) -> dict:
    index, run, driver, brain_path, seed, folder = args
    vetoes = []  # each cycle's Cycle.veto: what the innate veto released instead, if anything
    world, r = drive_world(index, driver, brain_path, seed, folder, lambda c: vetoes.append(c.veto))
    counts = {f"veto_{kind}": vetoes.count(kind) for kind in VETOES}
    return {"world": index, "run": run, "cycles": len(vetoes)} | counts | outcome(world, r)


def outcome(world, r) -> dict:
    """A run's outcome in ``world`` by the benchmark's rules (the module docstring)."""
    ot = world.benchmarks["barn"]["path_length_m"] / 2.0
    score = {c: float(r.success) * ot / float(np.clip(r.time, c * ot, 8 * ot)) for c in (2, 4)}
    return {
        "success": r.success,
        "collision": r.collisions > 0,
        "timeout": not r.success and r.collisions == 0,
        "time": r.time,
        "score": score[2],
        "score_4ot": score[4],
    }


def check_folder(folder: Path) -> None:
    """Raises ValueError naming the first world of the benchmark that ``folder`` lacks (the
    test subset is driven, the others are taught on)."""
    for index in sorted(TEST_WORLDS + TRAINING_WORLDS):
        if not (folder / f"{name_of(index)}.yaml").is_file():
            role = "the test subset" if index in TEST_WORLDS else "teaching"
            raise ValueError(f"{folder} has no {name_of(index)}.yaml ({role} needs it)")


def run(ctx: Context) -> Report:
    worlds = TEST_WORLDS[: 5 if ctx.quick else 50]
    runs = 1 if ctx.quick else 10
    teaching, passes = (
        (TRAINING_WORLDS[:12], 1) if ctx.quick else (TRAINING_WORLDS, TEACHING_PASSES)
    )
    clock = time.perf_counter()
    with ctx.progress() as bar:
        task = bar.add_task(
            f"teaching on {len(teaching)} training worlds, {passes} passes"
            f" and {REHEARSALS} rehearsal behind the veto",
            total=len(teaching) * (passes + REHEARSALS),
        )
        held = imposed = rehearsed = 0  # the teacher's stands held, its lessons; the veto's

        def visited(run: Episode) -> None:
            nonlocal held, imposed, rehearsed
            held, imposed = held + run.held, imposed + run.imposed
            rehearsed += run.rehearsed
            bar.advance(task)

        brain = teach_on_worlds(
            presets.goal_brain(nearness=NEARNESS, widen=WIDEN),
            teaching,
            passes=passes,
            seed=ctx.seed,
            folder=ctx.worlds,
            on_visit=visited,
        )
        brain_path = ctx.out / "brain-barn.dav"
        brain.save(brain_path)
        metrics, rows = {"teaching_wall_seconds": time.perf_counter() - clock}, []
        for driver in DRIVERS:
            clock = time.perf_counter()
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
            for w, rs in sorted(per_world.items()):
                rows.append({"world": w, "driver": driver} | per_world_row(rs))
            for key in ("success", "collision", "timeout", "score", "score_4ot"):
                metrics[f"{driver}_{key}"] = float(
                    np.mean([np.mean([r[key] for r in rs]) for rs in per_world.values()])
                )
            times = [r["time"] for r in results if r["success"]]
            metrics[f"{driver}_time"] = float(np.mean(times)) if times else float("nan")
            if driver == "guarded":  # how much of its driving was the veto's, not the brain's
                cycles = sum(r["cycles"] for r in results)
                for kind in VETOES:
                    vetoed = sum(r[f"veto_{kind}"] for r in results)
                    metrics[f"guarded_veto_{kind}"] = vetoed / cycles
                metrics["guarded_vetoed"] = sum(metrics[f"guarded_veto_{k}"] for k in VETOES)
            metrics[f"{driver}_wall_seconds"] = time.perf_counter() - clock
    metrics["worlds"], metrics["runs_per_world"] = len(worlds), runs
    metrics["taught_worlds"], metrics["taught_samples"] = len(teaching), brain.samples
    metrics["held_stands"] = held / max(held + imposed, 1)  # of the teacher's interventions
    metrics["rehearsed_samples"] = rehearsed  # of taught_samples, the veto's releases learned
    write_per_world(ctx.out / "per-world.csv", rows)
    notes = {
        f"dwa_{k}": f"published DWA (move_base, Gazebo): {v}" for k, v in PUBLISHED_DWA.items()
    }
    return Report(metrics=metrics, thesis={}, notes=notes, plots=[plot_per_world(ctx.out, rows)])


DRIVERS = {
    "learned": "learned navigator",
    "cautious": "learned, slow where unfamiliar",
    "guarded": "learned, innate veto",
    "dwa": "our dynamic window",
    "oracle": "teacher",
}
OUTCOMES = ("success", "collision", "timeout")
# what the innate veto releases instead of the brain's action (Guard.release): another primed
# context's action, one's turn on the spot, the fan's nearest passing arc, a stop
VETOES = ("primed", "turn", "fan", "stop")


def per_world_row(results: list[dict]) -> dict:
    """A world's rates of each outcome over its runs, and its successes' mean time (s)."""
    row = {k: float(np.mean([r[k] for r in results])) for k in OUTCOMES}
    times = [r["time"] for r in results if r["success"]]
    return row | {"time": round(float(np.mean(times)), 2) if times else float("nan")}


def write_per_world(path: Path, rows: list[dict]) -> None:
    """Each driver's outcome rates and time in each test world, one CSV row a (world, driver)."""
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, ["world", "driver", *OUTCOMES, "time"])
        writer.writeheader()
        writer.writerows(rows)


def plot_per_world(out: Path, rows: list[dict]) -> Path:
    """The drivers' success, collision and timeout rates world by world, stacked."""
    fig, axes = figure(ncols=1, width=10.0, height=1.2 + 1.4 * len(DRIVERS))
    ax = axes[0]
    colours = {"success": "tab:green", "collision": "tab:red", "timeout": "tab:grey"}
    worlds = sorted({r["world"] for r in rows})
    for i, driver in enumerate(DRIVERS):
        mine = {r["world"]: r for r in rows if r["driver"] == driver}
        bottom = np.zeros(len(worlds))
        for key in OUTCOMES:
            rate = np.array([mine[w][key] if w in mine else 0.0 for w in worlds])
            label = key if i == 0 else None
            ax.bar(
                np.arange(len(worlds)),
                rate * 0.8,
                0.8,
                bottom=i + bottom,
                color=colours[key],
                label=label,
            )
            bottom += rate * 0.8
    ax.set_yticks(np.arange(len(DRIVERS)) + 0.4, list(DRIVERS.values()))
    ax.set_xticks(np.arange(len(worlds)), [str(w) for w in worlds], fontsize=5, rotation=90)
    ax.set_xlabel("test world")
    ax.legend(fontsize=7, ncols=3, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    return save(fig, out / "per-world.png")
