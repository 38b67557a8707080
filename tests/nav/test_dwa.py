"""The dynamic window baseline: its window, and a top speed that follows the clutter."""

import math

import numpy as np
import pytest

from dav.nav.dwa import DynamicWindow
from dav.world.robot import RobotSpec

JACKAL = RobotSpec.jackal()  # 2 m/s, 2 m/s^2, half width 0.215 m
BEARINGS = np.linspace(-math.pi / 2, math.pi / 2, 361)
OPEN = np.full(361, 30.0)


def test_in_the_open_it_speeds_up_by_one_cycle_of_acceleration():
    # From 1 m/s with 2 m/s^2 over the 0.1 s cycle, the fastest reachable speed is 1.2 m/s.
    action = DynamicWindow(JACKAL).action(OPEN, BEARINGS, 30.0, 0.0, (1.0, 0.0))
    assert action == pytest.approx([1.2, 0.0])


def test_its_top_speed_follows_the_nearest_reading_less_the_half_width():
    dwa = DynamicWindow(JACKAL, slow_clearance=1.0, slowest=0.1)
    at = lambda d: dwa.top_speed(np.array([30.0, d]))  # noqa: E731
    assert at(0.715) == pytest.approx(2.0 * 0.5)  # 0.5 m to spare of the 1 m
    assert at(0.315) == pytest.approx(2.0 * 0.1)  # 0.1 m: the slowest tenth
    assert at(0.1) == pytest.approx(2.0 * 0.1)
    assert at(5.0) == pytest.approx(2.0)
    assert DynamicWindow(JACKAL).top_speed(np.array([0.3])) == 2.0  # no slow_clearance


def test_moving_fast_near_an_obstacle_it_never_commands_more_than_the_top_speed():
    dwa = DynamicWindow(JACKAL, slow_clearance=3.0, slowest=0.05)
    ranges = OPEN.copy()
    ranges[np.abs(BEARINGS - 1.2) < 0.05] = 1.0  # a post 1 m away on the left
    top = dwa.top_speed(ranges)
    assert top == pytest.approx(2.0 * (1.0 - 0.215) / 3.0)
    action = dwa.action(ranges, BEARINGS, 30.0, 0.0, (2.0, 0.0))
    assert action[0] <= top + 1e-12


@pytest.mark.parametrize(
    ("kw", "message"),
    [({"slow_clearance": 0.0}, "slow_clearance must be > 0"), ({"slowest": 0.0}, "slowest")],
)
def test_bad_settings_are_refused(kw, message):
    with pytest.raises(ValueError, match=message):
        DynamicWindow(JACKAL, **kw)


def test_able_to_move_it_does_not_stand_facing_its_heading():
    from dav.nav.arcs import robot_arc_clearance, scan_points

    # At rest, the heading straight ahead, a post 0.45 m away 23 degrees to the right. Standing
    # still aligns as well as driving straight on and keeps the most clearance of all, so the
    # window that may stand stands, for ever.
    ranges = OPEN.copy()
    ranges[np.abs(BEARINGS + 0.4) < 0.05] = 0.45
    standing = DynamicWindow(JACKAL, margin=0.05, horizon=1.0)
    assert standing.action(ranges, BEARINGS, 30.0, 0.0, (0.0, 0.0)) == pytest.approx([0, 0])
    mover = DynamicWindow(JACKAL, margin=0.05, horizon=1.0, keep_moving=True)
    v, w = mover.action(ranges, BEARINGS, 30.0, 0.0, (0.0, 0.0))
    assert v > 0
    pts = scan_points(ranges[::2], BEARINGS[::2], 30.0)
    free, clear = robot_arc_clearance(pts, v, w, JACKAL, 1.0, (0.0, 0.0))
    assert float(free) >= 1.0 and float(clear) >= 0.05  # and the arc it took keeps clear
