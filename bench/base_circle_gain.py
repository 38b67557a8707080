"""The gain K of eq. 2.58 for experiment base-circle's run (d), chosen on a tuning split.

The run reports one set of unsynchronised steering angles (``UNSYNCED``); this script tries
K on three other sets, drawn at random with their own seed, on the same slipping-tyre plant,
and prints each K's mean integral of the off-distribution share and its worst time to
converge. The experiment's ``K_PERP`` is the K with the smallest mean integral here.

    python bench/base_circle_gain.py
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from _report import report

from dav.body.base import CasterBase
from dav.body.base_control import CirclePath, FeedbackLinearising, simulate
from dav.body.base_dynamics import BaseDynamics, BaseInertia
from dav.experiments import base_circle as bc

GAINS = (0.0, 1.0, 2.0, 4.0, 6.0)  # the sampled loop diverges beyond 2 I_s / T = 6.3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("results/bench/base_circle_gain.json"))
    args = ap.parse_args()
    geometry = CasterBase()
    nominal = BaseDynamics(geometry, BaseInertia())
    path = CirclePath(bc.CENTRE, bc.RADIUS, bc.SPEED)
    tuning = np.random.default_rng(2058).uniform(-math.pi, math.pi, (3, 4))
    rows, best = {}, None
    for k in GAINS:
        integrals, times = [], []
        for phi0 in tuning:
            log = simulate(
                nominal,
                FeedbackLinearising(nominal, k_perp=k),
                path,
                bc.START,
                bc.TRANSIENT,
                phi0=phi0,
                tyre=bc.TYRE,
                substeps=100,
            )
            integrals.append(float(np.sum(bc.off_distribution(log, geometry)) * 0.01))
            times.append(bc.converged_after(log, geometry))
        rows[f"K = {k:g}: mean integral (s)"] = float(np.mean(integrals))
        rows[f"K = {k:g}: worst converged after (s)"] = float(max(times))
        if best is None or np.mean(integrals) < rows[f"K = {best:g}: mean integral (s)"]:
            best = k
    rows["chosen K"] = best
    report(rows, "eq. 2.58's gain on the tuning angles", args.out)


if __name__ == "__main__":
    main()
