"""One navigator cycle (attention, context, IHDR retrieval, action) on a taught brain.

A brain is taught for four simulated minutes in ``corridor-obstacles`` by the scripted teacher,
then the cycle is timed on scans from a second run (target: <= 200 us).

    python bench/navigator.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import time  # noqa: E402

import numpy as np  # noqa: E402

from dav.nav import presets  # noqa: E402
from dav.nav.drive import drive  # noqa: E402
from dav.world import load_world  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402


def main() -> None:
    world = load_world("corridor-obstacles")
    brain = presets.avoidance_brain()  # the brain the experiments teach
    t0 = time.perf_counter()
    taught = drive(
        Simulator(world, seed=0),
        brain,
        seconds=240,
        teacher=presets.avoidance_teacher(),
    )
    teach_s = time.perf_counter() - t0
    sim = Simulator(world, seed=1)
    scans = [sim.step((0.5, 0.2 * np.sin(i / 10))).scan for i in range(500)]
    t0 = time.perf_counter()
    for scan in scans:
        x, _, _ = brain.features(scan, (0.5, 0.1), 0.1)
        brain.act(x)
    cycle_us = 1e6 * (time.perf_counter() - t0) / len(scans)
    print(
        f"taught {brain.samples} samples in {taught.time:.0f} simulated s "
        f"({teach_s:.1f} s wall, {1e3 * teach_s / (taught.time / 0.1):.2f} ms per cycle with "
        f"the teacher); tree {brain.tree.tree_stats()}"
    )
    print(
        f"navigator cycle (attention + context + IHDR retrieve + action): {cycle_us:.0f} us "
        "(target <= 200 us)"
    )


if __name__ == "__main__":
    main()
