"""The robot's data as Foxglove's well-known messages (foxglove-sdk), one way for everything
that writes them: the live view and the teaching recordings."""

from __future__ import annotations

import math
from collections.abc import Sequence

from foxglove.messages import FrameTransform, LaserScan, Quaternion, Timestamp, Vector3


def stamp(t: float) -> Timestamp:
    """``t`` seconds as a Foxglove time stamp."""
    ns = int(round(t * 1e9))
    return Timestamp(sec=ns // 10**9, nsec=ns % 10**9)


def laser_scan(t: float, ranges: Sequence[float], angles: tuple[float, float]) -> LaserScan:
    """A scan in base_link, from its first to its last bearing (rad); doubles kept exactly."""
    return LaserScan(
        timestamp=stamp(t),
        frame_id="base_link",
        start_angle=float(angles[0]),
        end_angle=float(angles[1]),
        ranges=[float(r) for r in ranges],
    )


def frame_transform(t: float, pose: Sequence[float]) -> FrameTransform:
    """The robot at (x, y, yaw) in the world: world -> base_link."""
    x, y, yaw = (float(v) for v in pose)
    return FrameTransform(
        timestamp=stamp(t),
        parent_frame_id="world",
        child_frame_id="base_link",
        translation=Vector3(x=x, y=y, z=0.0),
        rotation=Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
    )
