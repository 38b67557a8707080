"""The world simulator's interface over a device server, so that whatever drives a
:class:`~dav.world.sim.Simulator` in-process (the navigator's episodes, the teaching session)
drives "the robot" through exactly the interface a real Dav offers: the base's velocity
command, the laser, the odometry, and (a simulator's only) the clock and the ground truth.

Against a lock-stepped server each :meth:`RemoteSimulator.step` advances the world by ``dt``
and sees what the in-process simulator would, bit for bit; against a real-time one it waits
out ``dt`` of wall time and reads what has arrived.
"""

from __future__ import annotations

import time

import numpy as np

from dav.server.client import Client
from dav.server.protocol import Mode
from dav.world.model import World
from dav.world.robot import RobotSpec
from dav.world.sim import StepResult


class RemoteSimulator:
    """See the module docstring; ``client`` must be in PULL mode."""

    def __init__(self, client: Client, world: World, robot: RobotSpec | None = None):
        if client.mode != Mode.PULL:
            raise ValueError("a RemoteSimulator reads on demand: give it a client in PULL mode")
        self.client, self.world = client, world
        self.robot = robot or RobotSpec.dav()
        self.laser, self.base = self.robot.laser, self.robot.base
        self.footprint, self.limits = self.robot.footprint, self.robot.limits
        served = client.server_name.partition(": ")[2]
        if served and served != world.name:
            raise ValueError(f"the server simulates {served!r}, not {world.name!r}")
        devices = {d.name: d for d in client.list_devices()}
        missing = {"laser", "base", "clock", "truth"} - set(devices)
        if missing:
            raise ValueError(f"the server lacks the device(s) {', '.join(sorted(missing))}")
        self.lockstep = bool(devices["clock"].command_fields)
        client.open("laser")
        client.open("truth", "rw")
        client.open("base", "rw")
        client.open("clock", "rw" if self.lockstep else "r")
        self._scan_time = -1.0
        self._wall = time.monotonic()
        self.last = self._read()

    def reset(self, pose=None) -> StepResult:
        """Puts the robot at ``pose`` (default: the world's start) through the ground truth."""
        pose = self.world.start if pose is None else pose
        seen = self.client.read(fresh=True)
        before = {name: seen[name].update for name in ("truth", "laser")}
        self.client.command("base", [0.0, 0.0])
        self.client.command("truth", np.asarray(pose, dtype=np.float64))
        deadline = time.monotonic() + 5.0
        while any(self.client.read(fresh=True)[n].update <= k for n, k in before.items()):
            if time.monotonic() > deadline:
                raise TimeoutError("the server did not move the robot in 5 s")
        self._wall = time.monotonic()
        self.last = self._read()
        return self.last

    def step(self, command, dt: float = 0.1) -> StepResult:
        v, omega = (float(c) for c in command)
        self.client.command("base", [v, omega])
        if self.lockstep:
            ticks = int(self.client.read("clock").value[1])
            self.client.command("clock", [dt, ticks])
            deadline = time.monotonic() + 5.0
            while int(self.client.read("clock", fresh=True).value[1]) <= ticks:
                if time.monotonic() > deadline:
                    raise TimeoutError("the server's clock did not advance in 5 s")
        else:
            self._wall += dt
            time.sleep(max(0.0, self._wall - time.monotonic()))
        self.last = self._read()
        return self.last

    def _read(self) -> StepResult:
        records = self.client.read(fresh=True)
        laser, base, truth = records["laser"], records["base"].value, records["truth"].value
        new_scan = laser.time != self._scan_time
        self._scan_time = laser.time
        self.pose, self.time = truth[:3].copy(), records["truth"].time
        self._clearance = float(truth[5])
        self._people = truth[6:].reshape(-1, 3).copy()
        return StepResult(
            scan=np.array(laser.value),
            q_dot=base[6:14].copy(),
            phi=base[14:18].copy(),
            velocity=base[3:6].copy(),
            pose=truth[:3].copy(),
            odometry=base[:3].copy(),
            collision=bool(truth[3]),
            time=records["truth"].time,
            new_scan=new_scan,
        )

    def clearance(self) -> float:
        """The clearance the server's ground truth reported with the last step (m)."""
        return self._clearance

    def circles(self) -> np.ndarray:
        """The walking people (x, y, radius) as the ground truth reported them last."""
        return self._people
