"""Why the attention experiment's trees fail: the width of IHDR's subspaces and the scenes.

The scripted teacher (which itself lasts 3 minutes from every start) teaches a nearest-prototype
tree by correcting it in ``corridor-obstacles`` itself (ten 2-minute visits), for q = 4, 8, 12
and 16 (subspaces of q - 1 dimensions); each tree then wanders from 20 random starts for up to
3 minutes. Last, a q = 8 tree taught on ``scenarios-16`` as the experiment does (2,000
samples). About 10 minutes.

    python bench/attention_capacity.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dav.experiments import attention as at  # noqa: E402
from dav.experiments.runner import Context  # noqa: E402
from dav.learn import IHDRRegressor  # noqa: E402
from dav.nav.drive import drive  # noqa: E402
from dav.nav.navigator import Brain  # noqa: E402
from dav.world import load_world  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402


def wander(world, starts, **episode) -> str:
    """Success and mean survival of 3-minute runs from ``starts`` (``episode``: a brain or a
    controller, as :func:`drive` takes them)."""
    runs = []
    for i, pose in enumerate(starts):
        sim = Simulator(world, seed=i)
        sim.reset(pose)
        runs.append(drive(sim, seconds=180.0, **episode))
    success = np.mean([r.success for r in runs])
    return f"success {success:.2f}, mean survival {np.mean([r.time for r in runs]):.0f} s"


def main() -> None:
    ctx = Context("attention-capacity", False, 0, Path("results/bench"))
    world = load_world("corridor-obstacles")
    tests = at.free_starts(world, 20, ctx.rng(7))
    visits = at.free_starts(world, 10, ctx.rng(3))
    rows = {"scripted teacher": wander(world, tests, brain=None, controller=at.TEACHER)}
    for q in (4, 8, 12, 16):
        brain = Brain(tree=IHDRRegressor(n_f=32, leaf_model="nn", q=q), attention=at.THRESHOLD)
        for i, pose in enumerate(visits):
            sim = Simulator(world, seed=100 + i)
            sim.reset(pose)
            drive(sim, brain, seconds=120.0, teacher=at.TEACHER, stop_on_collision=False)
        key = f"q = {q}, taught in corridor-obstacles ({brain.samples} samples)"
        rows[key] = wander(world, tests, brain=brain)
        print(key, rows[key], flush=True)
    brain = Brain(tree=IHDRRegressor(n_f=32, leaf_model="nn", q=8), attention=at.THRESHOLD)
    at.teach([brain], ctx, 2000)
    rows["q = 8, taught on scenarios-16 (2,000 samples)"] = wander(world, tests, brain=brain)
    report(rows, "attention experiment: tree capacity and scenes", ctx.out / "attention.json")


if __name__ == "__main__":
    main()
