"""Driving on arcs: the GUI's arc command (eq. 5.14) and the clearance of an arc in a scan.

A command (v, omega) drives the robot on an arc of radius v / omega. The trainer's pointer at
(p_x, p_y) in the robot frame (x forward, y left) lies on the arc tangent to the robot's heading
with radius r = (p_x^2 + p_y^2) / (2 p_y); the thesis imposes v = K d (d the pointer's distance)
and omega = v / r.
"""

from __future__ import annotations

import math

import numpy as np

from dav.world.robot import RobotSpec


def arc_command(
    px: float, py: float, gain: float = 0.5, v_max: float = 1.0, omega_max: float = math.pi / 2
) -> tuple[float, float]:
    """(v, omega) of eq. 5.14 for a pointer at (px, py): v = K d, omega = v / r with
    r = d^2 / (2 py), i.e. omega = 2 v py / d^2; clipped to the speed limits, the turn keeping
    the arc's curvature when v is clipped. A pointer behind the robot turns it in place."""
    d2 = px * px + py * py
    if not (math.isfinite(px) and math.isfinite(py)) or d2 == 0:
        return 0.0, 0.0
    d = math.sqrt(d2)
    if px < 0:  # behind: turn towards it on the spot
        return 0.0, math.copysign(omega_max, py if py != 0 else 1.0)
    v = min(gain * d, v_max)
    curvature = 2.0 * py / d2
    omega = v * curvature
    if abs(omega) > omega_max:
        omega = math.copysign(omega_max, omega)
        v = min(v, omega_max / abs(curvature))
    return v, omega


def scan_points(ranges: np.ndarray, bearings: np.ndarray, max_range: float) -> np.ndarray:
    """Laser hits as (n, 2) points in the robot frame."""
    hit = ranges < max_range
    return np.column_stack(
        [ranges[hit] * np.cos(bearings[hit]), ranges[hit] * np.sin(bearings[hit])]
    )


def arc_clearance(
    points: np.ndarray,
    v,
    omega,
    half_length: float,
    half_width: float,
    horizon: float,
    dt: float = 0.1,
    start=(0.0, 0.0),
    limits=(math.inf, math.inf),
) -> tuple[np.ndarray, np.ndarray]:
    """For each command (v, omega) (arrays of one shape, or scalars): the free time of driving
    it for ``horizon`` seconds (until the rectangular footprint would touch a scan point;
    ``horizon`` if never) and the least distance from the footprint to the points before then.

    The robot starts at the velocity ``start`` = (v0, omega0) and approaches the command under
    the acceleration ``limits`` = (m/s^2, rad/s^2), as the simulated base does; with infinite
    limits the path is the command's arc.
    """
    v, omega = np.broadcast_arrays(
        np.asarray(v, dtype=np.float64), np.asarray(omega, dtype=np.float64)
    )
    shape = v.shape
    v, omega = v.ravel(), omega.ravel()
    if len(points) == 0:
        return np.full(shape, float(horizon)), np.full(shape, np.inf)
    n = int(round(horizon / dt))
    t = np.arange(1, n + 1) * dt  # (T,)
    v0, w0 = start
    vt = v0 + np.clip(v[:, None] - v0, -limits[0] * t, limits[0] * t)  # (C, T)
    wt = w0 + np.clip(omega[:, None] - w0, -limits[1] * t, limits[1] * t)
    yaw = np.cumsum(wt * dt, axis=1)
    heading = yaw - 0.5 * wt * dt  # midpoint heading of each interval
    x = np.cumsum(vt * np.cos(heading) * dt, axis=1)
    y = np.cumsum(vt * np.sin(heading) * dt, axis=1)
    zeros = np.zeros((len(v), 1))
    x, y, yaw = (np.hstack([zeros, a]) for a in (x, y, yaw))
    times = np.concatenate([[0.0], t])
    c, s_ = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
    dx = points[None, None, :, 0] - x[..., None]
    dy = points[None, None, :, 1] - y[..., None]
    lx, ly = c * dx + s_ * dy, -s_ * dx + c * dy
    gap = np.hypot(
        np.maximum(np.abs(lx) - half_length, 0.0), np.maximum(np.abs(ly) - half_width, 0.0)
    ).min(axis=2)  # (C, T + 1)
    touching = gap <= 0.0
    first = np.where(touching.any(axis=1), touching.argmax(axis=1), len(times))
    free_time = np.where(
        first < len(times), times[np.minimum(first, len(times) - 1)], float(horizon)
    )
    before = np.arange(len(times))[None, :] < first[:, None]
    least = np.where(before, gap, np.inf).min(axis=1)
    return free_time.reshape(shape), least.reshape(shape)


def robot_arc_clearance(points, v, omega, robot: RobotSpec, horizon: float, start=(0.0, 0.0)):
    """:func:`arc_clearance` for a robot's footprint and acceleration limits, stepped every
    0.2 s (what the scripted teacher and the dynamic window check)."""
    foot, lim = robot.footprint, robot.limits
    return arc_clearance(
        points,
        v,
        omega,
        foot.half_length,
        foot.half_width,
        horizon,
        dt=0.2,
        start=start,
        limits=(lim.accel, lim.alpha),
    )
