"""What makes the navigate experiment's learned navigator reach its goals: an ablation.

The tuning split of the navigate experiment (issue 13): a brain is taught on ``scenarios-16``
with goal headings as ``dav experiment navigate`` teaches it (2,000 corrections) at each of the
tuning seeds 100-107, then drives from the start of ``tuning-obstacles`` to its T1-T4 on the
planner's heading, 5 minutes a goal. Neither the seeds nor the world are those the experiment
reports (seeds 0-4, ``unknown-obstacles``). Once with every choice as the experiment makes it
and once with each undone:

* the brain senses no farther than the attention threshold, ``reach`` = T = 2 m (undone: every
  reading as measured, so that an open room, where eq. 5.5 attends to all readings, enters
  the context raw; and cut at 4 m instead);
* the teacher, held back only by a heading far off its nose, turns on the spot towards the
  heading (undone: towards the more open side, ``turn_to_heading=False``);
* the teacher keeps 0.2 m from what it sees (0.5 m instead, as the ``attention`` teacher).

Reports goals reached and collisions over the 32 runs. About 15 minutes on two cores.

    python bench/navigate_levers.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

from dataclasses import replace  # noqa: E402
from multiprocessing import Pool  # noqa: E402
from pathlib import Path  # noqa: E402

from _report import report  # noqa: E402

from dav.experiments.lessons import teach  # noqa: E402
from dav.experiments.navigate import SCOPE  # noqa: E402
from dav.experiments.runner import Context  # noqa: E402
from dav.nav import presets  # noqa: E402
from dav.nav.drive import drive  # noqa: E402
from dav.world import load_world  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402

SEEDS = range(100, 108)  # the tuning seeds: the experiment reports seeds 0-4
WORLD = "tuning-obstacles"
VARIANTS = {
    "as the experiment teaches it": {},
    "every reading as measured": {"reach": None},
    "readings cut at 4 m": {"reach": 4.0},
    "teacher turns to the open side": {
        "teacher": replace(presets.goal_teacher(), turn_to_heading=False)
    },
    "teacher keeps 0.5 m": {"teacher": replace(presets.goal_teacher(), margin=0.5)},
}


def goals(job) -> tuple[int, int]:
    """(goals reached, collisions) of one taught brain over G1-G4."""
    name, seed = job
    options = {"reach": presets.THRESHOLD, "teacher": presets.goal_teacher()} | VARIANTS[name]
    brain = presets.new_brain(presets.THRESHOLD, reach=options["reach"])
    teach(
        [brain],
        Context("navigate", False, seed, Path(".")),
        2000,
        give_heading=True,
        teacher=options["teacher"],
    )
    world = load_world(WORLD)
    reached = collisions = 0
    for goal in world.goals.values():
        planner = presets.planner(world)
        sim = Simulator(world, seed=seed)
        r = drive(sim, brain, seconds=300.0, goal=goal, planner=planner, scope=SCOPE)
        reached += r.success
        collisions += r.collisions
    return reached, collisions


def main() -> None:
    rows = {}
    with Pool(2) as pool:
        for name in VARIANTS:
            runs = pool.map(goals, [(name, seed) for seed in SEEDS])
            reached, collisions = (sum(column) for column in zip(*runs, strict=True))
            rows[name] = f"{reached} of {4 * len(SEEDS)} goals, {collisions} collisions"
            print(name, rows[name], flush=True)
    title = f"navigate's tuning split: the learned navigator, seeds 100-107, {WORLD} T1-T4"
    report(rows, title, Path("results/bench/navigate_levers.json"))


if __name__ == "__main__":
    main()
