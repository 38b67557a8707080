"""Drivers of the simulated robot's devices, each at its inherent rate (thesis 2.6):
the laser (8 Hz, the SICK PLS), the base (velocity command, odometry), the world's clock,
the ground truth (for evaluation only, as Stage's simulation interface), two cameras and two
microphones (synthetic frames of the simulated scene). The joint groups behind the ACUs are
in :mod:`dav.server.can.joints`.
"""

from __future__ import annotations

import math
import time

import numpy as np

from dav.server.devices import Device
from dav.server.hardware import SimulatedRobot
from dav.server.protocol import Code, ProtocolError


class WorldDevice(Device):
    """A device of a :class:`~dav.server.hardware.SimulatedRobot`: lock-stepped with it when
    the world is, registered as a sensor, and as an actuator (whose latest command a
    lock-stepped tick waits for) if it takes commands that drive the world."""

    drives_world = True  # its commands act on the world's next tick

    def __init__(self, name: str, *, robot: SimulatedRobot, rate: float, **options):
        super().__init__(name, rate=rate, **options)
        self.robot = robot
        self.stepped = robot.lockstep
        robot.sensors.append(self)
        if self.command_fields and self.drives_world:
            robot.actuators.append(self)


class Laser(WorldDevice):
    """The scan: ranges (m) from -90 to +90 degrees, published as the world measures it (its
    laser's rate); the record's time is the scan's. ``rate`` is nominal."""

    driver = "laser"

    def __init__(self, name: str, *, robot: SimulatedRobot, rate: float | None = None, **o):
        super().__init__(name, robot=robot, rate=rate or robot.spec.laser.rate_hz, **o)
        laser = robot.spec.laser
        self.fields = f"ranges[{laser.n_beams}] m, bearings {math.degrees(laser.bearings[0]):g}"
        self.fields += f" to {math.degrees(laser.bearings[-1]):g} deg"
        self.stepped = True  # sampled when the world measures a scan (or ticks, lock-stepped)
        robot.scanners.append(self)

    def sample(self):
        return self.robot.last.scan, self.robot.scan_time


class Base(WorldDevice):
    """The omnidirectional base: commanded by body velocity (v, omega), which the base limits
    as the simulator does in-process; reports odometry. Without a command for ``hold``
    seconds a real-time base stops (a vanished writer must not leave the robot running)."""

    driver = "base"
    fields = (
        "odometry x y yaw (m, rad), velocity vx vy omega from the encoders (eq. 5.16), "
        "wheel joint rates [8] (rad/s), steering angles [4] (rad)"
    )
    command_fields = "v (m/s), omega (rad/s)"
    command_shape = (2,)

    def __init__(
        self, name: str, *, robot: SimulatedRobot, rate: float = 20.0, hold: float = 0.5, **o
    ):
        super().__init__(name, robot=robot, rate=rate, **o)
        self.hold = hold

    def act(self, command: np.ndarray) -> None:
        self.robot.command(command)

    def sample(self):
        last = self.robot.last
        latest = self.command.read()
        stale = latest is not None and time.time_ns() - latest.stamp > self.hold * 1e9
        if stale and not self.stepped and latest.value.any():
            self.robot.command(np.zeros(2))
        values = np.concatenate([last.odometry, last.velocity, last.q_dot, last.phi])
        return values, last.time


class Clock(Device):
    """The world's clock: reports (time, ticks). Lock-stepped, a command (dt, tick) advances
    the world by dt seconds if it is at ``tick`` (so that a repeated command is harmless), and
    the data reports the new tick once every device has sampled the new state."""

    driver = "clock"
    fields = "time (s, simulated), ticks"

    def __init__(self, name: str, *, robot: SimulatedRobot, rate: float = 10.0, **options):
        super().__init__(name, rate=rate, **options)
        self.robot = robot
        if robot.lockstep:
            self.command_fields = "dt (s), tick: advance the world by dt from that tick"
            self.command_shape = (2,)

    def check(self, command: np.ndarray) -> np.ndarray:
        command = super().check(command)
        if not 0 < command[0] <= 10:
            problem = f"clock: dt must be in (0, 10] s, got {command[0]}"
            raise ProtocolError(problem, Code.BAD_COMMAND)
        return command

    def act(self, command: np.ndarray) -> None:
        if int(command[1]) != self.robot.ticks:
            return  # a repeat of a step already taken
        self.robot.advance(float(command[0]))
        self.data.write(*self.sample())
        self.on_update(self)

    def sample(self):
        return np.array([self.robot.time, self.robot.ticks]), self.robot.time


class Truth(WorldDevice):
    """What only a simulator knows, for evaluation: the true pose, whether the last step
    ended in contact, the steps in contact so far, the clearance (m), and the walking people
    as (x, y, radius) triples. A command puts the
    robot at a pose, as Stage's simulation interface does (the clock restarts at 0, as the
    simulator's reset does)."""

    driver = "truth"
    fields = (
        "pose x y yaw (m, rad), collision (0/1), collisions, clearance (m), "
        "then per person x y radius (m)"
    )
    command_fields = "x y yaw (m, rad): put the robot there"
    command_shape = (3,)
    drives_world = False  # a move resets the world; no tick waits for it

    def __init__(self, name: str, *, robot: SimulatedRobot, rate: float = 10.0, **options):
        super().__init__(name, robot=robot, rate=rate, **options)

    def check(self, command: np.ndarray) -> np.ndarray:
        command = super().check(command)
        if self.robot.sim.blocked(command):
            raise ProtocolError(
                f"device {self.name!r}: the footprint at {command.round(3).tolist()} touches "
                "a wall, an obstacle or a person",
                Code.BAD_COMMAND,
            )
        return command

    def act(self, command: np.ndarray) -> None:
        self.robot.reset(command)

    def sample(self):
        last, robot = self.robot.last, self.robot
        values = [*last.pose, float(last.collision), robot.collisions, robot.clearance()]
        return np.concatenate([values, robot.people().ravel()]), last.time


class Camera(WorldDevice):
    """A synthetic colour image (rows x cols x 3, u1) of the scene ahead, rendered from the
    laser's distances as a ray caster would (walls nearer are taller and brighter); the two
    eyes differ by a column shift of their baseline. Enough to exercise the data path of
    thesis 2.6's frame grabbers, not a model of their optics."""

    driver = "camera"

    def __init__(
        self,
        name: str,
        *,
        robot: SimulatedRobot,
        rate: float = 15.0,
        size: tuple[int, int] = (48, 64),
        fov: float = 60.0,
        shift: int = 0,
        **options,
    ):
        super().__init__(name, robot=robot, rate=rate, **options)
        self.rows, self.cols = int(size[0]), int(size[1])
        if not (8 <= self.rows <= 240 and 8 <= self.cols <= 320):
            raise ValueError(f"camera {name!r}: size must be within 8..240 x 8..320, got {size}")
        self.fields = f"image[{self.rows}][{self.cols}][3] RGB"
        bearings = robot.spec.laser.bearings
        half = math.radians(fov) / 2
        columns = np.linspace(half, -half, self.cols)  # left to right
        self.beams = np.clip(np.searchsorted(bearings, columns) + shift, 0, len(bearings) - 1)

    def sample(self):
        depth = self.robot.last.scan[self.beams]
        height = np.clip(self.rows * 0.6 / np.maximum(depth, 0.1), 0, self.rows / 2)
        row = np.abs(np.arange(self.rows) - self.rows / 2 + 0.5)[:, None]
        wall = row < height[None, :]
        shade = np.clip(255 / (1 + 0.3 * depth), 40, 255)[None, :]
        image = np.empty((self.rows, self.cols, 3), dtype=np.uint8)
        image[:] = np.where(np.arange(self.rows)[:, None] < self.rows / 2, 180, 90)[..., None]
        for c, k in enumerate((1.0, 0.9, 0.7)):
            image[..., c] = np.where(wall, shade * k, image[..., c])
        return image, self.robot.time


class Microphone(WorldDevice):
    """Synthetic audio frames (channels x samples, i2 at ``sample_rate``): the wheels' motor
    hum, louder with their speed, over a seeded noise floor."""

    driver = "microphone"

    def __init__(
        self,
        name: str,
        *,
        robot: SimulatedRobot,
        rate: float = 20.0,
        sample_rate: int = 16000,
        channels: int = 2,
        seed: int = 0,
        **options,
    ):
        super().__init__(name, robot=robot, rate=rate, **options)
        self.n = int(round(sample_rate / rate))
        if not (1 <= channels <= 8 and 16 <= self.n <= 8000):
            raise ValueError(f"microphone {name!r}: {channels} channels of {self.n} samples")
        self.sample_rate, self.channels = sample_rate, channels
        self.fields = f"audio[{channels}][{self.n}] i16 at {sample_rate} Hz"
        self.rng = np.random.default_rng(seed)
        self._phase = 0.0

    def sample(self):
        speed = float(np.abs(self.robot.last.q_dot).mean())
        t = self._phase + np.arange(self.n) / self.sample_rate
        self._phase = t[-1] + 1 / self.sample_rate
        hum = min(8000.0, 800.0 * speed) * np.sin(2 * np.pi * 120.0 * t)
        noise = self.rng.normal(0.0, 200.0, size=(self.channels, self.n))
        return np.clip(hum + noise, -32768, 32767).astype(np.int16), self.robot.time
