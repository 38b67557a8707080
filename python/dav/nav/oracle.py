"""A scripted teacher that stands in for the human trainer (thesis 4.2, 5.4, 5.6).

It looks at the laser scan and the heading to follow, and picks the command a careful person
would give through the GUI arc (eq. 5.14): among arcs that stay clear of the scan for
``horizon`` seconds, the one that turns the robot towards the heading, as fast as the side
clearance allows (the trainers slowed down in tight places, 5.6). Like the thesis's
trainers it intervenes only when the robot's own action is wrong: unsafe, or far from its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dav.geometry import wrap
from dav.nav.arcs import arc_fan, clutter_speed, robot_arc_clearance, scan_points
from dav.world.robot import RobotSpec

CLEARANCE_CAP = 1.0  # m: the oracle's scores stop caring about clearance beyond this


@dataclass
class Oracle:
    """See the module docstring; ``robot`` is the body it drives (footprint and limits)."""

    robot: RobotSpec = field(default_factory=RobotSpec.dav)
    horizon: float = 2.0  # seconds an imposed arc must stay clear
    look_ahead: float = 1.0  # seconds over which the turn should meet the heading
    slow_clearance: float = 0.8  # side clearance (m) below which it slows down
    margin: float = 0.2  # the least clearance (m) an arc must keep to count as safe
    tolerance_v: float = 0.25  # m/s: a robot action this close is let through
    tolerance_omega: float = 0.35  # rad/s
    # Held back only by a heading far off its nose, it turns on the spot towards the heading
    # (False: towards the more open side, as when boxed in; for a brain that is not told the
    # heading, to which a turn chosen by the heading would be noise).
    turn_to_heading: bool = True
    # m/s between the speeds it considers: a faster body gets more of them, not coarser ones
    # (with a 2 m/s body in steps of 0.5 m/s, its slowest arc, 1 m in the horizon, rarely fits
    # in clutter, and it waits where 0.25 m/s would creep through).
    speed_step: float = 0.25
    # The least clearance (m) its slowest arcs (``speed_step``) must keep: a careful driver
    # creeps through a gap it would not drive through. None: ``margin`` at every speed.
    creep_margin: float | None = None

    @property
    def v_max(self) -> float:
        return self.robot.limits.v_max

    @property
    def omega_max(self) -> float:
        return self.robot.limits.omega_max

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed_step) and self.speed_step > 0):
            raise ValueError(f"speed_step must be a positive speed, got {self.speed_step}")
        # The arcs forward it chooses among (a turn on the spot is chosen by another rule,
        # :meth:`_spin`, which checks only the two it may take).
        v, w = arc_fan(self.v_max, self.omega_max, self.speed_step)
        self._v, self._w = v[v > 0], w[v > 0]
        # what the choice among them needs of them, once (replace() redoes it)
        self._ahead = self._w * self.look_ahead  # the turn each makes in the look-ahead
        self._speed = self._v / self.v_max

    def _clearance(self, pts, v, w, velocity, floor=None):
        """Free time and clearance of arcs, the clearance capped at CLEARANCE_CAP (all the
        oracle looks at, so that the core can pass over the points beyond it); an arc whose
        clearance falls below its ``floor`` is given up there (see ``arcs.arc_clearance``)."""
        v, w = np.atleast_1d(v), np.atleast_1d(w)
        robot, horizon = self.robot, self.horizon
        free, clear = robot_arc_clearance(pts, v, w, robot, horizon, velocity, CLEARANCE_CAP, floor)
        return free, np.minimum(clear, CLEARANCE_CAP)

    def _fan(self, pts, least: float, velocity, pick, extra=None):
        """Free times and clearances of the arcs forward chosen by the mask ``pick``, and of an
        ``extra`` (v, omega) last, each given up once it comes nearer than it may (it is not
        safe, whatever else it does)."""
        v_pick, w_pick = self._v[pick], self._w[pick]
        n = len(v_pick) + (extra is not None)
        v, w, floor = np.empty(n), np.empty(n), np.empty(n)
        v[: len(v_pick)], w[: len(w_pick)] = v_pick, w_pick
        floor[: len(v_pick)] = self._least_at(least, v_pick)
        if extra is not None:
            v[-1], w[-1], floor[-1] = extra[0], extra[1], self._least_at(least, extra[0])
        return self._clearance(pts, v, w, velocity, floor)

    def _points(self, ranges, bearings, max_range: float, velocity) -> np.ndarray:
        """What an arc must keep clear of (robot frame): every other laser hit."""
        return scan_points(ranges[::2], bearings[::2], max_range)

    def _least(self, pts, velocity) -> float:
        """The least clearance an arc must keep to count as safe."""
        return self.margin

    def _least_at(self, least: float, v):
        """The least clearance of arcs at speeds ``v``: ``least``, or at a creep the smaller
        ``creep_margin``."""
        if self.creep_margin is None:
            return least
        creeping = np.asarray(v) <= self.speed_step + 1e-9
        return np.where(creeping, min(least, self.creep_margin), least)

    def action(
        self,
        ranges: np.ndarray,
        bearings: np.ndarray,
        max_range: float,
        heading: float,
        velocity=(0.0, 0.0),
    ) -> np.ndarray:
        """The command (v, omega) for this scan, heading (robot frame, radians) and current
        velocity (v, omega)."""
        pts = self._points(ranges, bearings, max_range, velocity)
        least = self._least(pts, velocity)
        return self._choose(pts, velocity, least, ranges, bearings, heading)[0]

    def _choose(self, pts, velocity, least: float, ranges, bearings, heading, extra=None):
        """:meth:`action` among the arcs forward, which must keep ``least`` clear of the points
        ``pts``, and the free time and clearance of an ``extra`` (v, omega) checked in the same
        pass (None without one). Only the arcs it may take are checked: none faster than the
        clutter allows (thesis 5.6) or than a turn towards the heading allows; the others
        slow enough for the clutter only when none of those will do (they decide whether it
        is boxed in)."""
        room = clutter_speed(ranges, self.robot, self.slow_clearance, 0.25)
        # A careful driver also slows down to turn towards a heading far off its nose.
        turning = self.v_max * min(max(1.0 - abs(heading) / (math.pi / 2), 0.2), 1.0)
        allowed = self._v <= room + 1e-9
        moving = allowed & (self._v <= turning + 1e-9)
        free, clear = self._fan(pts, least, velocity, moving, extra)
        mine = None
        if extra is not None:
            mine, free, clear = (float(free[-1]), float(clear[-1])), free[:-1], clear[:-1]
        v, w = self._v[moving], self._w[moving]
        safe = self._safe(free, clear, least, v)
        if not safe.any():
            rest = allowed & ~moving
            boxed = not (
                rest.any()
                and self._safe(*self._fan(pts, least, velocity, rest), least, self._v[rest]).any()
            )
            omega = self._spin(pts, velocity, ranges, bearings, heading, boxed)
            return np.array([0.0, omega]), mine
        turn_error = np.abs(wrap(heading - self._ahead[moving]))
        score = -0.5 * turn_error + self._speed[moving] + 0.3 * clear
        best = int(np.argmax(np.where(safe, score, -np.inf)))
        return np.array([v[best], w[best]]), mine

    def _safe(self, free, clear, least: float, v):
        """Do arcs at speeds ``v`` with these free times and clearances stay clear for the
        horizon and keep what they must?"""
        return (free >= self.horizon) & (clear >= self._least_at(least, v))

    def _spin(self, pts, velocity, ranges, bearings, heading: float, boxed: bool) -> float:
        """The turn on the spot (omega) when no arc forward is allowed: towards the heading
        when only the heading far off the nose holds the robot back (``turn_to_heading``),
        else (boxed in: no arc forward is safe) towards the more open side; the other way if
        that turn would hit one of ``pts`` within the horizon, none if both would.
        """
        left = float(ranges[bearings > 0].mean()) >= float(ranges[bearings < 0].mean())
        if not boxed and self.turn_to_heading:
            left = heading > 0
        w = self.omega_max if left else -self.omega_max
        # only a touch matters: the least cap lets the core look at the nearest points only
        free, _ = robot_arc_clearance(pts, 0.0, [w, -w], self.robot, self.horizon, velocity, 1e-3)
        for omega, f in zip((w, -w), free, strict=True):
            if f >= self.horizon:
                return omega
        return 0.0

    def intervene(
        self,
        robot_action,
        ranges: np.ndarray,
        bearings: np.ndarray,
        max_range: float,
        heading: float,
        velocity=(0.0, 0.0),
    ) -> np.ndarray | None:
        """The action to impose, or None when the robot's own action is good enough. The
        robot's arc is checked with the fan's, in one pass over the scan."""
        if robot_action is None:
            return self.action(ranges, bearings, max_range, heading, velocity)
        pts = self._points(ranges, bearings, max_range, velocity)
        least = self._least(pts, velocity)
        v, w = float(robot_action[0]), float(robot_action[1])
        mine, (free, clear) = self._choose(pts, velocity, least, ranges, bearings, heading, (v, w))
        unsafe = not self._safe(free, clear, least, v)
        far = abs(v - mine[0]) > self.tolerance_v or abs(w - mine[1]) > self.tolerance_omega
        return mine if (unsafe or far) else None
