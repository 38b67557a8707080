"""IHDR against incremental peers on the cross function (thesis 3.5.3), one run, one table.

Protocol (the thesis's): N(0, 0.1^2) output noise, the thesis's irrelevant inputs (or uniform
ones on [-1, 1] with ``--irrelevant uniform``), every sample predicted then learned, nMSE on the
noise-free 41 x 41 grid, one BLAS thread. Each model runs in a fresh process so that its
memory can be measured; a peer that would take longer than ``--budget`` seconds stops early and
is reported at the samples it reached.

    python bench/ihdr_cross.py                       # all cases, all peers (~15 minutes)
    python bench/ihdr_cross.py --cases 2d --models ihdr,mlp --n 20000
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import multiprocessing as mp  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from dav.datasets import CASES, cross_grid, make_cross, nmse  # noqa: E402

CHECKS = (10_000, 100_000)
# LWPR (reference C library) measured by the author on this machine, same protocol.
LWPR = {
    "2d": {"nmse_10k": 0.028, "nmse_final": 0.0139, "us": 4.7},
    "100d": {"nmse_final": 0.0092, "us": 880.0, "note": "told each input's scale"},
    "200d": {"nmse_10k": 0.048, "nmse_final": 0.038, "us": 3880.0, "note": "told scales"},
}


def _rss_bytes() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class Learner:
    """A uniform predict-then-learn face over our model and the peers."""

    def __init__(self, name: str):
        self.name = name
        if name in ("ihdr", "ihdr-nn"):
            from dav.learn import IHDRRegressor

            self.model = IHDRRegressor(leaf_model="nn" if name == "ihdr-nn" else "lwr")
        elif name == "mlp":
            from sklearn.neural_network import MLPRegressor

            self.model = MLPRegressor(hidden_layer_sizes=(64, 64), random_state=0)
            self.fitted = False
        else:
            from river import neighbors, rules, tree

            self.model = {
                "river-htr": tree.HoeffdingTreeRegressor,
                "river-amrules": rules.AMRules,
                "river-knn": lambda: neighbors.KNNRegressor(n_neighbors=5),
            }[name]()

    def stream(self, X, y) -> None:
        """Predict then learn every row (batches of 32 for the MLP, whose API is batched)."""
        if self.name.startswith("ihdr"):
            self.model.predict_then_learn(X, y)
        elif self.name == "mlp":
            for s in range(0, len(X), 32):
                xb, yb = X[s : s + 32], y[s : s + 32]
                if self.fitted:
                    self.model.predict(xb)
                self.model.partial_fit(xb, yb)
                self.fitted = True
        else:
            for row, t in zip(X, y, strict=True):
                x = dict(enumerate(row))
                self.model.predict_one(x)
                self.model.learn_one(x, t)

    def predict(self, X) -> np.ndarray:
        if self.name.startswith("ihdr") or self.name == "mlp":
            return self.model.predict(X)
        return np.array([self.model.predict_one(dict(enumerate(row))) for row in X])


def run_one(name, case, n, irrelevant, budget, seed, queue) -> None:
    dim = CASES[case]
    X, y = make_cross(n, dim, rng=np.random.default_rng([seed, dim]), irrelevant=irrelevant)
    Xg, yg = cross_grid(dim, rng=np.random.default_rng([seed, 10_000 + dim]), irrelevant=irrelevant)
    learner = Learner(name)
    rss0 = _rss_bytes()
    res = {"model": name, "case": case, "irrelevant": irrelevant}
    done, elapsed, chunk = 0, 0.0, 1000
    while done < n:
        stop = min(n, done + chunk)
        t0 = time.perf_counter()
        learner.stream(X[done:stop], y[done:stop])
        elapsed += time.perf_counter() - t0
        done = stop
        if done in CHECKS:
            res[f"nmse_{done // 1000}k"] = nmse(yg, learner.predict(Xg))
        if elapsed > budget and done < n:
            break
    res["samples"] = done
    res["nmse_final"] = nmse(yg, learner.predict(Xg))
    res["us_per_sample"] = 1e6 * elapsed / done
    res["memory_mb"] = (_rss_bytes() - rss0) / 2**20
    queue.put(res)


def measure(name, case, n, irrelevant, budget, seed) -> dict:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=run_one, args=(name, case, n, irrelevant, budget, seed, queue))
    proc.start()
    proc.join()
    if proc.exitcode != 0:
        raise RuntimeError(f"{name} on {case}-cross failed (exit code {proc.exitcode})")
    return queue.get()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--cases", default="2d,100d,200d")
    ap.add_argument("--models", default="ihdr,ihdr-nn,mlp,river-htr,river-amrules,river-knn")
    ap.add_argument("--irrelevant", default="thesis,uniform")
    ap.add_argument("--budget", type=float, default=120.0, help="seconds per peer and case")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("results/bench/ihdr_cross.json"))
    args = ap.parse_args()
    console = Console()
    rows = []
    for irrelevant in args.irrelevant.split(","):
        for case in args.cases.split(","):
            if case == "2d" and irrelevant == "uniform":
                continue  # no irrelevant inputs in 2-D
            for name in args.models.split(","):
                res = measure(name, case, args.n, irrelevant, args.budget, args.seed)
                console.print(res)
                rows.append(res)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1) + "\n")
    table = Table(title=f"cross function, {args.n} samples, predict then learn, one core")
    for col in ("case", "irrelevant", "model", "nMSE 10k", "nMSE final (at n)", "us/sample", "MB"):
        table.add_column(col)

    def fmt(v):
        return "" if v is None else f"{v:.4g}"

    for r in rows:
        table.add_row(
            r["case"],
            r["irrelevant"],
            r["model"],
            fmt(r.get("nmse_10k")),
            f"{r['nmse_final']:.4g} ({r['samples'] // 1000}k)",
            f"{r['us_per_sample']:.3g}",
            f"{r['memory_mb']:.0f}",
        )
    for case, ref in LWPR.items():
        if case in args.cases.split(",") and "thesis" in args.irrelevant:
            table.add_row(
                case,
                "thesis",
                "LWPR (C, quoted)",
                fmt(ref.get("nmse_10k")),
                f"{ref['nmse_final']:.4g} (100k) {ref.get('note', '')}",
                f"{ref['us']:.3g}",
                "",
            )
    console.print(table)


if __name__ == "__main__":
    main()
