"""Experiment ``ihdr-cross``: IHDR on the 2d/100d/200d cross function (thesis Figs. 3.16, 3.17).

Protocol: a stream of noisy samples is learned one by one, each predicted just before it is
learned; the learning curve is the nMSE on the noise-free 41 x 41 grid at checkpoints, the time
is the wall time of predict + learn per sample, and the leaf models (nearest neighbour vs
locally weighted regression) are compared on 200d-cross. Besides the thesis's irrelevant inputs
(small, of N(0, 0.025^2) and N(0, 0.05^2)), 100d and 200d run with irrelevant inputs as wide as
the relevant ones, uniform on [-1, 1] (issue 17), in rows of their own.
"""

from __future__ import annotations

import json
import time

import numpy as np

from dav.datasets import CASES, cross_grid, make_cross, nmse
from dav.experiments.runner import Context, Report
from dav.learn import IHDRRegressor
from dav.plotting import figure, save

CHECKPOINTS = (100, 200, 500, 1_000, 2_000, 5_000, 10_000, 20_000, 50_000, 100_000)
THESIS_NMSE_100K = 0.03  # "nMSE < 0.03 after 100,000 training data points", all three cases


def learning_curve(model, X, y, Xg, yg, checkpoints, advance) -> dict[str, list[float]]:
    """nMSE on the grid and cumulative seconds at each checkpoint of a predict-then-learn run."""
    curve = {"samples": [], "nmse": [], "seconds": []}
    start, elapsed = 0, 0.0
    for stop in checkpoints:
        t0 = time.perf_counter()
        model.predict_then_learn(X[start:stop], y[start:stop])
        elapsed += time.perf_counter() - t0
        curve["samples"].append(stop)
        curve["nmse"].append(nmse(yg, model.predict(Xg)))
        curve["seconds"].append(elapsed)
        advance(stop - start)
        start = stop
    return curve


def _plot_curves(ctx: Context, curves: dict) -> list:
    fig, (ax_err, ax_time) = figure(ncols=2)
    for label, c in curves.items():
        ax_err.loglog(c["samples"], c["nmse"], marker="o", ms=3, label=label)
        ax_time.plot(c["samples"], c["seconds"], marker="o", ms=3, label=label)
    ax_err.axhline(THESIS_NMSE_100K, color="grey", ls="--", lw=1, label="thesis: < 0.03 at 100k")
    ax_err.set(
        xlabel="training samples",
        ylabel="nMSE on the 41 x 41 grid",
        title="learning curves (Fig. 3.17 a)",
    )
    ax_time.set(
        xlabel="training samples",
        ylabel="cumulative predict + learn time (s)",
        title="execution time (Fig. 3.17 b)",
    )
    for ax in (ax_err, ax_time):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    return [save(fig, ctx.out / "learning_curves.png")]


def _plot_surfaces(ctx: Context, yg, surfaces: dict) -> list:
    side = int(round(np.sqrt(len(yg))))
    fig, axes = figure(ncols=1 + len(surfaces), width=4.0, height=3.6)
    panels = {"true function": yg, **surfaces}
    for ax, (title, z) in zip(axes, panels.items(), strict=True):
        im = ax.imshow(
            z.reshape(side, side).T,
            origin="lower",
            extent=(-1, 1, -1, 1),
            vmin=-0.1,
            vmax=1.3,
            cmap="viridis",
        )
        ax.set(title=title, xlabel="x1", ylabel="x2")
    fig.colorbar(im, ax=axes[-1], shrink=0.8)
    return [save(fig, ctx.out / "surfaces_200d.png")]


def run(ctx: Context) -> Report:
    n_train = 20_000 if ctx.quick else 100_000
    checkpoints = [c for c in CHECKPOINTS if c <= n_train]
    runs = [(case, dim, "lwr", "thesis") for case, dim in CASES.items()]
    runs += [("200d", 200, "nn", "thesis")]
    runs += [(case, dim, "lwr", "uniform") for case, dim in CASES.items() if dim > 2]
    curves, metrics, surfaces = {}, {}, {}
    with ctx.progress() as bar:
        for case, dim, leaf, irrelevant in runs:
            label = f"{case}-cross" + (" (nearest-neighbour leaves)" if leaf == "nn" else "")
            if irrelevant == "uniform":
                label, case = f"{case}-cross, uniform irrelevant", f"{case}_uniform"
            task = bar.add_task(label, total=n_train)
            stream = 0 if irrelevant == "thesis" else 20_000  # the uniform runs' own streams
            X, y = make_cross(n_train, dim, rng=ctx.rng(stream + dim), irrelevant=irrelevant)
            Xg, yg = cross_grid(dim, rng=ctx.rng(stream + 10_000 + dim), irrelevant=irrelevant)
            model = IHDRRegressor(leaf_model=leaf)
            curve = learning_curve(
                model, X, y, Xg, yg, checkpoints, lambda k, t=task: bar.advance(t, k)
            )
            curves[label] = curve
            final = curve["nmse"][-1]
            if leaf == "nn":
                metrics["nmse_200d_nn_leaves"] = final
                surfaces["nearest-neighbour leaves"] = model.predict(Xg)
                continue
            metrics[f"nmse_{case}"] = final
            if 10_000 in curve["samples"]:
                metrics[f"nmse_{case}_10k"] = curve["nmse"][curve["samples"].index(10_000)]
            metrics[f"us_per_sample_{case}"] = 1e6 * curve["seconds"][-1] / n_train
            metrics[f"prototypes_{case}"] = model.tree_stats()["prototypes"]
            if case == "200d":
                metrics["nmse_200d_lwr_leaves"] = final
                surfaces["LWR leaves"] = model.predict(Xg)
                grid_200d = yg
    metrics["n_train"] = n_train
    (ctx.out / "curves.json").write_text(json.dumps(curves, indent=1) + "\n")
    plots = _plot_curves(ctx, curves) + _plot_surfaces(ctx, grid_200d, surfaces)
    thesis = {
        "nmse_2d": THESIS_NMSE_100K,
        "nmse_100d": THESIS_NMSE_100K,
        "nmse_200d": THESIS_NMSE_100K,
        "nmse_200d_nn_leaves": 0.099,
        "nmse_200d_lwr_leaves": 0.025,
        "us_per_sample_200d": 5000.0,
    }
    bound = "thesis: an upper bound, at 100k samples"
    wide = "irrelevant inputs uniform on [-1, 1] (issue 17: <= 0.03)"
    notes = {f"nmse_{c}": bound for c in CASES} | {
        "nmse_100d_uniform": wide,
        "nmse_200d_uniform": wide,
        "nmse_200d_nn_leaves": "Fig. 3.16 b, at 100k samples",
        "nmse_200d_lwr_leaves": "Fig. 3.16 c, at 100k samples",
        "us_per_sample_200d": "thesis: ~500 s for 100k samples (2004 PC)",
    }
    return Report(metrics=metrics, thesis=thesis, notes=notes, plots=plots)
