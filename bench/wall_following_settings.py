"""The settings of the wall-following brain, and its runs among passers-by (thesis 4.3.1).

The tuning split of the wall-following experiment (issue 13): for each (attention T, weight of
the velocity part) a brain is taught on ``msu-floor2`` by the protocol of ``dav experiment
wall-following`` with the tuning seed 100 and drives ``tuning-floor`` alone (two laps, or 30
minutes); then the chosen brain runs 50 minutes among passers-by there with tuning seeds 103 and
105, and a brain taught among passers-by drives the tuning floor alone. Neither the floor nor
the seeds are those the experiment reports (``msu-floor3``, seeds 0-4). About 25 minutes.

    python bench/wall_following_settings.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import dataclasses  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dav.experiments import wall_following as wf  # noqa: E402
from dav.nav.context import Context  # noqa: E402
from dav.nav.navigator import Brain, navigator_tree  # noqa: E402
from dav.world import load_world  # noqa: E402

SETTINGS = [(2.0, 1.0), (None, 1.0), (4.0, 1.0), (3.0, 0.0), (4.0, 0.0), (4.0, 0.2), (5.0, 0.0)]


def brain(attention, velocity_weight) -> Brain:
    context = Context(weights={"v": velocity_weight, "theta": 0.0})
    return Brain(tree=navigator_tree(replace_outputs=True), context=context, attention=attention)


TEACHING_SEED = 100  # the experiment reports seeds 0-4
TUNING_FLOOR = "tuning-floor"


def alone(b: Brain, seed: int = 102) -> str:
    run, route, _ = wf.autonomous(load_world(TUNING_FLOOR), b, 1800.0, seed, laps=2.0)
    return f"{route.laps:.2f} laps, {run.collisions} collisions, least {run.least:.2f} m"


def main() -> None:
    floor2, tuning = load_world("msu-floor2"), load_world(TUNING_FLOOR)
    rows = {}
    for attention, weight in SETTINGS:
        taught, *_ = wf.teach(floor2, 3600.0, wf.QUOTAS, TEACHING_SEED, brain(attention, weight))
        key = f"T = {attention} m, velocity weight {weight}: tuning floor alone"
        rows[key] = alone(taught)
        print(key, rows[key], flush=True)
    chosen, *_ = wf.teach(floor2, 3600.0, wf.QUOTAS, TEACHING_SEED)
    for seed in (103, 105):
        people = wf.passers_by(tuning.meta["loop"], 6, np.random.default_rng(seed))
        among = dataclasses.replace(tuning, people=people)
        run, route, _ = wf.autonomous(among, chosen, 3000.0, seed)
        rows[f"chosen brain, 50 min among passers-by, seed {seed}"] = (
            f"{route.laps:.1f} laps, {run.collisions} collisions"
        )
    people = wf.passers_by(floor2.meta["loop"], 6, np.random.default_rng(TEACHING_SEED + 1))
    crowded = dataclasses.replace(floor2, people=people)
    among, *_ = wf.teach(crowded, 3600.0, wf.QUOTAS, TEACHING_SEED)
    rows["taught among passers-by on floor 2: tuning floor alone"] = alone(among)
    title = "wall-following brain settings, tuning split"
    report(rows, title, Path("results/bench/wall_following.json"))


if __name__ == "__main__":
    main()
