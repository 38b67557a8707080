"""The settings of the wall-following brain, and its runs among passers-by (thesis 4.3.1).

For each (attention T, weight of the velocity part) a brain is taught on ``msu-floor2`` by the
protocol of ``dav experiment wall-following`` and drives ``msu-floor3`` alone (two laps, or
30 minutes); then the chosen brain runs 50 minutes among passers-by with two seeds, and a brain
taught among passers-by drives floor 3 alone. About 25 minutes.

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


def floor3(b: Brain, seed: int = 2) -> str:
    run, route, _ = wf.autonomous(load_world("msu-floor3"), b, 1800.0, seed, laps=2.0)
    return f"{route.laps:.2f} laps, {run.collisions} collisions, least {run.least:.2f} m"


def main() -> None:
    floor2, f3 = load_world("msu-floor2"), load_world("msu-floor3")
    rows = {}
    for attention, weight in SETTINGS:
        taught, *_ = wf.teach(floor2, 3600.0, wf.QUOTAS, 0, brain(attention, weight))
        key = f"T = {attention} m, velocity weight {weight}: floor 3 alone"
        rows[key] = floor3(taught)
        print(key, rows[key], flush=True)
    chosen, *_ = wf.teach(floor2, 3600.0, wf.QUOTAS, 0)
    for seed in (3, 5):
        people = wf.passers_by(f3.meta["loop"], 6, np.random.default_rng(seed))
        run, route, _ = wf.autonomous(dataclasses.replace(f3, people=people), chosen, 3000.0, seed)
        rows[f"chosen brain, 50 min among passers-by, seed {seed}"] = (
            f"{route.laps:.1f} laps, {run.collisions} collisions"
        )
    people = wf.passers_by(floor2.meta["loop"], 6, np.random.default_rng(1))
    among, *_ = wf.teach(dataclasses.replace(floor2, people=people), 3600.0, wf.QUOTAS, 0)
    rows["taught among passers-by on floor 2: floor 3 alone"] = floor3(among)
    report(rows, "wall-following brain settings", Path("results/bench/wall_following.json"))


if __name__ == "__main__":
    main()
