"""How the crowd experiment's teacher and brain were chosen: an ablation on its tuning split.

The tuning split of the crowd experiment (issue 13): a brain is taught in ``tuning-crowd`` as
``dav experiment crowd`` teaches it (9,310 corrections, teaching seeds 100-102), then drives
10 simulated minutes in a corridor it was not taught in, ``tuning-crowd-drive`` (27 m, eight
walkers in the two lanes; simulator seeds 200-202), from its start, as the experiment drives
the 30 m ``crowd`` corridor, which no choice has seen. Each row undoes one choice:

* the brain is told the corridor's heading (undone: Example 2 read literally, no heading);
* the teacher keeps 0.15 m (since stop 41; instead 0.1 m, before, or 0.2 m);
* the teacher looks at the scan alone (instead: it also yields to where a walker it tracks will
  be in the next second, ``predict=1.0``);
* an arc that brings the teacher no nearer to anything is safe inside its margin (undone: the
  plain oracle, which neither tracks nor has that rule);
* the brain senses its scan as ranges (instead: as nearness 1/r, as BARN's brain does);
* it senses each reading as measured (instead: widened, the nearest of the 101 beams around
  it, as BARN's and the attention experiment's brains do);
* it is taught 9,310 corrections, twice the thesis's count (instead: the thesis's 4,655, or
  three or four times it);
* the teacher's stands are held, not learned (undone: learned as its other actions);
* boxed in, the teacher turns its way out after standing 1 s (since stop 42; undone: it
  stands for ever, as long as the people who wait for it).

For the teachers the rows also give their own runs (driving, not teaching). The brain taught
as the experiment teaches (and the one taught three times the thesis's count) also drives
behind the motor gate's innate veto (:class:`~dav.nav.guard.Guard`), at its defaults (1 s,
0.05 m) and at a shorter horizon and a wider margin, and alone with a caution in the
unfamiliar at BARN's distance (:class:`~dav.nav.caution.Caution`, 0.6). ``--teachers N``
instead drives only the teachers (the experiment's, the one keeping 0.1 m and the one that
stands for ever, each with and without tracking walkers) at N simulator seeds from 200,
teaching nothing. Reports collisions (in
all and by seed), passes and the longest stop over the seeds. About 15 minutes on two cores
(timed when the experiment taught 4,655 corrections; ``--teachers 50 --minutes 30``, the
stop-42 table of the crowd's page, about 20); ``--seeds``, ``--minutes`` and
``--rows`` run more seeds, longer drives or some rows only.

    python bench/crowd_settings.py [--seeds 5] [--minutes 30] [--rows NAME ... | --teachers N]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
from collections.abc import Callable  # noqa: E402
from dataclasses import replace  # noqa: E402
from multiprocessing import Pool  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import NamedTuple  # noqa: E402

from _report import report  # noqa: E402

from dav.experiments.crowd import (  # noqa: E402
    CAUTION,
    LEARNS_STANDS,
    SAMPLES,
    TEACHING_WORLD,
    THESIS_SAMPLES,
    TUNING_WORLD,
    Watch,
    corridor_route,
    passes,
    teach_in_crowd,
)
from dav.nav import presets  # noqa: E402
from dav.nav.drive import drive  # noqa: E402
from dav.nav.guard import Guard  # noqa: E402
from dav.nav.oracle import Oracle  # noqa: E402
from dav.world import load_world  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402

FIRST_SEED = 100  # teaching seeds from here; the drives use seed + 100; the experiment: 0-4


def chosen():
    return presets.crowd_teacher()


def narrow():
    return replace(presets.crowd_teacher(), margin=0.1)


def wide():
    return replace(presets.crowd_teacher(), margin=0.2)


def tracking():
    return presets.crowd_teacher(predict=1.0)


def waiting():
    return presets.crowd_teacher(patience=None)


TEACHERS = {  # name: the teacher, for --teachers
    "the experiment's teacher": chosen,
    "keeping 0.1 m (until stop 41)": narrow,
    "the experiment's teacher, tracking walkers (1 s)": tracking,
    "keeping 0.1 m, tracking walkers (1 s)": lambda: replace(tracking(), margin=0.1),
    "standing for ever (until stop 42)": waiting,
    "standing for ever, tracking walkers (1 s)": lambda: replace(tracking(), patience=None),
}


def teacher_job(args) -> tuple:
    name, seed, minutes = args
    return tuning_drive(None, TEACHERS[name](), seed, minutes)


def plain():
    return Oracle(margin=0.1, tolerance_v=0.15, tolerance_omega=0.2)


class Row(NamedTuple):
    """How a row's brain is taught: the experiment's choices, but for the one the row undoes."""

    teacher: Callable[[], Oracle] = chosen
    give_heading: bool = True  # the brain is told the corridor's heading
    nearness: float = 0.0  # the brain senses its scan as r^-p (0: the ranges)
    widen: int = 0  # each reading the nearest of the 2 widen + 1 beams around it
    samples: int = SAMPLES  # corrections it is taught
    learns_stands: bool = LEARNS_STANDS  # the teacher's stands are learned too
    gated: bool = False  # also driven behind the veto and cautious


VARIANTS = {
    "as the experiment teaches": Row(gated=True),
    "brain not told the heading": Row(give_heading=False),
    "teacher keeps 0.1 m (until stop 41)": Row(narrow, gated=True),
    "teacher keeps 0.2 m": Row(wide, gated=True),
    "teacher yields to tracked walkers (1 s)": Row(tracking),
    "plain oracle teaches": Row(plain),
    "brain senses nearness 1/r": Row(nearness=1.0),
    "scan widened over 50 beams": Row(widen=50, gated=True),
    "taught the thesis's 4,655 corrections": Row(samples=THESIS_SAMPLES),
    "taught three times the thesis's corrections": Row(samples=3 * THESIS_SAMPLES, gated=True),
    "taught four times the thesis's corrections": Row(samples=4 * THESIS_SAMPLES),
    "the teacher's stands learned too (before)": Row(learns_stands=True),
    "teacher stands for ever (until stop 42)": Row(waiting, gated=True),
}


CAUTIOUS = "cautious beyond 0.6 (BARN's distance)"
GUARDS = {  # name: the veto's settings, for the brain taught as the experiment teaches
    "behind the veto (1 s, 0.05 m)": {},
    "behind the veto (0.5 s, 0.05 m)": {"horizon": 0.5},
    "behind the veto (1 s, 0.1 m)": {"margin": 0.1},
}


def tuning_drive(
    brain,
    controller,
    seed: int,
    minutes: float,
    give_heading: bool = True,
    guard=None,
    caution=None,
) -> tuple:
    """(collisions, passes, longest stop) of ``minutes`` in the tuning corridor."""
    world = load_world(TUNING_WORLD)
    sim = Simulator(world, seed=seed)
    watch = Watch(sim)
    r = drive(
        sim,
        brain,
        controller=controller,
        route=corridor_route(world),
        heading_in_context=give_heading,
        guard=guard,
        caution=caution,
        seconds=minutes * 60,
        stop_on_collision=False,
        on_cycle=watch,
    )
    return r.collisions, passes(r.trajectory[:, 0], world.size[0]), watch.longest


def job(args) -> dict:
    name, seed, minutes = args
    teacher, give_heading, nearness, widen, samples, learns_stands, gated = VARIANTS[name]
    brain = teach_in_crowd(
        presets.new_brain(presets.THRESHOLD, nearness=nearness, widen=widen),
        samples,
        seed,
        teacher=teacher,
        give_heading=give_heading,
        learns_stands=learns_stands,
    )
    learned = tuning_drive(brain, None, seed + 100, minutes, give_heading)
    alone = tuning_drive(None, teacher(), seed + 100, minutes)
    guarded = {}
    if gated:
        for g, settings in GUARDS.items():
            guarded[g] = tuning_drive(
                brain, None, seed + 100, minutes, give_heading, Guard(**settings)
            )
        guarded[CAUTIOUS] = tuning_drive(
            brain, None, seed + 100, minutes, give_heading, caution=CAUTION
        )
    return {"learned": learned, "teacher": alone, "guarded": guarded}


def summary(runs: list[tuple]) -> str:
    collisions, n_passes, stops = zip(*runs, strict=True)
    return (
        f"{sum(collisions)} collisions ({', '.join(map(str, collisions))} by seed), "
        f"passes {min(n_passes)}-{max(n_passes)}, longest stop {max(stops):.1f} s"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description="the crowd's tuning split")
    parser.add_argument("--seeds", type=int, default=3, help="teaching seeds from 100")
    parser.add_argument("--minutes", type=float, default=10.0, help="simulated minutes a drive")
    parser.add_argument("--rows", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--teachers", type=int, default=0, help="only the teachers, N seeds")
    args = parser.parse_args()
    if args.teachers:
        jobs = [(n, s, args.minutes) for n in TEACHERS for s in range(200, 200 + args.teachers)]
        with Pool(2) as pool:
            results = pool.map(teacher_job, jobs)
        rows = {
            name: summary([r for (n, _, _), r in zip(jobs, results, strict=True) if n == name])
            for name in TEACHERS
        }
        title = f"the crowd's teachers alone in {TUNING_WORLD}, {args.minutes:g} minutes"
        report(rows, title, Path("results/bench/crowd_teachers.json"))
        return
    seeds = range(FIRST_SEED, FIRST_SEED + args.seeds)
    rows = {}
    jobs = [(name, seed, args.minutes) for name in args.rows for seed in seeds]
    with Pool(2) as pool:
        results = pool.map(job, jobs)
    for name in args.rows:
        mine = [r for (n, _, _), r in zip(jobs, results, strict=True) if n == name]
        rows[f"{name}: learned"] = summary([r["learned"] for r in mine])
        rows[f"{name}: its teacher alone"] = summary([r["teacher"] for r in mine])
        print(name, rows[f"{name}: learned"], "|", rows[f"{name}: its teacher alone"], flush=True)
        for g in mine[0]["guarded"]:
            rows[f"{name}: learned, {g}"] = summary([r["guarded"][g] for r in mine])
            print(f"  {g}:", rows[f"{name}: learned, {g}"], flush=True)
    title = (
        f"crowd's tuning split: taught in {TEACHING_WORLD}, driven in {TUNING_WORLD}, "
        f"seeds {seeds[0]}-{seeds[-1]}, {args.minutes:g} minutes"
    )
    report(rows, title, Path("results/bench/crowd_settings.json"))


if __name__ == "__main__":
    main()
