"""What makes the attention experiment's tree last: an ablation of the five choices behind it.

The attentive tree is taught on ``scenarios-16`` as ``dav experiment attention`` teaches it
(2,000 corrections) and then wanders from 40 random corridor starts in ``tuning-corridors`` (a
corridor loop of our own making, of the kind of ``corridor-obstacles``, where the experiment
reports) for 3 minutes, once with every choice as the experiment makes it and once with each undone:

* the brain's context statistics settle over its first 300 samples and are then held
  (undone: they keep moving with every sample, and every stored prototype keeps the
  normalisation of its moment, as a literal reading of eq. 5.1 with running estimates gives);
* the teacher keeps 0.35 m from what it sees (``attention.BERTH``, since stop 41; undone: 0.5 m,
  the avoidance teacher's and the experiment's before, and 0.2 m, the oracle's default);
* the teacher, turning on the spot while already turning, keeps turning that way
  (``Oracle(keep_turning=True)``; undone: it turns to the more open side afresh each cycle,
  as it did before stop 39);
* the velocity part of the context weighs 0.2 (undone: 1, eq. 5.1's equal weights; and 0.1
  or 0.4);
* each reading the brain senses is the nearest of the 101 beams around it
  (``attention.WIDEN``, since stop 40; undone: the scan as measured; and 25 beams
  either side).

Teachers tried and not kept are taught with too: one that also, nearer than its berth to
something, may take an arc that comes no nearer (``Oracle(no_nearer=True)``; the experiment's
turns on the spot there), ones that slow down where the side clearance is under 0.5 m or 1.2 m
(the experiment's, the oracle's default, 0.8 m), and one that lets through less of the tree's
own action (within 0.1 m/s and 0.1 rad/s of its own, against 0.15 and 0.2). A tree is also
taught twice as long, until 4,000 corrections, the experiment's amount being the thesis's
2,000; by one that, boxed in and not already turning, turns left rather than to the more open
side (``Oracle(turn_left_first=True)``, a trainer whose turns the tree never sees split both
ways); and by that teacher twice as long (none kept).
The scripted teachers themselves drive the same starts as a reference. A run succeeds as in
the experiment: 3 minutes without a collision, at 0.3 m/s on average. This bench runs on the
tuning split only (teaching seed 1000, the starts of that seed, the tuning world), which shares
no seed, start or world with the experiment's evaluation (seeds 0, 1, ... in
``corridor-obstacles``); ``--world tuning-narrows`` drives in the second tuning world, whose
obstacles stand mid-corridor as four of ``corridor-obstacles``' do, ``--world tuning-shuttles``
in the third, cut by narrows into stretches as ``corridor-obstacles`` is. ``--seed N`` teaches with
seed N instead of 1000 (the starts and the simulator's seeds stay the tuning seed's);
``--rows a,b`` runs only the rows whose names hold one of the words. About 20 minutes.
``--ring`` instead teaches ``dav train``'s avoidance brain, its scan as measured and widened,
in the built-in ``ring`` and drives it there alone (about a minute): why the
widening is the experiment's and not ``dav train``'s.

    python bench/attention_levers.py [--seed 1000] [--world W] [--rows a,b | --ring]
"""

from __future__ import annotations

import argparse
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dav.experiments import attention as at  # noqa: E402
from dav.experiments.lessons import teach  # noqa: E402
from dav.experiments.runner import Context  # noqa: E402
from dav.nav import presets  # noqa: E402
from dav.nav.context import Context as ContextVector  # noqa: E402
from dav.nav.drive import drive  # noqa: E402
from dav.nav.navigator import Brain, navigator_tree  # noqa: E402
from dav.world import load_world  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402


class DriftingBrain(Brain):
    """A brain whose context statistics learn every sample and are never held: each prototype
    is stored normalised by the statistics of its moment (no settling, no rebuilding)."""

    def learn_one(self, ranges, velocity, heading, action) -> None:
        _, z, _ = self.features(ranges, velocity, heading)
        self.context.update(z, np.asarray(velocity, dtype=np.float64), heading)
        self.tree.learn_one(self.features(ranges, velocity, heading)[0], action)
        self.samples += 1


def wander(world, starts, **episode) -> str:
    """Success, the share lasting without a collision, mean survival and distance of 3-minute
    runs from ``starts`` (``episode``: a brain or a controller, as :func:`drive` takes them)."""
    runs = []
    for i, pose in enumerate(starts):
        sim = Simulator(world, seed=TUNING_SEED * 1000 + i)
        sim.reset(pose)
        runs.append(drive(sim, seconds=180.0, **episode))
    success = np.mean([r.success and r.path_length >= at.MIN_SPEED * 180.0 for r in runs])
    lasted = np.mean([r.success for r in runs])
    survival, distance = np.mean([r.time for r in runs]), np.mean([r.path_length for r in runs])
    return f"success {success:.2f}, lasted {lasted:.2f}, {survival:.0f} s, {distance:.0f} m"


def taught(
    ctx,
    kind=Brain,
    velocity_weight=presets.VELOCITY_WEIGHT,
    teacher=None,
    samples=2000,
    widen=at.WIDEN,
) -> Brain:
    brain = kind(
        tree=navigator_tree(n_f=32, leaf_model="nn"),
        attention=presets.THRESHOLD,
        context=ContextVector(weights={"v": velocity_weight}),
        widen=widen,
    )
    teach([brain], ctx, samples, teacher=teacher or at.attention_teacher())
    return brain


def ring_rows() -> dict:
    """dav train's avoidance brain, its scan as measured or widened as the experiment's, taught
    in the built-in ``ring`` by the avoidance teacher (as tests/nav/test_navigator.py teaches
    it) and driven there alone for 90 s at simulator seeds 1-5: where the widening is not kept."""
    world, rows = load_world("ring"), {}
    for seconds in (150.0, 300.0):
        for widen in (0, at.WIDEN):
            brain = presets.new_brain(presets.THRESHOLD, widen=widen)
            teacher = presets.avoidance_teacher()
            drive(Simulator(world, seed=0), brain, seconds=seconds, teacher=teacher)
            runs = [drive(Simulator(world, seed=s), brain, seconds=90.0) for s in range(1, 6)]
            rows[f"taught {seconds:.0f} s, widened over {widen} beams: collisions (m driven)"] = (
                ", ".join(f"{r.collisions} ({r.path_length:.0f} m)" for r in runs)
            )
    return rows


TUNING_SEED = 1000  # the experiment reports seeds 0, 1, ...: no choice sees those
# The experiment reports corridor-obstacles. tuning-narrows (since stop 41) stands obstacles
# mid-corridor as four of corridor-obstacles' stand; tuning-corridors' stand against the walls;
# tuning-shuttles (stop 41) is cut into short stretches by narrows as corridor-obstacles is.
TUNING_WORLDS = ("tuning-corridors", "tuning-narrows", "tuning-shuttles")


def main() -> None:
    parser = argparse.ArgumentParser(description="the attention experiment's tuning split")
    parser.add_argument("--seed", type=int, default=TUNING_SEED, help="the teaching seed")
    parser.add_argument("--rows", type=lambda s: s.split(","), help="words a row's name holds")
    parser.add_argument("--world", choices=TUNING_WORLDS, default=TUNING_WORLDS[0])
    parser.add_argument("--ring", action="store_true", help="only the widening in the ring")
    args = parser.parse_args()
    seed = args.seed
    if args.ring:
        title = "dav train's avoidance brain in the ring, alone for 90 s at seeds 1-5"
        report(ring_rows(), title, Path("results/bench/levers-ring.json"))
        return

    def chosen(name: str) -> bool:
        return not args.rows or any(word in name for word in args.rows)

    world = load_world(args.world)
    starts = at.free_starts(world, 40, Context("starts", False, TUNING_SEED, Path()).rng(7))
    ctx = Context("attention-levers", False, seed, Path("results/bench"))
    teacher = at.attention_teacher()
    narrow, wide = replace(teacher, margin=0.2), replace(teacher, margin=0.5)
    afresh = replace(teacher, keep_turning=False)
    leaving = replace(teacher, no_nearer=True)
    left_first = replace(teacher, turn_left_first=True)
    drivers = {
        "as the experiment's": teacher,
        "turning afresh": afresh,
        "also leaving no nearer": leaving,
        "turning left first": left_first,
        "keeping 0.5 m": wide,
    }
    rows = {
        f"scripted teacher {name}": wander(world, starts, brain=None, controller=driver)
        for name, driver in drivers.items()
        if chosen(f"scripted teacher {name}")
    }
    variants = {
        "as the experiment teaches it": {},
        "statistics never held": {"kind": DriftingBrain},
        "teacher keeps 0.2 m": {"teacher": narrow},
        "teacher keeps 0.5 m": {"teacher": wide},
        "teacher turns to the open side afresh": {"teacher": afresh},
        "velocity weighted 1": {"velocity_weight": 1.0},
        "velocity weighted 0.1": {"velocity_weight": 0.1},
        "velocity weighted 0.4": {"velocity_weight": 0.4},
        "teacher also leaves no nearer": {"teacher": leaving},
        "teacher slows within 0.5 m": {"teacher": replace(teacher, slow_clearance=0.5)},
        "teacher slows within 1.2 m": {"teacher": replace(teacher, slow_clearance=1.2)},
        "taught 4,000 corrections": {"samples": 4000},
        "teacher turns left first": {"teacher": left_first},
        "teacher turns left first and teaches twice as long": {
            "teacher": left_first,
            "samples": 4000,
        },
        "scan as measured": {"widen": 0},
        "scan widened over 25 beams": {"widen": 25},
        "teacher lets through less": {
            "teacher": replace(teacher, tolerance_v=0.1, tolerance_omega=0.1)
        },
    }
    for name, options in variants.items():
        if not chosen(name):
            continue
        rows[name] = wander(world, starts, brain=taught(ctx, **options))
        print(name, rows[name], flush=True)
    name = f"levers-{seed}" + ("" if args.world == TUNING_WORLDS[0] else f"-{args.world}")
    report(
        rows,
        f"attention experiment: the attentive tree over 40 starts in {args.world}, taught"
        f" with seed {seed}",
        ctx.out / (name + ("-rows" if args.rows else "") + ".json"),
    )


if __name__ == "__main__":
    main()
