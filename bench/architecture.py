"""The cost of one mental cycle of each architecture type, and a real-time run at 10 Hz.

Each type runs 2,000 taught cycles on a 32-element sensation (a random walk) with a repertoire
of four actions, then 2,000 cycles on its own; the median and 99th percentile of a cycle on its
own are reported. Type-5's sensory mapping has 7 fields of 8 inputs (stride 4, span 2, 2
filters) and one area of 3 above. Then a Type-4 system runs 100 cycles at a 10 Hz mental cycle
(``MentalCycle``) and the overruns are counted. One core.

    python bench/architecture.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from dav.learn.architecture import build  # noqa: E402
from dav.learn.sensorimotor import MentalCycle  # noqa: E402
from dav.learn.sensory import Area, SensoryMapping  # noqa: E402

N, CYCLES = 32, 2000
REPERTOIRE = np.array([[0.0], [0.1], [0.2], [0.3]])


def agent(kind: int):
    areas = [Area(8, 4, span=2), Area(3, 2, components=1)]
    sensory = SensoryMapping(N, areas) if kind == 5 else None
    return build(kind, N, 1, repertoire=REPERTOIRE, sensory=sensory)


def walk(rng):
    x = rng.uniform(size=N)
    while True:
        x = np.clip(x + 0.05 * rng.normal(size=N), 0.0, 1.0)
        yield x


def main() -> None:
    rows = {}
    for kind in range(1, 6):
        rng = np.random.default_rng(kind)
        a, frames = agent(kind), walk(rng)
        for _ in range(CYCLES):
            a.step(next(frames), action=REPERTOIRE[rng.integers(4)])
        times = []
        for _ in range(CYCLES):
            t = time.perf_counter()
            a.step(next(frames))
            times.append(time.perf_counter() - t)
        rows[f"Type-{kind} cycle, median (ms)"] = 1e3 * float(np.median(times))
        rows[f"Type-{kind} cycle, p99 (ms)"] = 1e3 * float(np.percentile(times, 99))
    a, frames = agent(4), walk(np.random.default_rng(9))
    cycle = MentalCycle(0.1).run(lambda i: a.step(next(frames)), 100)
    rows["Type-4 at 10 Hz: cycles"] = cycle.cycles
    rows["Type-4 at 10 Hz: overruns"] = cycle.overruns
    rows["Type-4 at 10 Hz: busy max (ms)"] = 1e3 * cycle.busy_max
    out = Path("results/bench/architecture.json")
    report(rows, "a mental cycle of each architecture type", out)


if __name__ == "__main__":
    main()
