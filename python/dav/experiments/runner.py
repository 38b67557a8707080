"""What every experiment shares: the results file, the progress bar, the comparison table.

An experiment is a function ``run(ctx: Context) -> Report``; :func:`execute` gives it a
context, writes ``results.json`` of the form of the design map and prints our figures beside
the thesis's. Over several seeds (teachings, starts, trials) it runs each into ``seed-K/`` and
writes their mean and range (:func:`summarise`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table


@dataclass
class Context:
    name: str
    quick: bool
    seed: int
    out: Path
    workers: int = 2
    ray: str | None = None  # a Ray address ("auto", "local", host:port) for the trials
    worlds: Path | None = None  # a folder of world files, for the experiments that take one
    dynamics: bool = False  # drive the base through its dynamic model (navigate)
    console: Console = field(default_factory=Console)

    def rng(self, stream: int = 0) -> np.random.Generator:
        """An independent, reproducible generator for each numbered stream of randomness."""
        return np.random.default_rng([self.seed, stream])

    @contextmanager
    def progress(self) -> Iterator[Progress]:
        columns = (
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
        )
        with Progress(*columns, console=self.console, transient=False) as bar:
            yield bar


@dataclass
class Report:
    """Our figures (``metrics``) and the dissertation's under the same keys (``thesis``)."""

    metrics: dict[str, float]
    thesis: dict[str, float]
    notes: dict[str, str] = field(default_factory=dict)
    plots: list[Path] = field(default_factory=list)


def _plain(value):
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_results(ctx: Context, report: Report) -> Path:
    unknown = set(report.thesis) - set(report.metrics)
    if unknown:
        raise ValueError(f"thesis figures without a metric of ours: {sorted(unknown)}")
    doc = {
        "experiment": ctx.name,
        "quick": ctx.quick,
        "seed": ctx.seed,
        "metrics": {k: _plain(v) for k, v in report.metrics.items()},
        "thesis": {k: _plain(v) for k, v in report.thesis.items()},
    }
    ctx.out.mkdir(parents=True, exist_ok=True)
    path = ctx.out / "results.json"
    path.write_text(json.dumps(doc, indent=2) + "\n")
    return path


def comparison_table(ctx: Context, report: Report) -> Table:
    table = Table(title=f"{ctx.name}{' (quick)' if ctx.quick else ''}, seed {ctx.seed}")
    for col in ("metric", "ours", "thesis", "note"):
        table.add_column(col)
    for key, ours in report.metrics.items():
        theirs = report.thesis.get(key)
        table.add_row(
            key,
            f"{ours:.4g}" if isinstance(ours, float) else str(ours),
            "" if theirs is None else f"{theirs:.4g}",
            report.notes.get(key, ""),
        )
    return table


def summarise(name: str, quick: bool, seeds: list[int], reports: list[Report]) -> dict:
    """The results document of several seeds: each metric's mean over them and its range
    (metrics missing or not finite in some seed are left out)."""
    keys = [k for k in reports[0].metrics if all(k in r.metrics for r in reports)]
    metrics, ranges = {}, {}
    for k in keys:
        values = [_plain(r.metrics[k]) for r in reports]
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
            metrics[k] = float(np.mean(values))
            ranges[k] = [float(min(values)), float(max(values))]
    thesis = {k: _plain(v) for k, v in reports[0].thesis.items() if k in metrics}
    return {"experiment": name, "quick": quick, "seeds": seeds, "metrics": metrics,
            "range": ranges, "thesis": thesis}  # fmt: skip


def summary_table(doc: dict, notes: dict[str, str]) -> Table:
    seeds = doc["seeds"]
    table = Table(title=f"{doc['experiment']}, seeds {seeds[0]}-{seeds[-1]}: mean and range")
    for col in ("metric", "mean", "range", "thesis", "note"):
        table.add_column(col)
    for key, mean in doc["metrics"].items():
        lo, hi = doc["range"][key]
        theirs = doc["thesis"].get(key)
        table.add_row(key, f"{mean:.4g}", f"{lo:.4g} - {hi:.4g}",
                      "" if theirs is None else f"{theirs:.4g}", notes.get(key, ""))  # fmt: skip
    return table


def execute(
    name: str,
    run: Callable[[Context], Report],
    *,
    quick: bool,
    seed: int,
    out: Path,
    workers: int = 2,
    ray: str | None = None,
    worlds: Path | None = None,
    dynamics: bool = False,
    console: Console | None = None,
    seeds: int = 1,
) -> Path:
    """Runs the experiment with ``seed`` into ``out``; with ``seeds`` > 1, with seeds ``seed``
    to ``seed + seeds - 1`` into ``out/seed-K``, and their summary into ``out``."""
    if seeds < 1:
        raise ValueError(f"seeds must be at least 1, got {seeds}")
    if seeds > 1:
        console = console or Console()
        reports, ks = [], list(range(seed, seed + seeds))
        for k in ks:
            reports.append(
                _execute_one(
                    name, run, quick, k, out / f"seed-{k}", workers, ray, worlds, dynamics, console
                )  # fmt: skip
            )
        doc = summarise(name, quick, ks, reports)
        path = out / "results.json"
        path.write_text(json.dumps(doc, indent=2) + "\n")
        console.print(summary_table(doc, reports[0].notes))
        console.print(f"results: {path}")
        return path
    _execute_one(name, run, quick, seed, out, workers, ray, worlds, dynamics, console)
    return out / "results.json"


def _execute_one(name, run, quick, seed, out, workers, ray, worlds, dynamics, console) -> Report:
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    ctx = Context(
        name=name,
        quick=quick,
        seed=seed,
        out=out,
        workers=workers,
        ray=ray,
        worlds=worlds,
        dynamics=dynamics,
        console=console or Console(),
    )
    out.mkdir(parents=True, exist_ok=True)
    report = run(ctx)
    path = write_results(ctx, report)
    ctx.console.print(comparison_table(ctx, report))
    for plot in report.plots:
        ctx.console.print(f"plot: {plot}")
    ctx.console.print(f"results: {path}")
    return report
