"""CCIPCA against scikit-learn's IncrementalPCA at d = 5632 (an 88 x 64 image, thesis 3.5.2).

Data with a known spectrum and a non-zero mean: x = mu + Q diag(sqrt(lambda)) z + noise of
variance 0.1, Q a random orthonormal 5632 x 20, lambda_i = 100 * 0.8^i. Both models see the same
chunks of the same stream; we report microseconds per sample and the smallest |cos| between the
top-5 estimated and true eigenvectors after 1k, 5k and 20k samples. One BLAS thread.

    python bench/ccipca.py [--n 20000] [--dim 5632]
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
from sklearn.decomposition import IncrementalPCA  # noqa: E402

from dav.learn import CCIPCA  # noqa: E402

CHECKS = (1_000, 5_000, 20_000)
CHUNK = 500


def top5_cos(components: np.ndarray, Q: np.ndarray) -> float:
    return float(np.abs(np.sum(components[:5] * Q[:, :5].T, axis=1)).min())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=20_000)
    ap.add_argument("--dim", type=int, default=5632)
    ap.add_argument("--k", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("results/bench/ccipca.json"))
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    Q, _ = np.linalg.qr(rng.normal(size=(args.dim, 20)))
    lam = 100 * 0.8 ** np.arange(20)
    mu = rng.normal(0, 5.0, size=args.dim)
    ours, theirs = CCIPCA(n_components=args.k), IncrementalPCA(args.k, batch_size=100)
    seconds = {"CCIPCA (dav)": 0.0, "IncrementalPCA (scikit-learn)": 0.0}
    cos = {name: {} for name in seconds}
    for start in range(0, args.n, CHUNK):
        m = min(CHUNK, args.n - start)
        X = mu + (rng.normal(size=(m, 20)) * np.sqrt(lam)) @ Q.T
        X += rng.normal(0, np.sqrt(0.1), size=(m, args.dim))
        for name, model in (("CCIPCA (dav)", ours), ("IncrementalPCA (scikit-learn)", theirs)):
            t0 = time.perf_counter()
            if model is ours:
                model.partial_fit(X)
            else:
                for s in range(0, m, 100):
                    model.partial_fit(X[s : s + 100])
            seconds[name] += time.perf_counter() - t0
            if start + m in CHECKS:
                cos[name][start + m] = top5_cos(model.components_, Q)
    table = Table(title=f"top-5 eigenvectors, d = {args.dim}, k = {args.k}, one core")
    for col in ("model", "us/sample", *(f"min |cos| at {c // 1000}k" for c in CHECKS)):
        table.add_column(col)
    rows = []
    for name in seconds:
        us = 1e6 * seconds[name] / args.n
        rows.append({"model": name, "us_per_sample": us, "cos": cos[name]})
        table.add_row(name, f"{us:.0f}", *(f"{cos[name].get(c, float('nan')):.4f}" for c in CHECKS))
    Console().print(table)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
