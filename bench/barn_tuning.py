"""How BARN's drivers were set: their choices on 25 training worlds outside the test subset.

The tuning split of the BARN experiment (issue 13): the learned navigator is taught, as
``dav experiment barn`` teaches it, on the 225 training worlds that are not tuning worlds, and
driven on the 25 tuning worlds (1, 13, ..., 289), 2 runs each, alone and behind the innate
veto; the teacher's creep margin with the planner's radius, and the dynamic window's speed rule
and whether it may stand, are chosen on the same 25 worlds, 8 runs each. None sees a world of
the test subset (0, 6, ..., 294), which the experiment reports. Rows: the learned navigator
with each choice undone (the teacher's stands learned as its other actions are; teaching visits
that run on while the robot stands, or end after 1 or 2 s of it; one pass over the worlds, or
three; the brain's attention threshold and reach at 3 m instead of T = 2 m; leaves of 16 or 8
prototypes instead of 32; a teacher that lets more of the brain's own through, or keeps a wider
berth with a plan for it; the context's heading or velocity weighed more or less; the scan
sensed as its ranges or as 1/r^2 instead of its nearness 1/r), the teacher under six creep
margins and radii, the window under seven rules. Reports success, collision and the 2 OT score.
About 75 minutes on two cores (timed before the brains rehearsed, stop 43); ``--brains``
runs only the navigator's rows (about 65 minutes),
``--drivers`` only the teacher's and the window's (about 8 minutes). With ``--guards`` it runs
only the brain taught as the experiment teaches, driven behind the veto as the experiment
drives it (the passing arc nearest to the brain's when no primed action passes) and with each
choice undone (a stop instead, other horizons and margins; about 8 minutes, one core). With
``--cautions`` it drives that brain alone (driver ``cautious``) under each caution of CAUTIONS
(its distance, and whether the speed is cut where the nearest neighbours turn both ways; the
rows named "widened", since stop 42, move each of the experiment's caution settings in turn;
those named "mean of 5", since stop 43, measure the unfamiliarity by the 5 nearest)
and without one, 6 runs a world (about 20 minutes on two cores; ``--rows widened`` about 4).
With ``--widenings`` it teaches a brain for each width of WIDENINGS (the scan eroded over that
many beams either side, ``Brain(widen=...)``) and drives it alone, behind the veto and
cautious at each distance of WIDENED_CAUTIONS, 6 runs a world (about 25 minutes on two cores).
With ``--collisions`` it drives the brain taught as the experiment teaches alone and
cautious, 6 runs a world, reports their success, collision and score, and tells of each
collision what the robot was doing (its executed speed and turn), which part of its footprint
was nearest an obstacle, whether the teacher, asked in the last cycle, would have let the
brain's action through, and whether the teacher would have stood boxed in at any of the last
LOOK_BACK cycles (about 3 minutes).
With ``--rehearsals`` (since stop 43) it teaches the experiment's brain, rehearsed once over
the teaching worlds behind the veto, learning each action the veto released instead of its
own (``teach_on_worlds(rehearsals=1)``), and the same brain without the rehearsal, and drives
each alone, cautious and behind the veto, 6 runs a world (about 5 minutes on two cores).
``--seed N`` teaches with seed N instead of 100; ``--rows a,b`` runs only the rows whose names hold
``a`` or ``b``.

    python bench/barn_tuning.py [--brains | --drivers | --guards | --cautions | --widenings
                                 | --collisions | --rehearsals] [--seed 100] [--rows a,b]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import tempfile  # noqa: E402
from dataclasses import dataclass, field, replace  # noqa: E402
from multiprocessing import Pool  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dav import _core  # noqa: E402
from dav.experiments import barn  # noqa: E402
from dav.nav import presets  # noqa: E402
from dav.nav.caution import Caution  # noqa: E402
from dav.nav.guard import Guard  # noqa: E402

TEACH = [w for w in barn.TRAINING_WORLDS if w not in barn.TUNING_WORLDS]
RUNS = 2
SEED = 100  # the teaching seed (--seed N: another); the experiment teaches with seeds 0, 1, ...


@dataclass(frozen=True)
class Teaching:
    """How a row's brain is taught: the experiment's choices, but for the one the row undoes."""

    threshold: float = presets.THRESHOLD  # the brain's attention threshold, and its reach
    passes: int = barn.TEACHING_PASSES
    stood: float | None = barn.STOOD  # seconds standing that end a visit
    learns_stands: bool = barn.LEARNS_STANDS
    leaf: int = presets.LEAF_SIZE  # prototypes a leaf of the tree holds before it splits
    teacher: dict = field(default_factory=dict)  # changes to the experiment's teacher
    radius: float | None = None  # the planner's, if not the experiment's
    weights: dict = field(default_factory=dict)  # changes to the context parts' weights
    nearness: float = barn.NEARNESS  # the scan sensed as r^-p (0: the ranges)
    widen: int = barn.WIDEN  # each reading sensed as the nearest of the 2 widen + 1 around it
    rehearsals: int = barn.REHEARSALS  # passes behind the veto, learning what it released


BRAINS = {
    "as the experiment teaches (T 2 m, 2 passes, a visit ends after 4 s standing, "
    "stands held not learned, the scan sensed as 1/r, widened 50 beams, 1 rehearsal behind "
    "the veto)": Teaching(),
    "the teacher's stands learned too": Teaching(learns_stands=True),
    "visits run on while the robot stands": Teaching(stood=None),
    "a visit ends after 1 s standing": Teaching(stood=1.0),
    "a visit ends after 2 s standing": Teaching(stood=2.0),
    "one pass": Teaching(passes=1),
    "three passes": Teaching(passes=3),
    "T and reach 3 m": Teaching(threshold=3.0),
    "leaves of 16 prototypes": Teaching(leaf=16),
    "leaves of 8 prototypes": Teaching(leaf=8),
    "the teacher lets through more (0.25 m/s, 0.35 rad/s off its own; before)": Teaching(
        teacher={"tolerance_v": 0.25, "tolerance_omega": 0.35}
    ),
    "the teacher lets through still less (0.06 m/s, 0.09 rad/s)": Teaching(
        teacher={"tolerance_v": 0.06, "tolerance_omega": 0.09}
    ),
    "the teacher keeps 0.15 m and creeps at 0.1 m, planned for 0.315 m": Teaching(
        teacher={"margin": 0.15, "creep_margin": 0.1}, radius=0.315
    ),
    "the heading weighs 0.5 (1 in the experiment)": Teaching(weights={"theta": 0.5}),
    "the heading weighs 2": Teaching(weights={"theta": 2.0}),
    "the velocity weighs 0.1 (0.2 in the experiment)": Teaching(weights={"v": 0.1}),
    "the velocity weighs 0.4": Teaching(weights={"v": 0.4}),
    "the scan sensed as the ranges themselves (before)": Teaching(nearness=0.0),
    "no rehearsal behind the veto (before stop 43)": Teaching(rehearsals=0),
    "the scan sensed as 1/r^2 (1/r in the experiment)": Teaching(nearness=2.0),
}
TEACHERS = {  # name: (creep_margin, the planner's radius)
    "teacher creeping at 0.05 m, planned for 0.265 m (the experiment's)": (0.05, 0.265),
    "teacher at 0.1 m everywhere, planned for the body (0.215 m)": (None, 0.215),
    "teacher creeping at 0.05 m, planned for the body (0.215 m)": (0.05, 0.215),
    "teacher creeping at 0.03 m, planned for 0.245 m": (0.03, 0.245),
    "teacher creeping at 0.07 m, planned for 0.285 m": (0.07, 0.285),
    "teacher creeping at 0.05 m, planned for 0.315 m": (0.05, 0.315),
}
WINDOWS = {  # name: (slow_clearance, slowest, keep_moving)
    "window slow within 3 m, 5 %, keeps moving (the experiment's)": (3.0, 0.05, True),
    "window slow within 3 m, 5 %, may stand": (3.0, 0.05, False),
    "window at its top speed everywhere, keeps moving": (None, 1.0, True),
    "window slow within 2 m, 5 %, keeps moving": (2.0, 0.05, True),
    "window slow within 4 m, 5 %, keeps moving": (4.0, 0.05, True),
    "window slow within 3 m, 10 %, keeps moving": (3.0, 0.1, True),
    "window slow within 3 m, 2.5 %, keeps moving": (3.0, 0.025, True),
}
DRIVER_RUNS = 8  # the teacher's and the window's runs a world (no teaching to pay for)


GUARDS = {  # name: the veto's (horizon, margin, nearest)
    "behind the veto, 1 s, 0.05 m, nearest passing arc (the experiment's)": (1.0, 0.05, True),
    "behind the veto, 1 s, 0.05 m, stops when no primed action passes": (1.0, 0.05, False),
    "behind the veto, 0.5 s, 0.05 m, nearest": (0.5, 0.05, True),
    "behind the veto, 1.5 s, 0.05 m, nearest": (1.5, 0.05, True),
    "behind the veto, 1 s, 0.1 m, nearest": (1.0, 0.1, True),
}


@dataclass(frozen=True)
class MeanCaution(Caution):
    """A caution whose unfamiliarity is the mean distance of the ``neighbours`` nearest primed
    contexts (a k-nearest-neighbour novelty score) instead of the nearest's: a lone lesson
    near the context reads as unfamiliar as the scene around it (stop 43's rows)."""

    def unfamiliarity(self, primed) -> float:
        return float(np.mean([p.distance for p in primed[: self.neighbours]]))


CAUTIONS = {  # name: the caution (None: the brain alone, as taught)
    "alone, no caution": None,
    **{f"cautious beyond {d}": Caution(distance=d) for d in (0.4, 0.5, 0.6, 0.8, 1.0)},
    "cautious beyond 0.6, halved where 5 neighbours turn both ways (stop 25's experiment)": Caution(
        distance=0.6, neighbours=5
    ),
    "cautious beyond 0.6, halved where 7 turn both ways": Caution(distance=0.6, neighbours=7),
    "cautious beyond 0.6, halved where 10 turn both ways": Caution(distance=0.6, neighbours=10),
    "cautious beyond 0.6, 30 % kept where 5 turn both ways": Caution(
        distance=0.6, neighbours=5, torn=0.3
    ),
    "cautious beyond 0.8, halved where 5 turn both ways": Caution(distance=0.8, neighbours=5),
    "cautious beyond 0.8, halved where 7 turn both ways": Caution(distance=0.8, neighbours=7),
    # the widened brain's caution (stop 35's distance) with each of its other settings moved
    "widened: the experiment's, beyond 0.4, halved where 5 turn both ways": barn.BARN_CAUTION,
    "widened: 30 % kept where 5 turn both ways": replace(barn.BARN_CAUTION, torn=0.3),
    "widened: 70 % kept where 5 turn both ways": replace(barn.BARN_CAUTION, torn=0.7),
    "widened: halved where 3 turn both ways": replace(barn.BARN_CAUTION, neighbours=3),
    "widened: halved where 7 turn both ways": replace(barn.BARN_CAUTION, neighbours=7),
    "widened: slowest 10 % of the taught speed (20 %)": replace(barn.BARN_CAUTION, slowest=0.1),
    "widened: slowest 30 % of the taught speed": replace(barn.BARN_CAUTION, slowest=0.3),
    "widened: beyond 0.35": replace(barn.BARN_CAUTION, distance=0.35),
    "widened: beyond 0.45": replace(barn.BARN_CAUTION, distance=0.45),
    # the unfamiliarity measured as the mean distance of the 5 nearest (stop 43)
    **{
        f"widened, mean of 5 nearest beyond {d}": MeanCaution(distance=d, neighbours=5)
        for d in (0.45, 0.5, 0.6)
    },
}
CAUTION_RUNS = 6  # the rows differ by a few runs in 50: more runs a world

WIDENINGS = (0, 20, 35, 50)  # beams either side (Brain's widen), with --widenings
# each width's brain is driven alone, behind the veto and cautious at each of these distances
# (5 neighbours, halved where they turn both ways), CAUTION_RUNS runs a world
WIDENED_CAUTIONS = (0.4, 0.5, 0.6)


def tuning_runs(driver: str, brain_path: str | None, runs: int) -> list[tuple]:
    """The arguments of ``barn.one_run`` for each run on the tuning worlds."""
    return [
        (w, k, driver, brain_path, SEED * 100_000 + w * 10 + k, None)
        for w in barn.TUNING_WORLDS
        for k in range(runs)
    ]


def rates(results: list[dict]) -> dict:
    return {k: float(np.mean([r[k] for r in results])) for k in ("success", "collision", "score")}


def drive_tuning(driver: str, brain_path: str | None, runs: int = RUNS) -> dict:
    """Success, collision and score over the tuning worlds, ``runs`` runs each."""
    return rates([barn.one_run(job) for job in tuning_runs(driver, brain_path, runs)])


def taught(name: str, tmp: str) -> str:
    """The file of a brain taught on the tuning split's training worlds as ``name`` says."""
    how = BRAINS[name]
    # this process's BARN teacher and planner, which barn.teach_on_worlds and one_run use
    barn.BARN_TEACHER = replace(barn.BARN_TEACHER, **how.teacher)
    barn.PLANNED_RADIUS = how.radius or barn.PLANNED_RADIUS
    brain = presets.new_brain(
        how.threshold,
        reach=how.threshold,
        leaf=how.leaf,
        weights=how.weights,
        nearness=how.nearness,
        widen=how.widen,
    )
    barn.teach_on_worlds(
        brain,
        TEACH,
        passes=how.passes,
        seed=SEED,
        stood=how.stood,
        learns_stands=how.learns_stands,
        rehearsals=how.rehearsals,
    )
    path = str(Path(tmp) / "brain.dav")
    brain.save(path)
    return path


def learned(name: str) -> dict[str, dict]:
    """The brain taught as ``name`` says, alone and behind the experiment's veto."""
    with tempfile.TemporaryDirectory() as tmp:
        path = taught(name, tmp)
        return {
            f"{name}, alone": drive_tuning("learned", path),
            f"{name}, behind the veto": drive_tuning("guarded", path),
        }


UNREHEARSED = "no rehearsal behind the veto (before stop 43)"


def three_drivers(name: str) -> dict[str, dict]:
    """The brain taught as ``name`` says, alone, cautious and behind the veto, CAUTION_RUNS
    runs a world (``--rehearsals``)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = taught(name, tmp)
        drivers = {"learned": "alone", "cautious": "cautious", "guarded": "behind the veto"}
        return {f"{name}, {d}": drive_tuning(k, path, CAUTION_RUNS) for k, d in drivers.items()}


def guarded() -> dict[str, dict]:
    """The brain taught as the experiment teaches, behind each veto of GUARDS."""
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = taught(next(iter(BRAINS)), tmp)
        for name, (horizon, margin, nearest) in GUARDS.items():
            # this process's BARN veto, which barn.one_run drives
            barn.BARN_GUARD = Guard(barn.JACKAL, horizon=horizon, margin=margin, nearest=nearest)
            out[name] = drive_tuning("guarded", path)
    return out


def cautious_run(args) -> dict:
    """One run of :func:`cautions`: the brain alone, under that caution."""
    caution, run = args
    # this process's BARN caution, which barn.one_run drives
    barn.BARN_CAUTION = caution
    return barn.one_run(run)


def cautions(names: list[str]) -> dict[str, dict]:
    """The brain taught as the experiment teaches, alone under each caution of CAUTIONS
    ``names``."""
    with tempfile.TemporaryDirectory() as tmp:
        path = taught(next(iter(BRAINS)), tmp)
        runs = tuning_runs("cautious", path, CAUTION_RUNS)
        jobs = [(CAUTIONS[name], run) for name in names for run in runs]
        with Pool(2) as pool:
            results = pool.map(cautious_run, jobs)
    n = len(runs)
    return {name: rates(results[i * n : (i + 1) * n]) for i, name in enumerate(names)}


def widened(widen: int) -> dict[str, dict]:
    """The brain taught as the experiment teaches but sensing its scan widened by ``widen``
    beams, driven alone, behind the veto and under each of WIDENED_CAUTIONS."""
    name = f"widened by {widen} beams"
    BRAINS[name] = replace(Teaching(), widen=widen)
    drivers = {"alone": ("learned", None), "behind the veto": ("guarded", None)}
    for d in WIDENED_CAUTIONS:
        drivers[f"cautious beyond {d}"] = ("cautious", Caution(distance=d, neighbours=5))
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = taught(name, tmp)
        for how, (driver, caution) in drivers.items():
            barn.BARN_CAUTION = caution or barn.BARN_CAUTION
            results = [barn.one_run(run) for run in tuning_runs(driver, path, CAUTION_RUNS)]
            out[f"{name}, {how}"] = rates(results)
            print(f"{name}, {how}: {line(out[f'{name}, {how}'])}", flush=True)
    return out


def nearest_part(world, pose) -> str:
    """The part of the Jackal's footprint at ``pose`` nearest a wall or cylinder of ``world``:
    a front or rear corner (within 5 cm of both a side and an end), a side, the front or the
    rear, from points 1 cm apart round its edge."""
    index = _core.SegmentIndexCore(np.ascontiguousarray(world.segments()), 0.5)
    hl, hw = barn.JACKAL.footprint.half_length, barn.JACKAL.footprint.half_width
    xs, ys = np.arange(-hl, hl + 1e-9, 0.01), np.arange(-hw, hw + 1e-9, 0.01)
    edge = np.vstack(
        [np.column_stack([xs, np.full_like(xs, y)]) for y in (-hw, hw)]
        + [np.column_stack([np.full_like(ys, x), ys]) for x in (-hl, hl)]
    )
    c, s = np.cos(pose[2]), np.sin(pose[2])
    gaps = [index.clearance(pose[0] + c * x - s * y, pose[1] + s * x + c * y, 2.0) for x, y in edge]
    x, y = edge[int(np.argmin(gaps))]
    end = "front" if x > 0 else "rear"
    if abs(x) >= hl - 0.05 and abs(y) >= hw - 0.05:
        return f"{end} corner"
    return end if abs(x) >= hl - 1e-9 else "side"


def motion(v: float, omega: float) -> str:
    """The executed action's kind: turning at a crawl, driving, or neither."""
    if abs(v) <= 0.25 and abs(omega) >= 0.5:
        return "turning at a crawl (|v| <= 0.25 m/s, |omega| >= 0.5 rad/s)"
    return "driving (v > 0.25 m/s)" if v > 0.25 else "slow, turning little"


LOOK_BACK = 8  # cycles before a collision in which to ask whether the teacher was boxed in


def teacher_said(cycles) -> tuple[str, str]:
    """What the experiment's teacher, asked in each of ``cycles`` (the last ones before a
    collision), would have done: whether it lets the last one's action through, and whether
    it stands boxed in (no arc forward, no turn on the spot) at any of them. A cycle's heading
    is the one the teacher is given, since BARN's brain is told the planned heading."""
    teacher, laser = barn.BARN_TEACHER, barn.JACKAL.laser

    def asked(c):
        return c.scan, laser.bearings, laser.max_range, c.heading, c.velocity

    last = cycles[-1]
    through = teacher.intervene(last.action, *asked(last)) is None
    boxed = any(not teacher.action(*asked(c)).any() for c in cycles)
    return (
        "the teacher lets its last action through" if through else "the teacher overrules it",
        f"the teacher stands boxed in within {len(cycles)} cycles"
        if boxed
        else f"the teacher never stands in the last {len(cycles)} cycles",
    )


def collision_run(run: tuple) -> tuple[dict, dict | None]:
    """One tuning run of :func:`collisions`: its outcome, and if it collides, its collision's
    motion and nearest part and what the teacher says of its last cycles
    (:func:`teacher_said`)."""
    index, _, driver, path, seed, folder = run
    seen = []
    world, r = barn.drive_world(index, driver, path, seed, folder, on_cycle=seen.append)
    if not r.collisions:
        return barn.outcome(world, r), None
    last = seen[-1]
    v, omega = (float(a) for a in last.action)
    through, boxed = teacher_said(seen[-LOOK_BACK:])
    return barn.outcome(world, r), {
        "motion": motion(v, omega),
        "part": nearest_part(world, last.result.pose),
        "teacher": through,
        "boxed": boxed,
        "speed": abs(v),
        "turn": abs(omega),
        "nearest": float(np.min(last.scan)),
    }


def collisions() -> dict[str, str]:
    """The brain taught as the experiment teaches, alone and cautious: its success,
    collision and score, and its collisions told by motion, by the footprint's part nearest
    an obstacle and by what the teacher says of them."""
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = taught(next(iter(BRAINS)), tmp)
        for driver in ("learned", "cautious"):
            runs = tuning_runs(driver, path, CAUTION_RUNS)
            with Pool(2) as pool:
                outcomes, hits = zip(*pool.map(collision_run, runs), strict=True)
            hits = [h for h in hits if h]
            rows[f"{driver}: {len(runs)} runs"] = line(rates(list(outcomes)))
            rows[f"{driver}: collisions in {len(runs)} runs"] = len(hits)
            for key in ("motion", "part", "teacher", "boxed"):
                for kind in sorted({h[key] for h in hits}):
                    rows[f"{driver}: {kind}"] = sum(h[key] == kind for h in hits)
            for key, unit in (("speed", "m/s"), ("turn", "rad/s"), ("nearest", "m")):
                values = [h[key] for h in hits] or [float("nan")]
                rows[f"{driver}: {key} ({unit}), least-most"] = (
                    f"{min(values):.2f}-{max(values):.2f}"
                )
    return rows


def window(name: str) -> dict:
    slow_clearance, slowest, keep_moving = WINDOWS[name]
    # this process's BARN window, which barn.one_run drives
    barn.BARN_DWA = replace(
        barn.BARN_DWA, slow_clearance=slow_clearance, slowest=slowest, keep_moving=keep_moving
    )
    return drive_tuning("dwa", None, DRIVER_RUNS)


def teacher(name: str) -> dict:
    creep_margin, radius = TEACHERS[name]
    # this process's BARN teacher and planner, which barn.one_run drives
    barn.BARN_TEACHER = replace(barn.BARN_TEACHER, creep_margin=creep_margin)
    barn.PLANNED_RADIUS = radius
    return drive_tuning("oracle", None, DRIVER_RUNS)


KINDS = {"brain": learned, "window": window, "teacher": teacher}


def job(args) -> dict[str, dict]:
    kind, name = args
    out = KINDS[kind](name)
    return out if kind == "brain" else {name: out}


def line(r: dict) -> str:
    return f"success {r['success']:.3f}, collision {r['collision']:.3f}, score {r['score']:.3f}"


def options() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="BARN's tuning split (see the module docstring)")
    which = parser.add_mutually_exclusive_group()
    flags = (
        "--brains",
        "--drivers",
        "--guards",
        "--cautions",
        "--widenings",
        "--collisions",
        "--rehearsals",
    )
    for flag in flags:
        which.add_argument(flag, action="store_true")
    parser.add_argument("--seed", type=int, default=SEED, help="the teaching seed")
    parser.add_argument("--rows", type=lambda s: s.split(","), help="words a row's name holds")
    return parser.parse_args()


def main() -> None:
    global SEED  # the rows read it, in this process and in the ones the pool forks from it
    args = options()
    SEED = args.seed
    worlds = len(barn.TUNING_WORLDS)
    title = f"BARN's tuning split: {worlds} worlds x {RUNS} runs, taught on {len(TEACH)}"
    title += f" (seed {SEED})"
    if args.collisions:
        title = title.replace(f"x {RUNS} runs", f"x {CAUTION_RUNS} runs")
        report(collisions(), title, Path(f"results/bench/barn_tuning_collisions-{SEED}.json"))
        return
    if args.guards:
        rows = {name: line(r) for name, r in guarded().items()}
        report(rows, title, Path(f"results/bench/barn_tuning_guards-{SEED}.json"))
        return
    if args.widenings:
        title = title.replace(f"x {RUNS} runs", f"x {CAUTION_RUNS} runs")
        with Pool(2, maxtasksperchild=1) as pool:
            results = pool.map(widened, WIDENINGS, chunksize=1)
        rows = {name: line(r) for out in results for name, r in out.items()}
        report(rows, title, Path(f"results/bench/barn_tuning_widenings-{SEED}.json"))
        return
    if args.rehearsals:
        title = title.replace(f"x {RUNS} runs", f"x {CAUTION_RUNS} runs")
        with Pool(2, maxtasksperchild=1) as pool:
            results = pool.map(three_drivers, [next(iter(BRAINS)), UNREHEARSED], chunksize=1)
        rows = {name: line(r) for out in results for name, r in out.items()}
        report(rows, title, Path(f"results/bench/barn_tuning_rehearsals-{SEED}.json"))
        return
    if args.cautions:
        names = [n for n in CAUTIONS if not args.rows or any(w in n for w in args.rows)]
        title = title.replace(f"x {RUNS} runs", f"x {CAUTION_RUNS} runs")
        rows = {name: line(r) for name, r in cautions(names).items()}
        kind = "cautions-rows" if args.rows else "cautions"
        report(rows, title, Path(f"results/bench/barn_tuning_{kind}-{SEED}.json"))
        return
    brains = [("brain", n) for n in BRAINS]
    drivers = [("teacher", n) for n in TEACHERS] + [("window", n) for n in WINDOWS]
    if args.drivers:
        jobs, out = drivers, "barn_tuning_drivers.json"
        title = f"BARN's tuning split: {worlds} worlds x {DRIVER_RUNS} runs"
    elif args.brains:
        jobs, out = brains, "barn_tuning_brains.json"
    else:
        jobs, out = brains + drivers, "barn_tuning.json"
    if args.rows:  # only the rows whose names hold one of the words
        jobs = [(kind, name) for kind, name in jobs if any(w in name for w in args.rows)]
        out = out.replace(".json", "-rows.json")
    rows = {}
    # a fresh process a row: each row sets its own process's BARN drivers
    with Pool(2, maxtasksperchild=1) as pool:
        for results in pool.imap(job, jobs):
            for name, r in results.items():
                rows[name] = line(r)
                print(name, rows[name], flush=True)
    report(rows, title, Path("results/bench") / out.replace(".json", f"-{SEED}.json"))


if __name__ == "__main__":
    main()
