"""The motor gate's innate veto: a learned action is released only when its arc stays clear.

Thesis 3.5.4 gives the motor mapping a gate that decides whether an intended action is
issued and a subsumption of one source's action by another's, both innate; 3.5.5 gives the
value system its innate aversions (a "bad button"). The guard is the aversion to a bump made
innate in the gate: before the brain's action is executed, the footprint driven on its arc
for ``horizon`` seconds (the teacher's check, ``dav_core::arcs``) must keep ``margin`` from
every laser hit, or at least come no nearer to any than it is now, so that the robot can
still leave a person who stopped beside it. An action that fails is replaced by the first
that passes among the actions of the brain's other primed contexts, nearest first, then the
same actions' turns on the spot; when none passes the robot stops, or, with ``nearest``, takes
the passing arc of a fan of speeds and turns nearest to the brain's action (a shield's nearest
safe action; the other contexts' stands are then passed over too, the stop coming last). The
brain learns nothing from the veto: what it was taught stays as taught.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dav.nav.arcs import arc_fan, least_to_keep, robot_arc_clearance, scan_points
from dav.world.robot import RobotSpec


@dataclass
class Guard:
    """See the module docstring; ``robot`` is the body whose footprint and limits are checked."""

    robot: RobotSpec = field(default_factory=RobotSpec.dav)
    horizon: float = 1.0  # seconds a released arc must stay clear
    margin: float = 0.05  # metres it must keep from every hit (or come no nearer than now)
    # When no primed action passes: the passing arc of the fan nearest to the brain's action
    # (speeds in steps of 0.25 m/s, 13 turns, no stop), instead of a stop, which on a plan through
    # clutter stands where a slower or straighter arc would go on (bench/barn_tuning.py).
    nearest: bool = False

    def __post_init__(self) -> None:
        for name in ("horizon", "margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0) or (name == "horizon" and value == 0):
                raise ValueError(f"Guard.{name} must be a positive number, got {value}")
        fan = np.column_stack(arc_fan(self.robot.limits.v_max, self.robot.limits.omega_max))
        self._fan = fan[fan.any(1)]  # the stop is the last resort, not a candidate

    def release(
        self, actions, ranges: np.ndarray, bearings: np.ndarray, max_range: float, velocity
    ) -> tuple[np.ndarray, str | None]:
        """(the action to execute, what replaced the first of ``actions``: None where it was
        released, else ``"primed"`` for another of ``actions``, ``"turn"`` for one's turn on
        the spot, ``"fan"`` for the fan's nearest passing arc or ``"stop"``). ``actions`` are
        (v, omega) rows, the brain's retrieved action first; ``velocity`` is the robot's
        (v, omega) now."""
        wanted = np.asarray(actions, dtype=np.float64).reshape(-1, 2)
        if not len(wanted):
            raise ValueError("the guard needs at least one action to release")
        turns = np.column_stack([np.zeros(len(wanted)), wanted[:, 1]])
        pts = scan_points(ranges, bearings, max_range)
        cap = self.margin + 1e-3  # nothing farther matters to the test below
        least = least_to_keep(pts, self.robot, self.margin, cap)

        def passing(candidates):
            v, w = candidates[:, 0], candidates[:, 1]
            free, clear = robot_arc_clearance(
                pts, v, w, self.robot, self.horizon, velocity, cap, floor=least
            )
            return np.flatnonzero((free >= self.horizon) & (clear >= least))

        candidates = np.vstack([wanted, turns])
        kinds = np.array(["primed"] * len(wanted) + ["turn"] * len(turns))
        if self.nearest:  # the stop is the last resort: no other context's stand is released
            keep = np.r_[True, candidates[1:].any(1)]
            candidates, kinds = candidates[keep], kinds[keep]
        safe = passing(candidates)
        if len(safe) and safe[0] == 0:
            return wanted[0], None
        if len(safe):  # a primed stand, or a straight action's turn, is a stop
            chosen = candidates[safe[0]]
            return chosen, str(kinds[safe[0]]) if chosen.any() else "stop"
        safe = passing(self._fan) if self.nearest else []
        if not len(safe):
            return np.zeros(2), "stop"
        lim = self.robot.limits
        off = np.abs(self._fan[safe] - wanted[0]) / (lim.v_max, lim.omega_max)
        return self._fan[safe[np.argmin(off.sum(1))]], "fan"
