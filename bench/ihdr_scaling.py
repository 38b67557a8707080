"""IHDR retrieval and learning time, and memory, as the tree grows to a million samples.

Two trees learn the 2d-cross function: the default one, whose incremental vector
quantisation merges near samples (memory should level off), and one with ``vq_radius=0``
that stores every sample as a prototype (issue 17: a query at 1M stored samples within 1.5x
of one at 10k, learning within 2x, memory per prototype near the size of its vectors).

Two orders of the same stream: ``iid`` (each sample anywhere on [-1, 1]^2, so consecutive
samples reach leaves far apart in memory) and ``trajectory`` (the input moves smoothly, as a
robot's senses do, so consecutive samples share a leaf). At each checkpoint the learning
time is that of the last ``--window`` samples learned, and the query time the best of
``--passes`` passes over the same queries drawn i.i.d. (and the learning time the best of as
many fresh trees).

    python bench/ihdr_scaling.py [--n 1000000] [--orders iid,trajectory]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from functools import partial  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from dav.datasets import cross, make_cross  # noqa: E402
from dav.learn import IHDRRegressor  # noqa: E402


def trajectory(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """n samples of the cross along a smooth path that covers [-1, 1]^2 (two incommensurate
    slow sweeps, each modulated), with the stream's noise."""
    t = np.arange(n, dtype=float)
    x1 = np.sin(2e-3 * t) * np.cos(3.1e-6 * t)
    x2 = np.sin(1.3e-3 * t + 1.0) * np.cos(1.9e-6 * t + 0.5)
    y = cross(x1, x2) + rng.normal(0, 0.05, size=n)
    return np.column_stack([x1, x2]), y


def grow(make, X, y, checks, window, Xq, passes) -> list[dict]:
    """Per checkpoint: the best of ``passes`` fresh trees for the learning window (spawns make
    a short window's time lumpy), and of ``passes`` passes of the queries on the last tree."""
    learn_us = {stop: np.inf for stop in checks}
    rows = []
    for last in [False] * (passes - 1) + [True]:
        model, done = make(), 0
        for stop in checks:
            if stop - window > done:
                model.partial_fit(X[done : stop - window], y[done : stop - window])
            t0 = time.perf_counter()
            model.partial_fit(X[stop - window : stop], y[stop - window : stop])
            learn_us[stop] = min(learn_us[stop], 1e6 * (time.perf_counter() - t0) / window)
            done = stop
            if last:
                rows.append({"samples": stop, "query_us": best_query(model, Xq, passes)})
                s = model.tree_stats()
                rows[-1] |= {"bytes_per_prototype": s["bytes"] / s["prototypes"], **s}
    return [r | {"learn_us": learn_us[r["samples"]]} for r in rows]


def best_query(model, Xq, passes: int) -> float:
    """The best time of ``passes`` passes over the queries, in us a query."""
    best = np.inf
    for _ in range(passes):
        t0 = time.perf_counter()
        model.predict(Xq)
        best = min(best, 1e6 * (time.perf_counter() - t0) / len(Xq))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--queries", type=int, default=20_000)
    ap.add_argument("--window", type=int, default=10_000)
    ap.add_argument("--passes", type=int, default=5)
    ap.add_argument("--orders", default="iid,trajectory")
    ap.add_argument("--out", type=Path, default=Path("results/bench/ihdr_scaling.json"))
    args = ap.parse_args()
    checks = [c for c in (10_000, 100_000, 1_000_000, 10_000_000) if c <= args.n]
    if not checks or args.window > checks[0]:
        ap.error(
            f"--n must be at least 10,000 and --window at most 10,000, got {args.n}, {args.window}"
        )
    rng = np.random.default_rng(0)
    Xq, _ = make_cross(args.queries, 2, rng=rng)
    streams = {
        "iid": lambda: make_cross(args.n, 2, rng=rng),
        "trajectory": lambda: trajectory(args.n, rng),
    }
    rows = []
    for order in args.orders.split(","):
        if order not in streams:
            ap.error(f"unknown order {order!r}; choose from {', '.join(streams)}")
        X, y = streams[order]()
        for label, params in (
            ("vector quantisation", {}),
            ("every sample kept", {"vq_radius": 0.0}),
        ):
            grown = grow(
                partial(IHDRRegressor, **params), X, y, checks, args.window, Xq, args.passes
            )
            rows += [{"order": order, "model": label, **r} for r in grown]
    table = Table(title="IHDR on a stationary 2d-cross stream")
    for col in (
        "order",
        "model",
        "samples",
        "learn us",
        "query us",
        "prototypes",
        "depth",
        "MB",
        "B/proto",
    ):
        table.add_column(col)
    for r in rows:
        table.add_row(
            r["order"],
            r["model"],
            f"{r['samples']:,}",
            f"{r['learn_us']:.2f}",
            f"{r['query_us']:.2f}",
            f"{r['prototypes']:,}",
            str(r["depth"]),
            f"{r['bytes'] / 2**20:.1f}",
            f"{r['bytes_per_prototype']:.0f}",
        )
    console = Console()
    console.print(table)
    for order, label in dict.fromkeys((r["order"], r["model"]) for r in rows):
        mine = [r for r in rows if (r["order"], r["model"]) == (order, label)]
        first, last = mine[0], mine[-1]
        console.print(
            f"{order}, {label}: at {last['samples']:,} / at {first['samples']:,}: query "
            f"{last['query_us'] / first['query_us']:.2f}x, learning "
            f"{last['learn_us'] / first['learn_us']:.2f}x"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
