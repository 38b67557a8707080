"""The hardware behind the device server's drivers, simulated: the world simulator of
:mod:`dav.world.sim` with a robot in it.

In real time a thread of its own steps the world every ``step`` seconds under the latest
velocity command, as the physical world would run. Lock-stepped, the world stands still until
a client advances its clock, and every device samples once after each tick before the clock
reports it, so that a client driving the world through the server sees exactly what it would
see driving the simulator in-process.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from dav.server.lifecycle import Worker
from dav.world.model import World
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator, StepResult


class SimulatedRobot(Worker):
    """A simulated robot for the devices to read and command (see the module docstring)."""

    thread_name = "world"

    def __init__(
        self,
        world: World,
        *,
        seed: int = 0,
        lockstep: bool = False,
        step: float = 0.02,
        dynamics: bool = False,
        robot: RobotSpec | None = None,
    ):
        super().__init__()
        if not step > 0:
            raise ValueError(f"the world's step must be a positive number of seconds, got {step}")
        self.world, self.lockstep, self.step = world, lockstep, step
        self.sim = Simulator(world, robot=robot, seed=seed, dynamics=dynamics)
        self.spec = self.sim.robot
        self.last: StepResult = self.sim.last
        self.scan_time = 0.0  # when the current scan was measured (s, simulated)
        self.ticks = 0
        self.collisions = 0  # steps that ended in contact
        self._command = np.zeros(2)
        self._lock = threading.Lock()
        self.actuators: list = []  # devices whose commands a lock-stepped tick waits for
        self.sensors: list = []  # devices sampled after each lock-stepped tick
        self.scanners: list = []  # devices poked at each new scan of a real-time world

    @property
    def time(self) -> float:
        return self.last.time

    def command(self, velocity: np.ndarray) -> None:
        """The body velocity (v, omega) to drive at until the next command."""
        with self._lock:
            self._command = np.array(velocity, dtype=np.float64)

    def advance(self, dt: float) -> None:
        """Steps the world by ``dt`` seconds; lock-stepped, first lets every actuator act on
        its latest command, then has every sensor sample the new state."""
        for device in self.actuators:
            device.wait_acted()
        with self._lock:
            last = self.sim.step(self._command, dt)
            if last.new_scan:
                self.scan_time = last.time
            self.collisions += last.collision
            self.ticks += 1
            self.last = last
        if not self.lockstep:
            if last.new_scan:
                for d in self.scanners:
                    d.poke()
        else:
            counts = [d.samples for d in self.sensors]
            for d in self.sensors:
                d.poke()
            for d, n in zip(self.sensors, counts, strict=True):
                d.wait_sampled(n + 1)

    def reset(self, pose) -> None:
        """Puts the robot at ``pose`` (as the simulator's reset; raises WorldError where the
        footprint would touch something)."""
        with self._lock:
            self.last = self.sim.reset(pose)
            self.scan_time = self.last.time
            self._command = np.zeros(2)
        for d in {*self.sensors, *self.scanners}:  # a new state to sample (not waited for)
            d.poke()

    def people(self) -> np.ndarray:
        """The walking people as (x, y, radius) rows."""
        with self._lock:
            return self.sim.circles()

    def clearance(self) -> float:
        with self._lock:
            return self.sim.clearance()

    def start(self) -> SimulatedRobot:
        """Starts the world's own thread, in real time (lock-stepped, clients step it)."""
        return self if self.lockstep else super().start()

    def run(self) -> None:
        due = time.monotonic()
        while True:
            due += self.step
            if self.stopping.wait(max(0.0, due - time.monotonic())):
                return
            self.advance(self.step)
