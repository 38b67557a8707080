"""A live view of the robot in Foxglove, over Foxglove's WebSocket protocol (foxglove-sdk),
in Foxglove's well-known schemas, so that Foxglove's 3D panel shows it without a custom
panel: ``/scan`` (foxglove.LaserScan in base_link), ``/tf`` (foxglove.FrameTransform,
world -> base_link), ``/path`` (foxglove.SceneUpdate: the planned path as a line strip),
``/world`` (foxglove.SceneUpdate: the walls and obstacles as line segments) and ``/joints``
(foxglove.JointStates).

The WebSocket server (foxglove-sdk's) has no authentication and checks no Origin, so it binds
loopback only (reach it from another machine through an SSH tunnel) and advertises no client
capabilities: a viewer, or a web page in a local browser, can read it but send nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import foxglove
import numpy as np
from foxglove.channels import (
    FrameTransformChannel,
    JointStatesChannel,
    LaserScanChannel,
    SceneUpdateChannel,
)
from foxglove.messages import (
    Color,
    JointState,
    JointStates,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    SceneEntity,
    SceneUpdate,
)

from dav.net import is_loopback
from dav.server.schemas import frame_transform, laser_scan, stamp


def _lines(kind, points: np.ndarray, color: Color, width: float) -> LinePrimitive:
    return LinePrimitive(
        type=kind,
        thickness=width,
        scale_invariant=True,
        points=[Point3(x=float(x), y=float(y), z=0.0) for x, y in points],
        color=color,
    )


class LiveView:
    """Publishes what it is given (see the module docstring); ``t`` is the robot's clock (s).
    ``port`` 0 picks a free one (see :attr:`port`)."""

    def __init__(self, *, host: str = "127.0.0.1", port: int = 8765, name: str = "dav"):
        if not is_loopback(host):
            raise ValueError(f"the live view has no authentication: it serves loopback, not {host}")
        self.context = foxglove.Context()
        self.server = foxglove.start_server(name=name, host=host, port=port, context=self.context)
        self.port = self.server.port
        ctx = {"context": self.context}
        self._scan = LaserScanChannel("/scan", **ctx)
        self._tf = FrameTransformChannel("/tf", **ctx)
        self._path = SceneUpdateChannel("/path", **ctx)
        self._world = SceneUpdateChannel("/world", **ctx)
        self._joints = JointStatesChannel("/joints", **ctx)

    def scan(self, t: float, ranges: Sequence[float], angles: tuple[float, float]) -> None:
        self._scan.log(laser_scan(t, ranges, angles))

    def pose(self, t: float, pose: Sequence[float]) -> None:
        """The robot at (x, y, yaw) in the world frame."""
        self._tf.log(frame_transform(t, pose))

    def path(self, t: float, points: np.ndarray) -> None:
        """The planned path, (n, 2) points in the world frame."""
        strip = _lines(LinePrimitiveLineType.LineStrip, np.asarray(points).reshape(-1, 2),
                       Color(r=0.1, g=0.6, b=1.0, a=1.0), 3.0)  # fmt: skip
        entity = SceneEntity(timestamp=stamp(t), frame_id="world", id="path", lines=[strip])
        self._path.log(SceneUpdate(entities=[entity]))

    def world(self, segments: np.ndarray) -> None:
        """The walls and obstacles, (n, 4) segments (x0, y0, x1, y1) in the world frame."""
        points = np.asarray(segments, dtype=np.float64).reshape(-1, 2)
        walls = _lines(LinePrimitiveLineType.LineList, points, Color(r=0.8, g=0.8, b=0.8, a=1.0),
                       2.0)  # fmt: skip
        entity = SceneEntity(timestamp=stamp(0.0), frame_id="world", id="world", lines=[walls])
        self._world.log(SceneUpdate(entities=[entity]))

    def joints(self, t: float, names: Sequence[str], state: np.ndarray) -> None:
        """Joint ``names`` with ``state`` rows position (rad), velocity (rad/s) and effort."""
        q, qd, effort = np.asarray(state, dtype=np.float64)
        joints = [JointState(name=n, position=float(a), velocity=float(b), effort=float(c))
                  for n, a, b, c in zip(names, q, qd, effort, strict=True)]  # fmt: skip
        self._joints.log(JointStates(timestamp=stamp(t), joints=joints))

    def close(self) -> None:
        self.server.stop()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def relay(client, live: LiveView, world=None, *, seconds: float | None = None) -> int:
    """Shows a device server's robot: the laser, the pose (the ground truth where there is
    one, else the odometry) and every joint group, as they arrive through ``client`` (a
    :class:`~dav.server.Client` in NEW mode); ``world`` (its walls) every 2 s, for viewers
    that join late. Runs for ``seconds`` (None: until interrupted); returns the messages
    relayed."""
    import time

    devices = {d.name: d for d in client.list_devices()}
    laser_angles = (-math.pi / 2, math.pi / 2)
    joints = {n: d.fields.partition(" of ")[2].split(",") for n, d in devices.items()
              if d.driver == "joints"}  # fmt: skip
    pose_from = "truth" if "truth" in devices else "base"
    for name in ["laser", pose_from, *joints]:
        if name in devices:
            client.open(name)
    sent: dict[str, int] = {}
    relayed, shown_world = 0, -math.inf
    end = math.inf if seconds is None else time.monotonic() + seconds
    while time.monotonic() < end:
        if world is not None and time.monotonic() - shown_world > 2.0:
            live.world(world.segments())
            shown_world = time.monotonic()
        for name, rec in list(client.latest.items()):
            if rec.update <= sent.get(name, 0):
                continue
            sent[name] = rec.update
            relayed += 1
            if name == "laser":
                live.scan(rec.time, rec.value, laser_angles)
            elif name == pose_from:
                live.pose(rec.time, rec.value[:3])
            elif name in joints:
                live.joints(rec.time, joints[name], rec.value)
        time.sleep(0.01)
    return relayed
