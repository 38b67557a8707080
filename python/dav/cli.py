"""The ``dav`` command line."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(
    help="Dav in software: developmental learning and the Dav humanoid platform.",
    no_args_is_help=True,
    add_completion=False,
)


@app.callback()
def main() -> None:
    """Dav in software."""


@app.command()
def experiment(
    name: Annotated[str, typer.Argument(help="The experiment to run; 'list' lists them.")],
    quick: Annotated[bool, typer.Option("--quick", help="A small version, for CI.")] = False,
    out: Annotated[Path | None, typer.Option(help="Output folder (default results/NAME).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of every random stream.")] = 0,
) -> None:
    """Re-runs an experiment of the dissertation; writes OUT/results.json and PNG plots."""
    from dav.experiments import EXPERIMENTS
    from dav.experiments.runner import execute

    if name == "list":
        for key in EXPERIMENTS:
            typer.echo(key)
        return
    if name not in EXPERIMENTS:
        raise typer.BadParameter(
            f"unknown experiment {name!r}; known: {', '.join(sorted(EXPERIMENTS))}",
            param_hint="NAME",
        )
    execute(
        name,
        EXPERIMENTS[name],
        quick=quick,
        seed=seed,
        out=out if out is not None else Path("results") / name,
    )


if __name__ == "__main__":  # pragma: no cover
    app()
