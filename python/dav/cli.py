"""The ``dav`` command line."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperGroup


class OneLineErrors(TyperGroup):
    """Every usage error as one line, ``dav: error: <option>: <problem>``, not a panel."""

    def main(self, *args, **kwargs):
        kwargs["standalone_mode"] = False
        try:
            code = super().main(*args, **kwargs)
        except typer.Abort:
            typer.echo("dav: aborted", err=True)
            sys.exit(1)
        except typer.TyperException as e:
            if type(e).__name__ == "NoArgsIsHelpError":  # `dav` alone: the help, no error
                sys.exit(0)
            typer.echo(f"dav: error: {e.format_message()}", err=True)
            sys.exit(getattr(e, "exit_code", 2))
        sys.exit(code if isinstance(code, int) else 0)


app = typer.Typer(
    cls=OneLineErrors,
    help="Dav in software: developmental learning and the Dav humanoid platform.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(show: bool) -> None:
    if show:
        from dav import __version__, _core

        typer.echo(f"dav {__version__} (Rust core {_core.build_info()})")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="The version, and the core's."
        ),
    ] = False,
) -> None:
    """Dav in software."""


@app.command()
def experiment(
    name: Annotated[str, typer.Argument(help="The experiment to run; 'list' lists them.")],
    quick: Annotated[bool, typer.Option("--quick", help="A small version, for CI.")] = False,
    out: Annotated[Path | None, typer.Option(help="Output folder (default results/NAME).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of every random stream.")] = 0,
    seeds: Annotated[
        int, typer.Option(help="Run seeds SEED .. SEED+N-1; report their mean and range.")
    ] = 1,
    workers: Annotated[int, typer.Option(help="Worker processes for independent runs.")] = 2,
    ray: Annotated[
        str | None, typer.Option(help="Run the trials on Ray: auto, local or host:port.")
    ] = None,
    worlds: Annotated[
        Path | None,
        typer.Option(help="barn: a folder of converted worlds (barn-NNN.yaml), not the package's."),
    ] = None,
    dynamics: Annotated[
        bool,
        typer.Option(
            "--dynamics", help="navigate: drive the base through its dynamic model and controller."
        ),
    ] = False,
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
    if seeds < 1:
        raise typer.BadParameter(f"must be at least 1, got {seeds}", param_hint="--seeds")
    if dynamics and name != "navigate":
        raise typer.BadParameter(
            f"only navigate takes --dynamics, not {name}", param_hint="--dynamics"
        )
    if worlds is not None:
        from dav.experiments import barn

        if name != "barn":
            raise typer.BadParameter(
                f"only barn takes a world folder, not {name}", param_hint="--worlds"
            )
        try:
            barn.check_folder(worlds)
        except ValueError as e:
            raise typer.BadParameter(str(e), param_hint="--worlds") from None
    execute(
        name,
        EXPERIMENTS[name],
        quick=quick,
        seed=seed,
        out=out if out is not None else Path("results") / name,
        workers=workers,
        ray=ray,
        worlds=worlds,
        dynamics=dynamics,
        seeds=seeds,
    )


world_app = typer.Typer(help="Worlds: list, show.", no_args_is_help=True)
app.add_typer(world_app, name="world")


@world_app.command("list")
def world_list() -> None:
    """Lists the built-in worlds."""
    from dav.world import builtin_worlds

    for name in builtin_worlds():
        typer.echo(name)
    typer.echo("barn-000 ... barn-299  (the 300 BARN benchmark worlds)")


@world_app.command("import-barn")
def world_import_barn(
    checkout: Annotated[
        Path, typer.Argument(help="A the-barn-challenge checkout (or its worlds/BARN folder).")
    ],
    out_dir: Annotated[Path, typer.Argument(help="Folder to write barn-NNN.yaml to.")],
) -> None:
    """Converts the BARN worlds of a the-barn-challenge checkout (Gazebo world_N.world and
    path_files/path_N.npy) into world files, by the rules of the package's BARN notice; use
    them with `dav experiment barn --worlds OUT_DIR`."""
    from dav.world.barn import import_barn

    try:
        written = import_barn(checkout, out_dir)
    except (ValueError, OSError) as e:  # a WorldError, or a path file numpy cannot read
        raise typer.BadParameter(_reason(e), param_hint="CHECKOUT") from None
    typer.echo(f"{out_dir}: {len(written)} BARN worlds written")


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


def _world(name: str):
    from dav.world import WorldError, load_world

    try:
        return load_world(name)
    except WorldError as e:
        raise typer.BadParameter(str(e), param_hint="--world") from None


body_app = typer.Typer(help="Dav's body: its model for other tools.", no_args_is_help=True)
app.add_typer(body_app, name="body")


@body_app.command("urdf")
def body_urdf() -> None:
    """Prints the body's kinematic tree and assumed inertias as URDF (dav body urdf > dav.urdf)."""
    from dav.body.urdf import to_urdf

    typer.echo(to_urdf(), nl=False)


@body_app.command("show")
def body_show(
    pose: Annotated[str, typer.Option(help="A named pose: upright, zero, reach.")] = "upright",
    q: Annotated[
        list[str] | None, typer.Option(help="A joint value on top of the pose: NAME=RADIANS.")
    ] = None,
    out: Annotated[Path, typer.Option(help="PNG file to write.")] = Path("body.png"),
) -> None:
    """Draws the body's kinematic skeleton in 3-D at a pose."""
    from dav.body import draw

    try:
        values = dict(draw.pose(pose))
    except ValueError as e:
        raise typer.BadParameter(str(e), param_hint="--pose") from None
    for item in q or []:
        name, _, value = item.partition("=")
        try:
            values[name] = float(value)
        except ValueError:
            raise typer.BadParameter(
                f"expected NAME=RADIANS, got {item!r}", param_hint="--q"
            ) from None
    try:
        typer.echo(draw.draw_body(values, out, title=f"Dav at pose {pose}"))
    except ValueError as e:
        raise typer.BadParameter(str(e), param_hint="--q") from None


@app.command()
def train(
    world: Annotated[str, typer.Option(help="A built-in world or a world file.")],
    out: Annotated[Path, typer.Option(help="Brain file to write.")],
    minutes: Annotated[float, typer.Option(help="Simulated minutes of teaching.")] = 4.0,
    goal: Annotated[
        str | None, typer.Option(help="Teach driving to this goal (else: wander safely).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the simulator.")] = 0,
) -> None:
    """Teaches a new brain on line with the scripted teacher, then saves it: the experiments'
    goal-directed brain and teacher with --goal, their obstacle-avoidance pair without."""
    from dav.nav import presets
    from dav.nav.drive import drive

    if not minutes > 0:
        raise typer.BadParameter(
            f"must be a positive number of minutes, got {minutes}", param_hint="--minutes"
        )
    w = _world(world)
    target = _goal(w, goal)
    if target is None:
        brain, teacher = presets.avoidance_brain(), presets.avoidance_teacher()
    else:
        brain, teacher = presets.goal_brain(), presets.goal_teacher()
    sim = _simulator(w, seed)
    planner = None if target is None else presets.planner(w)
    result = drive(
        sim,
        brain,
        seconds=60 * minutes,
        goal=target,
        planner=planner,
        teacher=teacher,
        heading_in_context=target is not None,
    )
    try:
        brain.save(out)
    except OSError as e:
        raise typer.BadParameter(f"cannot write {out}: {e.strerror}", param_hint="--out") from None
    typer.echo(
        f"{out}: {brain.samples} samples taught in {result.time:.0f} s, "
        f"{result.collisions} collisions, tree {brain.tree.tree_stats()}"
    )


def _reason(error: Exception) -> str:
    """An error's message, with an OS error's file name and reason instead of its errno."""
    if isinstance(error, OSError) and error.strerror:
        return f"{error.filename}: {error.strerror}" if error.filename else error.strerror
    return str(error)


def _place(world, text: str, hint: str):
    """X,Y[,YAW] in the world's own frame, in the simulator's coordinates."""
    from dav.world import WorldError
    from dav.world.places import place

    try:
        coords = [float(v) for v in text.split(",")]
        return place(world, coords, hint.lstrip("-"))
    except ValueError as e:
        if isinstance(e, WorldError):
            raise typer.BadParameter(str(e), param_hint=hint) from None
        problem = f"expected numbers X,Y[,YAW], got {text!r}"
        raise typer.BadParameter(problem, param_hint=hint) from None


def _simulator(world, seed: int, dynamics: bool = False, start=None):
    from dav.world import WorldError
    from dav.world.sim import Simulator

    try:
        return Simulator(world, seed=seed, dynamics=dynamics, start=start)
    except WorldError as e:
        hint = "--start" if start is not None else "--world"
        raise typer.BadParameter(str(e), param_hint=hint) from None


def _goal(world, name: str | None):
    """A goal by name, or as X,Y in the world's own frame (a ROS map's map frame)."""
    if name is None:
        return None
    if "," in name:
        return tuple(_place(world, name, "--goal")[:2])
    if name not in world.goals:
        raise typer.BadParameter(
            f"unknown goal {name!r}; {world.name} has {', '.join(world.goals) or 'none'}",
            param_hint="--goal",
        )
    return world.goals[name]


@app.command()
def navigate(
    world: Annotated[str, typer.Option(help="A built-in world or a world file.")],
    brain: Annotated[Path, typer.Option(help="A brain file (dav train, experiments).")],
    goal: Annotated[
        str | None,
        typer.Option(help="Drive to this goal with the planner: a name, or X,Y (world's frame)."),
    ] = None,
    start: Annotated[
        str | None,
        typer.Option(help="Start at X,Y,YAW in the world's frame (a ROS map's map frame)."),
    ] = None,
    wander: Annotated[bool, typer.Option("--wander", help="Avoid obstacles, no goal.")] = False,
    minutes: Annotated[float, typer.Option(help="Simulated minutes at most.")] = 3.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the figures as JSON.")] = False,
    seed: Annotated[int, typer.Option(help="Seed of the simulator.")] = 0,
    dynamics: Annotated[
        bool, typer.Option("--dynamics", help="Drive the base through its dynamic model.")
    ] = False,
    server: Annotated[
        str | None,
        typer.Option(help="HOST:PORT of a device server (dav serve) to drive instead."),
    ] = None,
    secret: Annotated[
        str | None, typer.Option(envvar="DAV_SECRET", help="The device server's shared secret.")
    ] = None,
    view: Annotated[
        int | None,
        typer.Option(help="Show the run live in Foxglove on this port (ws://127.0.0.1:PORT)."),
    ] = None,
) -> None:
    """Drives a saved brain in a world; reports success, collisions, time, path length and
    minimum clearance. With --server the robot is the device server's (lock-stepped: the
    same figures as in-process for the server's seed)."""
    import json

    from dav.nav import presets
    from dav.nav.drive import drive
    from dav.nav.navigator import Brain
    from dav.persist import BrainFileError

    if (goal is None) == (not wander):
        raise typer.BadParameter("give exactly one of --goal G and --wander")
    if server is not None:
        _address(server, "--server")
    if not minutes > 0:
        raise typer.BadParameter(
            f"must be a positive number of minutes, got {minutes}", param_hint="--minutes"
        )
    w = _world(world)
    try:
        b = Brain.load(brain)
    except (BrainFileError, OSError) as e:
        raise typer.BadParameter(_reason(e), param_hint="--brain") from None
    target = _goal(w, goal)
    planner = None if target is None else presets.planner(w)
    first = None if start is None else _place(w, start, "--start")
    if first is not None and len(first) != 3:
        raise typer.BadParameter("expected X,Y,YAW", param_hint="--start")
    if server is not None:
        if first is not None:
            raise typer.BadParameter("the server's robot starts where it is", param_hint="--start")
        sim = _remote(server, secret, w)
    else:
        sim = _simulator(w, seed, dynamics, first)
    live = None if view is None else _live_view(view, w)
    try:
        result = drive(sim, b, seconds=60 * minutes, goal=target, planner=planner,
                       on_cycle=None if live is None else _show(live, sim, planner))  # fmt: skip
    finally:
        if live is not None:
            live.close()
    figures = result.summary()
    if as_json:
        typer.echo(json.dumps(figures))
    else:
        for k, v in figures.items():
            typer.echo(f"{k}: {v}")


@app.command()
def teach(
    world: Annotated[str, typer.Option(help="A built-in world or a world file.")] = "msu-floor2",
    brain: Annotated[Path | None, typer.Option(help="A brain file to start from.")] = None,
    port: Annotated[int, typer.Option(help="Port to serve on.")] = 8000,
    host: Annotated[
        str, typer.Option(help="Address to serve on; anything but loopback exposes the robot.")
    ] = "127.0.0.1",
    folder: Annotated[Path, typer.Option(help="Where the brain and recordings go.")] = Path(
        "teach"
    ),
    teacher: Annotated[
        bool, typer.Option("--teacher/--no-teacher", help="Start with the scripted teacher on.")
    ] = True,
    new: Annotated[
        bool,
        typer.Option("--new", help="Start a new brain beside the folder's (never over it)."),
    ] = False,
    token: Annotated[
        str | None,
        typer.Option(
            envvar="DAV_TOKEN",
            help="Secret every request must carry; made up when serving beyond loopback.",
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the simulator.")] = 0,
    seconds: Annotated[
        float | None, typer.Option(help="Stop after this many seconds (scripts, CI).")
    ] = None,
    open_page: Annotated[
        bool, typer.Option("--open", help="Open the page in the default web browser.")
    ] = False,
    server: Annotated[
        str | None,
        typer.Option("--server", help="HOST:PORT of a device server (dav serve) to teach."),
    ] = None,
    secret: Annotated[
        str | None, typer.Option(envvar="DAV_SECRET", help="The device server's shared secret.")
    ] = None,
) -> None:
    """Teach the robot in the browser: serves the teaching UI (Ctrl-C saves and stops)."""
    import socket

    from dav.net import is_loopback
    from dav.persist import BrainFileError
    from dav.teach.guard import new_token
    from dav.teach.server import AUTOSAVE, serve
    from dav.teach.session import Session

    robot = None if server is None else _remote(server, secret, _world(world))
    _world(world)
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as uvicorn does
        try:
            probe.bind((host, port))
        except OSError as e:
            raise typer.BadParameter(
                f"cannot serve on {host}:{port} ({e.strerror}); choose another with --port",
                param_hint="--port",
            ) from None
    try:
        session = Session(
            world, brain=brain, folder=folder, teacher=teacher, new=new, seed=seed, sim=robot
        )
    except BrainFileError as e:
        raise typer.BadParameter(str(e), param_hint="--brain") from None
    if token is None and not is_loopback(host):
        token = new_token()
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{port}/" + (f"?token={token}" if token else "")
    typer.echo(f"Dav is learning in {session.world.name}: open {url}")
    state = f"resumed ({session.brain.samples} samples)" if session.resumed else "new"
    typer.echo(
        f"brain: {session.save_to}, {state} (autosaved every {AUTOSAVE:.0f} s and on Ctrl-C); "
        f"recording: {session.recording}"
    )
    if open_page:
        import threading
        import webbrowser

        threading.Timer(1.0, webbrowser.open, [url]).start()
    serve(session, host=host, port=port, token=token, seconds=seconds)
    typer.echo(f"saved {session.save_to}: {session.brain.samples} samples learned")


@app.command()
def serve(
    config: Annotated[
        str, typer.Option(help="A built-in configuration (dav, navigation) or a TOML file.")
    ] = "dav",
    world: Annotated[str | None, typer.Option(help="The world to simulate.")] = None,
    bind: Annotated[
        str | None, typer.Option(help="HOST:PORT; anything but loopback needs --secret.")
    ] = None,
    lockstep: Annotated[
        bool,
        typer.Option("--lockstep", help="The world advances only when a client steps its clock."),
    ] = False,
    seed: Annotated[int | None, typer.Option(help="Seed of the simulator.")] = None,
    dynamics: Annotated[
        bool, typer.Option("--dynamics", help="Drive the base through its dynamic model.")
    ] = False,
    secret: Annotated[
        str | None,
        typer.Option(envvar="DAV_SECRET", help="Shared secret: every datagram is then signed."),
    ] = None,
    seconds: Annotated[
        float | None, typer.Option(help="Stop after this many seconds (scripts, CI).")
    ] = None,
) -> None:
    """Serves the simulated robot's devices over UDP (thesis 2.6; docs/server.md)."""
    import time

    from dav.server.system import ConfigError, System, read_config

    try:
        cfg = read_config(config)
    except ConfigError as e:
        raise typer.BadParameter(str(e), param_hint="--config") from None
    world_cfg = cfg.setdefault("world", {})
    if world is not None:
        world_cfg["name"] = _world(world).name
    world_cfg.update({"lockstep": lockstep or world_cfg.get("lockstep", False)})
    world_cfg.update({"dynamics": dynamics or world_cfg.get("dynamics", False)})
    if seed is not None:
        world_cfg["seed"] = seed
    if bind is not None:
        cfg.setdefault("server", {})["bind"] = bind
    try:
        system = System(cfg, secret=secret.encode() if secret else None, source=config)
    except (ConfigError, ValueError) as e:
        raise typer.BadParameter(str(e), param_hint="--config") from None
    except OSError as e:
        raise typer.BadParameter(_reason(e), param_hint="--bind") from None
    host, port = system.address
    pace = "lock-stepped" if system.robot.lockstep else "in real time"
    typer.echo(f"Dav's device server on {host}:{port}: {system.robot.world.name}, {pace}")
    for d in system.server.devices.values():
        typer.echo(f"  {d.name:13s} {d.driver:10s} {d.rate:6.1f} Hz  {d.fields[:60]}")
    started = time.monotonic()
    with system:
        try:
            time.sleep(seconds) if seconds is not None else _wait_for_interrupt()
        except KeyboardInterrupt:
            pass
        buses = [t.summary() for t in system.network.timing] if system.network else []
    elapsed = time.monotonic() - started
    stats = system.server.stats
    typer.echo(
        f"served {stats['clients']} clients: {stats['received']} datagrams in, "
        f"{stats['sent']} out, {stats['malformed'] + stats['unauthenticated']} refused"
    )
    if buses:
        loads = ", ".join(
            f"can{k} {b['load']:.0%} (frame latency mean {1e6 * b['mean_latency_s']:.0f} us, "
            f"worst {1e6 * b['worst_latency_s']:.0f} us)"
            for k, b in enumerate(buses)
        )
        typer.echo(f"CAN at 1 Mbit/s, load over the last second: {loads}")
        periods = system.plant.steps
        typer.echo(f"ACU servo: {periods} periods of 1 ms in {elapsed:.1f} s of wall time")


@app.command()
def view(
    server: Annotated[str, typer.Option(help="HOST:PORT of the device server (dav serve).")] = (
        "127.0.0.1:6665"
    ),
    port: Annotated[int, typer.Option(help="Port of the Foxglove WebSocket (loopback).")] = 8765,
    secret: Annotated[
        str | None, typer.Option(envvar="DAV_SECRET", help="The device server's shared secret.")
    ] = None,
    seconds: Annotated[
        float | None, typer.Option(help="Stop after this many seconds (scripts, CI).")
    ] = None,
) -> None:
    """Shows a device server's robot live in Foxglove (ws://127.0.0.1:PORT): laser, pose,
    world, joints."""
    from dav.server import Client, Mode
    from dav.server.liveview import LiveView, relay
    from dav.world.load import load_world

    where = _address(server, "--server")
    try:
        client = Client(where, mode=Mode.NEW, rate=20, secret=secret.encode() if secret else None)
    except (TimeoutError, OSError) as e:
        raise typer.BadParameter(_reason(e), param_hint="--server") from None
    served = client.server_name.partition(": ")[2]
    world = load_world(served) if served else None
    try:
        live = LiveView(port=port)
    except (OSError, RuntimeError) as e:
        client.bye()
        raise typer.BadParameter(_reason(e), param_hint="--port") from None
    typer.echo(f"Foxglove: open ws://127.0.0.1:{live.port} (the robot of {served or server})")
    try:
        n = relay(client, live, world, seconds=seconds)
    except KeyboardInterrupt:
        n = 0
    finally:
        live.close()
        client.bye()
    typer.echo(f"relayed {n} messages")


def _wait_for_interrupt() -> None:
    """Blocks until Ctrl-C."""
    import threading

    threading.Event().wait()


def _live_view(port: int, world):
    from dav.server.liveview import LiveView

    try:
        live = LiveView(port=port)
    except (OSError, RuntimeError) as e:
        raise typer.BadParameter(_reason(e), param_hint="--view") from None
    live.world(world.segments())
    typer.echo(f"Foxglove: open ws://127.0.0.1:{live.port}", err=True)
    return live


def _show(live, sim, planner):
    """An on_cycle callback showing each cycle's scan, pose and planned path."""
    bearings = sim.laser.bearings
    angles = (bearings[0], bearings[-1])

    def show(cycle) -> None:
        r = cycle.result
        live.scan(r.time, r.scan, angles)
        live.pose(r.time, r.pose)
        if planner is not None:
            live.path(r.time, planner.path(r.pose))

    return show


def _address(text: str, hint: str) -> tuple[str, int]:
    from dav.server.system import ConfigError, address

    try:
        return address(text, hint)
    except ConfigError as e:
        raise typer.BadParameter(str(e).removeprefix(f"{hint}: "), param_hint=hint) from None


def _remote(address: str, secret: str | None, world):
    """A RemoteSimulator of the device server at HOST:PORT."""
    from dav.server import Client, Mode
    from dav.server.remote import RemoteSimulator

    where = _address(address, "--server")
    key = secret.encode() if secret else None
    try:
        return RemoteSimulator(Client(where, mode=Mode.PULL, secret=key), world)
    except (TimeoutError, ValueError, OSError) as e:
        raise typer.BadParameter(_reason(e), param_hint="--server") from None


@app.command()
def replay(
    log: Annotated[Path, typer.Argument(help="A teaching recording (.mcap).")],
    brain: Annotated[Path, typer.Option(help="Brain file to write.")],
) -> None:
    """Retrains a brain from a teaching session's recording."""
    from dav.teach.recording import replay as retrain

    try:
        b = retrain(log)
    except (OSError, ValueError) as e:
        raise typer.BadParameter(_reason(e), param_hint="LOG") from None
    try:
        b.save(brain)
    except OSError as e:
        raise typer.BadParameter(_reason(e), param_hint="--brain") from None
    typer.echo(f"{brain}: {b.samples} samples, {b.values.rewards} rewards")


if __name__ == "__main__":  # pragma: no cover
    app()
