"""A teaching session: the robot, its brain, the teachers and the recording, one cycle at a time.

The robot performs from its brain every mental cycle; a person's imposed action (a click on
the arc of eq. 5.14) or, when it is switched on, the scripted teacher's correction trains the
brain and is executed (thesis 4.2, Fig. 4.3); rewards reach the value system. Every sample and
reward is recorded (:mod:`dav.teach.recording`); the brain is saved atomically by
:meth:`Session.save`. The web server (:mod:`dav.teach.server`) calls :meth:`Session.cycle` at
10 Hz, shows :meth:`Session.snapshot` and saves every 30 s.
"""

from __future__ import annotations

import math
import os
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

import numpy as np

from dav.nav.arcs import arc_command
from dav.nav.drive import Cycle, Episode
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.nav.route import Route
from dav.teach.recording import Recorder
from dav.world import load_world
from dav.world.sim import Simulator

HOLD = 0.5  # seconds of wall-clock time a click keeps its action imposed, whatever the speed
HISTORY_EVERY = 1.0  # simulated seconds between two points of the learning history
CORRECTED_WINDOW = 100  # cycles over which the share corrected by a teacher is counted


class Session:
    """See the module docstring.

    Parameters
    ----------
    world : str or Path
        A built-in world's name or a world file; a world with a ``meta.loop`` is taught as a
        wall-following loop, any other one by wandering.
    brain : path or None
        A saved brain to start from (and to autosave to, unless ``save_to`` says otherwise).
        Without one, the folder's ``brain.dav`` is resumed when it exists.
    save_to : path or None
        Where the brain is saved; default ``brain.dav`` in ``folder``.
    folder : path
        Where the brain and the recordings go; a page names brains only inside it.
    new : bool
        Start a new brain even though the folder has one; it is saved beside the old one
        (``brain-2.dav``, ...), which is never overwritten.
    teacher : bool
        Whether the scripted teacher starts switched on.
    clock : callable
        Wall-clock seconds (``time.monotonic``): how long a click holds its action.
    sim : Simulator-like or None
        The robot to teach; default a simulator of ``world`` with ``seed``. A
        :class:`~dav.server.remote.RemoteSimulator` teaches one behind a device server.
    """

    def __init__(
        self,
        world: str | os.PathLike[str] = "msu-floor2",
        *,
        brain: str | os.PathLike[str] | None = None,
        save_to: str | os.PathLike[str] | None = None,
        folder: str | os.PathLike[str] = "teach",
        teacher: bool = True,
        new: bool = False,
        seed: int = 0,
        clock: Callable[[], float] = time.monotonic,
        sim=None,
    ):
        self.clock = clock
        self.world = load_world(world)
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        loop = self.world.meta.get("loop")
        default = self.folder / "brain.dav"
        if brain is None and default.exists() and not new:
            brain = default
        self.resumed = brain is not None
        self.brain = (
            Brain.load(brain) if brain is not None else Brain.for_teaching(loop is not None)
        )
        self.save_to = Path(save_to or brain or _free_name(default))
        self.sim = sim if sim is not None else Simulator(self.world, seed=seed)
        self._loop = loop
        self.oracle = Oracle()
        self.teacher_on = teacher
        self.paused = False
        stamp = time.strftime("%Y%m%d-%H%M%S")
        # never over another session's recording
        self.recording = _free_name(self.folder / f"session-{stamp}.mcap")
        bearings = self.sim.laser.bearings
        self.recorder = Recorder(
            self.recording,
            {"world": self.world.name, "loop": str(int(loop is not None))},
            angles=(bearings[0], bearings[-1]),
        )
        self.imposed: tuple[np.ndarray, float] | None = None  # (action, until clock time)
        # the learning over time, one point a simulated second, the last hour of it
        self.history: deque[dict] = deque(maxlen=3600)
        self._sources: deque[str] = deque(maxlen=CORRECTED_WINDOW)
        self.rewards = {"good": 0, "bad": 0}
        self.cycle_ms = 0.0
        self.saved_samples = self.brain.samples
        self.last: Cycle | None = None
        self._collisions_before = 0  # collisions of the episodes before a reset
        self._start_episode()

    def _start_episode(self) -> None:
        self.route = Route(self._loop) if self._loop is not None else None
        self.episode = Episode(
            self.sim,
            self.brain,
            route=self.route,
            heading_in_context=False,
            teacher=self.oracle if self.teacher_on else None,
            values=True,
        )

    # -- commands ------------------------------------------------------------------------------

    def impose(self, v: float, omega: float) -> tuple[float, float]:
        """Imposes (v, omega), clipped to the robot's limits, for the next ``HOLD`` seconds of
        wall-clock time (so that a person sees it held at any speed)."""
        lim = self.sim.limits
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f"an imposed action must be finite, got ({v}, {omega})")
        a = np.array(
            [min(max(v, lim.v_min), lim.v_max), min(max(omega, -lim.omega_max), lim.omega_max)]
        )
        self.imposed = (a, self.clock() + HOLD)
        return float(a[0]), float(a[1])

    def impose_point(self, px: float, py: float) -> tuple[float, float]:
        """Imposes the arc through a point (px, py) of the robot frame (eq. 5.14)."""
        lim = self.sim.limits
        return self.impose(*arc_command(px, py, v_max=lim.v_max, omega_max=lim.omega_max))

    def release(self) -> None:
        self.imposed = None

    def reward(self, r: float) -> None:
        """A reward for what the robot is doing (good > 0, bad < 0), for the value system."""
        if self.last is None or self.brain.samples == 0:
            raise ValueError("nothing has been learned yet: a reward has no context to reach")
        self.brain.reward(r)
        c = self.last
        self.recorder.reward(self.sim.time, r, c.scan, c.velocity, c.heading, self.last_seen_at)
        self.rewards["good" if r > 0 else "bad"] += 1

    def set_teacher(self, on: bool) -> None:
        self.teacher_on = bool(on)
        self.episode.teacher = self.oracle if self.teacher_on else None

    def reset(self) -> None:
        """The robot back at the world's start (the brain keeps what it learned)."""
        self.sim.reset()
        self.imposed = None
        self._collisions_before += self.episode.collisions
        self._start_episode()

    def save(self, path: str | os.PathLike[str] | None = None) -> Path:
        """Saves the brain atomically and flushes the recording."""
        target = Path(path) if path is not None else self.save_to
        if self.brain.samples:
            self.brain.save(target)
        self.recorder.flush()
        self.saved_samples = self.brain.samples
        return target

    def brain_file(self, name: object) -> Path:
        """The file a page means by ``name``: a file name inside the session folder, no path.

        A page must not reach files elsewhere, so separators, ``..``, absolute paths and
        symbolic links that lead out of the folder are refused.
        """
        bad = not isinstance(name, str) or name in ("", ".", "..")
        if bad or any(c in name for c in "/\\\0"):
            raise ValueError(
                f"a brain is named by a file name in the session folder, not a path: {name!r}"
            )
        target = self.folder / name
        if target.resolve().parent != self.folder.resolve():
            raise ValueError(f"{name!r} leads out of the session folder {self.folder}")
        return target

    def load(self, path: str | os.PathLike[str]) -> None:
        """Replaces the brain by a saved one; a bad file leaves the current brain in place."""
        brain = Brain.load(path)
        self.brain = brain
        self.episode.brain = brain

    def close(self) -> None:
        """Saves the brain and closes the recording."""
        self.save()
        self.recorder.close()

    # -- the mental cycle ----------------------------------------------------------------------

    def cycle(self) -> Cycle:
        t0 = time.perf_counter()
        imposed = None
        if self.imposed is not None:
            action, until = self.imposed
            if self.clock() < until:
                imposed = action
            else:
                self.imposed = None
        seen_at = self.episode.result.pose.copy()  # where the scan of the context was taken
        c = self.episode.cycle(imposed)
        if c.source in ("person", "teacher"):
            self.recorder.sample(
                self.sim.time, c.scan, c.velocity, c.heading, c.action, c.source, seen_at
            )
        self.last, self.last_seen_at = c, seen_at
        self._sources.append(c.source)
        if not self.history or self.sim.time >= self.history[-1]["t"] + HISTORY_EVERY - 1e-9:
            self.history.append(self._point())
        ms = 1e3 * (time.perf_counter() - t0)
        self.cycle_ms = ms if self.cycle_ms == 0 else 0.9 * self.cycle_ms + 0.1 * ms
        return c

    # -- what the page shows -------------------------------------------------------------------

    def _point(self) -> dict:
        """One point of the learning history: what a teacher watches to see the robot learn."""
        corrected = sum(s in ("person", "teacher") for s in self._sources)
        stats = self.brain.tree.tree_stats() if self.brain.samples else {}
        return {
            "t": round(self.sim.time, 1),
            "samples": self.brain.samples,
            "prototypes": stats.get("prototypes", 0),
            "corrected": round(corrected / max(len(self._sources), 1), 3),
            "collisions": self.episode.collisions + self._collisions_before,
        }

    def scene(self) -> dict:
        """What a page needs once: the world's geometry, the laser's bearings, the trail so far."""
        w = self.world
        trail = np.array(self.episode.poses[-5000:])[::5, :2]
        return {
            "world": w.name,
            "size": list(w.size),
            "walls": [np.asarray(p).tolist() for p in w.walls],
            "obstacles": [np.asarray(o.polygon).tolist() for o in w.obstacles],
            "loop": self._loop,
            "bearings": self.sim.laser.bearings.tolist(),
            "max_range": self.sim.laser.max_range,
            "footprint": [self.sim.footprint.length, self.sim.footprint.width],
            "limits": {"v_max": self.sim.limits.v_max, "omega_max": self.sim.limits.omega_max},
            "recording": str(self.recording),
            "brain_file": str(self.save_to),
            "brain_name": self.save_to.name,
            "resumed": self.resumed,
            "trail": trail.round(2).tolist(),
            "history": list(self.history),
        }

    def snapshot(self) -> dict:
        """The live state: pose, scan, command, primed range image, attention, figures."""
        c, ep = self.last, self.episode
        r = ep.result
        primed = None
        if c is not None and c.primed:
            primed = np.round(self.brain.ranges_of(c.primed[0].x), 3).tolist()
        stats = self.brain.tree.tree_stats() if self.brain.samples else {}
        return {
            "t": round(self.sim.time, 2),
            "pose": [round(float(v), 3) for v in r.pose],
            "scan": np.round(r.scan, 3).tolist(),
            "people": self.sim.circles()[:, :2].round(3).tolist(),
            "command": None if c is None else [round(float(a), 4) for a in c.action],
            "source": None if c is None else c.source,
            "imposed": None if self.imposed is None else self.imposed[0].round(4).tolist(),
            "attention": None if c is None or c.attention is None else c.attention.tolist(),
            "primed": primed,
            "value": None if c is None or not c.primed else self.brain.values.value(c.primed[0].id),
            "samples": self.brain.samples,
            "prototypes": stats.get("prototypes", 0),
            "nodes": stats.get("nodes", 0),
            "depth": stats.get("depth", 0),
            "cycle_ms": round(self.cycle_ms, 3),
            "collisions": ep.collisions,
            "imposed_here": ep.imposed,
            "rewards": dict(self.rewards),
            "teacher": self.teacher_on,
            "paused": self.paused,
            "laps": None if self.route is None else round(self.route.laps, 3),
            "unsaved": self.brain.samples - self.saved_samples,
            "point": self.history[-1] if self.history else None,
        }


def _free_name(path: Path) -> Path:
    """``path`` if no file is there, else the first free ``stem-2.suffix``, ``stem-3...``."""
    k = 2
    candidate = path
    while candidate.exists():
        candidate = path.with_name(f"{path.stem}-{k}{path.suffix}")
        k += 1
    return candidate
