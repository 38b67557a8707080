"""What every experiment shares: the results file, the progress bar, the comparison table.

An experiment is a function ``run(ctx: Context) -> Report``; :func:`execute` gives it a
context, writes ``results.json`` of the form of the design map and prints our figures beside
the thesis's.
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
) -> Path:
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
    return path
