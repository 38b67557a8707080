"""IHDR retrieval time and memory as the tree grows to a million samples.

A stationary stream (2d-cross) is learned by two trees: the default one, whose incremental
vector quantisation merges near samples (memory should level off), and one with
``vq_radius=0`` that stores every sample as a prototype (retrieval should stay logarithmic:
the time per query at 1M stored samples within 2x of the time at 10k).

    python bench/ihdr_scaling.py [--n 1000000]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from dav.datasets import make_cross  # noqa: E402
from dav.learn import IHDRRegressor  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--queries", type=int, default=20_000)
    ap.add_argument("--out", type=Path, default=Path("results/bench/ihdr_scaling.json"))
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    X, y = make_cross(args.n, 2, rng=rng)
    Xq, _ = make_cross(args.queries, 2, rng=rng)
    checks = [c for c in (10_000, 100_000, 1_000_000, 10_000_000) if c <= args.n]
    rows = []
    for label, model in (
        ("default (vector quantisation)", IHDRRegressor()),
        ("vq_radius=0 (every sample kept)", IHDRRegressor(vq_radius=0.0)),
    ):
        done = 0
        for stop in checks:
            model.partial_fit(X[done:stop], y[done:stop])
            done = stop
            t0 = time.perf_counter()
            model.predict(Xq)
            us = 1e6 * (time.perf_counter() - t0) / args.queries
            s = model.tree_stats()
            rows.append({"model": label, "samples": stop, "us_per_query": us, **s})
    table = Table(title="IHDR on a stationary 2d-cross stream")
    for col in ("model", "samples", "us/query", "prototypes", "depth", "MB"):
        table.add_column(col)
    for r in rows:
        table.add_row(
            r["model"],
            f"{r['samples']:,}",
            f"{r['us_per_query']:.2f}",
            f"{r['prototypes']:,}",
            str(r["depth"]),
            f"{r['bytes'] / 2**20:.1f}",
        )
    Console().print(table)
    for label in {r["model"] for r in rows}:
        mine = [r for r in rows if r["model"] == label]
        ratio = mine[-1]["us_per_query"] / mine[0]["us_per_query"]
        Console().print(
            f"{label}: query time at {mine[-1]['samples']:,} / at "
            f"{mine[0]['samples']:,} = {ratio:.2f}x"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
