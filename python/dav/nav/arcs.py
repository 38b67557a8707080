"""Driving on arcs: the GUI's arc command (eq. 5.14) and the clearance of an arc in a scan.

A command (v, omega) drives the robot on an arc of radius v / omega. The trainer's pointer at
(p_x, p_y) in the robot frame (x forward, y left) lies on the arc tangent to the robot's heading
with radius r = (p_x^2 + p_y^2) / (2 p_y); the thesis imposes v = K d (d the pointer's distance)
and omega = v / r.
"""

from __future__ import annotations

import math

import numpy as np

from dav import _core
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


def arc_fan(v_max: float, omega_max: float, speed_step: float = 0.25, turns: int = 13):
    """(v, omega) of every command a careful driver considers: the speeds from 0 to ``v_max``
    in steps of at most ``speed_step`` (a faster body gets more of them, not coarser ones),
    each with ``turns`` turn rates over [-omega_max, omega_max]."""
    v = np.linspace(0.0, v_max, max(2, math.ceil(v_max / speed_step - 1e-9) + 1))
    w = np.linspace(-omega_max, omega_max, turns)
    return tuple(a.ravel() for a in np.meshgrid(v, w))


def scan_points(ranges: np.ndarray, bearings: np.ndarray, max_range: float) -> np.ndarray:
    """Laser hits as (n, 2) points in the robot frame."""
    hit = ranges < max_range
    r, b = ranges[hit], bearings[hit]
    points = np.empty((len(r), 2))
    np.multiply(r, np.cos(b), out=points[:, 0])
    np.multiply(r, np.sin(b), out=points[:, 1])
    return points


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
    cap: float = math.inf,
    floor=None,
) -> tuple[np.ndarray, np.ndarray]:
    """For each command (v, omega) (arrays of one shape, or scalars): the free time of driving
    it for ``horizon`` seconds (until the rectangular footprint would touch a scan point;
    ``horizon`` if never) and the least distance from the footprint to the points before then
    (at most ``cap``: farther points are not looked at).

    The robot starts at the velocity ``start`` = (v0, omega0) and approaches the command under
    the acceleration ``limits`` = (m/s^2, rad/s^2), as the simulated base does; with infinite
    limits the path is the command's arc. With a ``floor`` (one a command, or a scalar for
    all), a command whose least distance falls below it is given up there: its free time is
    then when it fell below, its distance the one below the floor (the same answer, sooner, to
    a driver that discards such commands). Computed in the Rust core (``dav_core::arcs``).
    """
    v, omega = np.asarray(v, dtype=np.float64), np.asarray(omega, dtype=np.float64)
    if v.shape != omega.shape:  # (broadcasting costs a teacher's cycle 5 us)
        v, omega = np.broadcast_arrays(v, omega)
    if floor is not None:
        floor = np.asarray(floor, dtype=np.float64)
        floor = np.full(v.size, float(floor)) if floor.ndim == 0 else floor.ravel()
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    free, least = _core.arc_clearance(
        pts,
        np.ascontiguousarray(v.ravel()),
        np.ascontiguousarray(omega.ravel()),
        float(half_length),
        float(half_width),
        float(horizon),
        float(dt),
        (float(start[0]), float(start[1])),
        (float(limits[0]), float(limits[1])),
        float(cap),
        floor,
    )
    return free.reshape(v.shape), least.reshape(v.shape)


def robot_arc_clearance(
    points,
    v,
    omega,
    robot: RobotSpec,
    horizon: float,
    start=(0.0, 0.0),
    cap: float = math.inf,
    floor=None,
):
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
        cap=cap,
        floor=floor,
    )


def least_to_keep(points, robot: RobotSpec, margin: float, cap: float) -> float:
    """The least clearance an arc must keep to count as safe: ``margin``, or where the robot
    stands nearer than that to a point already, the clearance it has now (less 1 mm), so that
    an arc that brings it no nearer is safe and it can leave a person who stopped beside it.
    ``cap`` is the clearance beyond which the check stops looking (see :func:`arc_clearance`)."""
    # standing still from rest: every pose of the check is the start, so one step will do
    _, here = robot_arc_clearance(points, 0.0, 0.0, robot, 0.2, (0.0, 0.0), cap)
    return min(margin, float(here) - 1e-3) if here < cap else margin


def clutter_speed(
    ranges: np.ndarray, robot: RobotSpec, slow_clearance: float, slowest: float
) -> float:
    """The top speed a careful driver allows in clutter (thesis 5.6: the trainers slowed down in
    tight places): v_max * clip(nearest / slow_clearance, slowest, 1), nearest the least range
    less the body's half width."""
    nearest = float(ranges.min()) - robot.footprint.half_width
    return robot.limits.v_max * min(max(nearest / slow_clearance, slowest), 1.0)
