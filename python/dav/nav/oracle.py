"""A scripted teacher that stands in for the human trainer (thesis 4.2, 5.4, 5.6).

It looks at the laser scan and the heading to follow, and picks the command a careful person
would give through the GUI arc (eq. 5.14): among arcs that stay clear of the scan for
``horizon`` seconds, the one that turns the robot towards the heading, as fast as the side
clearance allows (the trainers slowed down in tight places, 5.6). Like the thesis's
trainers it intervenes only when the robot's own action is wrong: unsafe, or far from its own.
The choice runs in the Rust core (``dav_core::teacher``), one call a cycle; what the arcs keep
clear of and how far are this class's (:meth:`Oracle._points`, :meth:`Oracle._least`), which a
subclass may change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dav import _core
from dav.nav.arcs import arc_fan, least_to_keep, scan_points
from dav.world.robot import RobotSpec

CLEARANCE_CAP = _core.TEACHER_CLEARANCE_CAP  # m: beyond it its scores ignore clearance


@dataclass(frozen=True)
class Oracle:
    """See the module docstring; ``robot`` is the body it drives (footprint and limits).
    Frozen: its choice is made by a core built from its fields (``replace()`` builds anew)."""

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
    # Already turning, a turn on the spot it would make to the more open side (boxed in, or
    # any without ``turn_to_heading``) goes on the way it turns instead, as a trainer who has
    # begun a turn goes on with it (a brain taught by a teacher that reverses turns learns to
    # dither on the spot).
    keep_turning: bool = False
    # A turn on the spot it would make to the more open side, and does not keep, goes left
    # instead (the right only where the left touches), as a trainer who always turns one way.
    turn_left_first: bool = False
    # m/s between the speeds it considers: a faster body gets more of them, not coarser ones
    # (with a 2 m/s body in steps of 0.5 m/s, its slowest arc, 1 m in the horizon, rarely fits
    # in clutter, and it waits where 0.25 m/s would creep through).
    speed_step: float = 0.25
    # The least clearance (m) its slowest arcs (``speed_step``) must keep: a careful driver
    # creeps through a gap it would not drive through. None: ``margin`` at every speed.
    creep_margin: float | None = None
    # Already nearer than its margin to something, an arc that brings it no nearer counts as
    # safe (see :func:`~dav.nav.arcs.least_to_keep`): it can leave a wall it was started
    # against or a person who stopped beside it. False: it stands there until moved.
    no_nearer: bool = False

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
        # which checks only the two it may take); the choice is the core's (replace() redoes it).
        v, w = arc_fan(self.v_max, self.omega_max, self.speed_step)
        forward = {"_v": v[v > 0], "_w": w[v > 0]}
        foot, lim = self.robot.footprint, self.robot.limits
        core = _core.TeacherCore(
            np.column_stack([forward["_v"], forward["_w"]]),
            (foot.half_length, foot.half_width),
            self.horizon,
            (lim.accel, lim.alpha),
            (self.v_max, self.omega_max),
            self.look_ahead,
            self.slow_clearance,
            self.speed_step,
            self.creep_margin,
            self.turn_to_heading,
            self.keep_turning,
            self.turn_left_first,
        )
        self.__dict__.update(forward, _core=core)  # derived, not fields: frozen leaves them

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "_core"}  # rebuilt on load

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.__post_init__()

    def _points(self, ranges, bearings, max_range: float, velocity) -> np.ndarray:
        """What an arc must keep clear of (robot frame): every other laser hit."""
        return scan_points(ranges[::2], bearings[::2], max_range)

    def _least(self, pts, velocity) -> float:
        """The least clearance an arc must keep to count as safe: the margin, or with
        ``no_nearer`` the clearance of standing still where that is less."""
        if self.no_nearer:
            return least_to_keep(pts, self.robot, self.margin, CLEARANCE_CAP)
        return self.margin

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
        return self._choose(ranges, bearings, max_range, heading, velocity)[0]

    def _choose(self, ranges, bearings, max_range: float, heading, velocity, extra=None):
        """(:meth:`action`, whether an ``extra`` (v, omega) checked in the same pass is safe:
        None without one), by the rule of ``dav_core::teacher``: among the arcs forward that
        keep :meth:`_least` clear of :meth:`_points` for the horizon, no faster than the
        clutter (thesis 5.6) and a turn towards the heading allow, the best by turn, speed
        and clearance; else a turn on the spot."""
        pts = self._points(ranges, bearings, max_range, velocity)
        return self._decide(pts, ranges, bearings, heading, velocity, extra)

    def _decide(self, pts, ranges, bearings, heading, velocity, extra=None):
        """:meth:`_choose` for the points ``pts`` its arcs must keep clear of."""
        least = self._least(pts, velocity)
        action, safe = self._core.choose(
            pts,
            np.ascontiguousarray(ranges, dtype=np.float64),
            np.ascontiguousarray(bearings, dtype=np.float64),
            float(heading),
            (float(velocity[0]), float(velocity[1])),
            float(least),
            extra,
        )
        return np.array(action), safe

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
        v, w = float(robot_action[0]), float(robot_action[1])
        mine, safe = self._choose(ranges, bearings, max_range, heading, velocity, (v, w))
        far = abs(v - mine[0]) > self.tolerance_v or abs(w - mine[1]) > self.tolerance_omega
        return mine if (not safe or far) else None
