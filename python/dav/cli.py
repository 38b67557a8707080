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


world_app = typer.Typer(help="Worlds: list, show.", no_args_is_help=True)
app.add_typer(world_app, name="world")


@world_app.command("list")
def world_list() -> None:
    """Lists the built-in worlds."""
    from dav.world import builtin_worlds

    for name in builtin_worlds():
        typer.echo(name)


@world_app.command("show")
def world_show(
    name: Annotated[str, typer.Argument(help="A built-in world's name or a world file.")],
    out: Annotated[Path, typer.Option(help="PNG file to write.")] = Path("world.png"),
) -> None:
    """Draws a world (walls, obstacles, people, landmarks, start, goals) to a PNG file."""
    from dav.world import WorldError, load_world
    from dav.world.draw import show_world

    try:
        world = load_world(name)
    except WorldError as e:
        raise typer.BadParameter(str(e), param_hint="NAME") from None
    typer.echo(show_world(world, out))


if __name__ == "__main__":  # pragma: no cover
    app()
