"""Devices and their buffers (thesis 2.6.2, Fig. 2.21).

Each device has an asynchronous daemon thread running at the device's inherent rate, a
command buffer and a data buffer. A buffer holds only the latest value: a reader may read the
same value twice, or miss one, as in the thesis; but a value is an immutable snapshot replaced
whole under a lock, so no reader ever sees half of one (the thesis left its buffers
unsynchronised, which can tear a value).

A driver is a :class:`Device` subclass that says what it reads and accepts (``fields``,
``command_fields``) and implements :meth:`Device.sample` (and :meth:`Device.act` for an
actuator); it is added to a server by a line of its configuration.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dav.server.protocol import Access, Code, ProtocolError, Writer, now_ns


@dataclass(frozen=True)
class Snapshot:
    """One value of a buffer: the ``update``-th written, at wall time ``stamp`` (ns), with
    the robot's clock at ``time`` (s: simulated time for a simulated robot, as ROS's
    use_sim_time)."""

    update: int
    stamp: int
    time: float
    value: np.ndarray


class Latest:
    """A latest-value buffer: :meth:`write` replaces, :meth:`read` returns the newest
    :class:`Snapshot` (or None before the first write), :meth:`wait` blocks for a newer one."""

    def __init__(self) -> None:
        self._snap: Snapshot | None = None
        self._changed = threading.Condition()

    def write(self, value: np.ndarray, time_s: float) -> Snapshot:
        value = np.array(value)  # a copy of its own that no one else can change
        value.flags.writeable = False
        with self._changed:
            update = 1 if self._snap is None else self._snap.update + 1
            self._snap = Snapshot(update, now_ns(), time_s, value)
            self._changed.notify_all()
        return self._snap

    def read(self) -> Snapshot | None:
        return self._snap

    def wait(self, after: int, timeout: float) -> Snapshot | None:
        """The newest snapshot once its update count exceeds ``after`` (or on timeout)."""
        with self._changed:
            self._changed.wait_for(
                lambda: self._snap is not None and self._snap.update > after, timeout
            )
            return self._snap


class Device:
    """A device: its daemon thread calls :meth:`act` with each new command and
    :meth:`sample` every ``1 / rate`` seconds (or at every tick of a lock-stepped world).
    Subclasses take their options as keyword arguments and pass ``rate`` on.

    ``fields`` and ``command_fields`` name the elements of the data and command arrays;
    ``shape`` and ``command_shape`` give their shapes (a command of another shape, or with
    a non-finite element, is refused).
    """

    driver = "device"
    fields = ""
    command_fields = ""  # empty: read-only
    command_shape: tuple[int, ...] = ()

    def __init__(self, name: str, *, rate: float, **options):
        if not (math.isfinite(rate) and 0 < rate <= 1000):
            raise ValueError(f"device {name!r}: rate must be in (0, 1000] Hz, got {rate}")
        if options:
            raise ValueError(f"device {name!r}: unknown option(s) {', '.join(sorted(options))}")
        self.name, self.rate = name, float(rate)
        self.data, self.command = Latest(), Latest()
        self.on_update: Callable[[Device], None] = lambda device: None
        self.stepped = False  # True: sample only when poked (a lock-stepped world's tick)
        self.overruns = 0
        self.samples = self.acted = 0  # samples taken and commands carried out so far
        self.errors, self.last_error = 0, ""
        self._record: tuple[Snapshot | None, bytes] = (None, b"")
        self._wake = threading.Condition()
        self._stopped = self._poked = False
        self._thread: threading.Thread | None = None

    # -- what a driver implements ---------------------------------------------------------

    def sample(self) -> tuple[np.ndarray, float] | None:
        """(data, robot time) to publish now, or None for nothing new."""
        raise NotImplementedError

    def act(self, command: np.ndarray) -> None:
        """Carries out a command (actuators only)."""
        raise NotImplementedError(f"device {self.name!r} is read-only")

    # -- the rest is the same for every device --------------------------------------------

    @property
    def access(self) -> Access:
        return Access.BOTH if self.command_fields else Access.READ

    def check(self, command: np.ndarray) -> np.ndarray:
        """The command as float64, or a :class:`ProtocolError` naming what is wrong."""
        if not self.command_fields:
            raise ProtocolError(f"device {self.name!r} takes no commands", Code.BAD_COMMAND)
        if command.shape != self.command_shape:
            raise ProtocolError(
                f"device {self.name!r}: a command has shape {self.command_shape} "
                f"({self.command_fields}), got {command.shape}",
                Code.BAD_COMMAND,
            )
        command = command.astype(np.float64)
        if not np.isfinite(command).all():
            raise ProtocolError(f"device {self.name!r}: command is not finite", Code.BAD_COMMAND)
        return command

    def record(self) -> bytes | None:
        """The DATA record of the latest snapshot (name, update, stamp, time, array), encoded
        once and shared by every client; None before the first sample."""
        snap = self.data.read()
        if snap is None:
            return None
        cached = self._record
        if cached[0] is not snap:
            w = Writer().str(self.name).u32(snap.update).u64(snap.stamp).f64(snap.time)
            cached = self._record = (snap, w.array(snap.value).done())
        return cached[1]

    def submit(self, command: np.ndarray, time_s: float) -> None:
        """Puts a checked command in the command buffer and wakes the device's thread."""
        value = self.check(command)
        self.command.write(value, time_s)
        with self._wake:
            self._wake.notify_all()

    def poke(self) -> None:
        """Asks a lock-stepped device for a sample now (its world has ticked)."""
        with self._wake:
            self._poked = True
            self._wake.notify_all()

    def wait_acted(self, timeout: float = 2.0) -> None:
        """Returns once the latest command has been carried out."""
        latest = self.command.read()
        with self._wake:
            self._wake.wait_for(lambda: latest is None or self.acted >= latest.update, timeout)

    def wait_sampled(self, count: int, timeout: float = 2.0) -> None:
        """Returns once ``count`` samples have been taken."""
        with self._wake:
            self._wake.wait_for(lambda: self.samples >= count, timeout)

    def start(self) -> None:
        """Starts the daemon thread, which takes a first sample at once."""
        self._poked = True
        self._thread = threading.Thread(target=self._run, name=f"device-{self.name}", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        with self._wake:
            self._stopped = True
            self._wake.notify_all()
        if self._thread is not None:
            self._thread.join(timeout=2.0)

    def _guarded(self, call, *args):
        """A driver's failure is counted and kept (``errors``, ``last_error``), never the end
        of its thread."""
        try:
            return call(*args)
        except Exception as e:  # any driver fault: reported, not fatal
            self.errors += 1
            self.last_error = f"{type(e).__name__}: {e}"
            return None

    def _count(self, counter: str, value: int) -> None:
        with self._wake:
            setattr(self, counter, value)
            self._wake.notify_all()

    def _pending(self, done: int) -> bool:
        latest = self.command.read()
        return self._stopped or self._poked or (latest is not None and latest.update > done)

    def _run(self) -> None:
        """Acts on each new command at once; samples every period, or when poked if the
        device is lock-stepped. A sample a whole period late counts as an overrun."""
        period, done = 1.0 / self.rate, 0
        due = time.monotonic()
        while True:
            with self._wake:
                wait = None if self.stepped else max(0.0, due - time.monotonic())
                self._wake.wait_for(lambda done=done: self._pending(done), wait)
                poked, self._poked = self._poked, False
                if self._stopped:
                    return
            latest = self.command.read()
            if latest is not None and latest.update > done:
                done = latest.update
                self._guarded(self.act, latest.value)
                self._count("acted", done)
            now = time.monotonic()
            if poked or (not self.stepped and now >= due):
                out = self._guarded(self.sample)
                if out is not None:
                    self.data.write(*out)
                    self.on_update(self)
                self._count("samples", self.samples + 1)
                due += period
                if now - due > period:
                    self.overruns += 1
                    due = now + period
