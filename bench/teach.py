"""What a teaching session costs per mental cycle, and what a page receives.

The default session (``msu-floor2``, scripted teacher on) runs 3,000 cycles; then the cycle is
timed with the teacher on and off (the robot driving on what it learned, the value system
retrieving its primed contexts), with the page's state message and a recorded sample.

    python bench/teach.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import json  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from _report import report  # noqa: E402

from dav.teach.server import Hub  # noqa: E402
from dav.teach.session import Session  # noqa: E402


def per_cycle_ms(session: Session, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        session.cycle()
    return 1e3 * (time.perf_counter() - t0) / n


def main() -> None:
    folder = Path(tempfile.mkdtemp())
    session = Session("msu-floor2", folder=folder)
    hub = Hub(session)
    per_cycle_ms(session, 3000)
    rows = {"samples learned in 3,000 cycles": session.brain.samples}
    rows["cycle with the scripted teacher (ms)"] = per_cycle_ms(session, 500)
    session.set_teacher(False)
    rows["cycle on the brain alone, value system on (ms)"] = per_cycle_ms(session, 500)
    t0 = time.perf_counter()
    for _ in range(200):
        message = hub.state(1)
    rows["state message: build + JSON (ms)"] = 1e3 * (time.perf_counter() - t0) / 200
    rows["state message (kB)"] = len(message) / 1e3
    rows["scene message (kB)"] = len(json.dumps(session.scene())) / 1e3
    session.close()
    rows["recording per sample (kB)"] = (
        session.recording.stat().st_size / 1e3 / max(1, session.recorder.counts["/dav/sample"])
    )
    t0 = time.perf_counter()
    session.brain.save(folder / "b.dav")
    rows["brain save (ms)"] = 1e3 * (time.perf_counter() - t0)
    report(rows, "teaching session (budget: 100 ms per cycle)", Path("results/bench/teach.json"))


if __name__ == "__main__":
    main()
