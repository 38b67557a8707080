"""The scripted teacher: its choices against the full check of every arc of its fan."""

import math

import numpy as np
import pytest

from dav.nav.arcs import arc_clearance, scan_points
from dav.nav.oracle import CLEARANCE_CAP, Oracle

OPEN = np.full(181, 30.0)  # nothing within the laser's reach
BEARINGS = np.linspace(-math.pi / 2, math.pi / 2, 181)


@pytest.mark.parametrize("heading", [2.5, -2.5, 1.4, -1.4])
def test_a_heading_far_behind_turns_it_on_the_spot_towards_the_heading(heading):
    # |heading| > 0.8 * pi/2 caps the speed at 0.2 m/s, below the slowest arc forward (0.25):
    # in the open, the only thing holding the robot back is the heading, so it turns to it.
    action = Oracle().action(OPEN, BEARINGS, 30.0, heading)
    assert action == pytest.approx([0.0, math.copysign(math.pi / 2, heading)])


def test_boxed_in_it_turns_towards_the_more_open_side_whatever_the_heading():
    # A wall 0.5 m ahead (no arc forward keeps 0.2 m for 2 s), farther on the right side.
    ranges = np.where(BEARINGS > 0, 0.6, 0.9) / np.maximum(np.cos(BEARINGS), 0.2)
    ranges = np.minimum(ranges, 3.0)
    for heading in (1.0, -1.0, 0.0):
        action = Oracle().action(ranges, BEARINGS, 30.0, heading)
        assert action == pytest.approx([0.0, -math.pi / 2])


def test_told_to_keep_turning_it_goes_on_with_a_turn_under_way_whichever_side_is_open():
    # The wall above, the robot already turning left on the spot at 1 rad/s: the plain teacher
    # reverses the turn towards the more open right; one told to keep turning goes on left
    # (which the wall allows), and turns right again once the turn has stopped.
    ranges = np.where(BEARINGS > 0, 0.6, 0.9) / np.maximum(np.cos(BEARINGS), 0.2)
    ranges = np.minimum(ranges, 3.0)
    left = (0.0, 1.0)
    plain = Oracle(turn_to_heading=False).action(ranges, BEARINGS, 30.0, 0.0, left)
    assert plain == pytest.approx([0.0, -math.pi / 2])
    keeping = Oracle(turn_to_heading=False, keep_turning=True)
    assert keeping.action(ranges, BEARINGS, 30.0, 0.0, left) == pytest.approx([0.0, math.pi / 2])
    assert keeping.action(ranges, BEARINGS, 30.0, 0.0) == pytest.approx([0.0, -math.pi / 2])


def test_told_to_turn_left_first_it_turns_left_unless_it_keeps_a_right_turn():
    # The wall above, more open on the right: at rest the plain teacher turns right, one told
    # to turn left first turns left (which the wall allows); with keep_turning as well, a right
    # turn under way goes on right.
    ranges = np.where(BEARINGS > 0, 0.6, 0.9) / np.maximum(np.cos(BEARINGS), 0.2)
    ranges = np.minimum(ranges, 3.0)
    left_first = Oracle(turn_to_heading=False, turn_left_first=True)
    assert left_first.action(ranges, BEARINGS, 30.0, 0.0) == pytest.approx([0.0, math.pi / 2])
    both = Oracle(turn_to_heading=False, turn_left_first=True, keep_turning=True)
    right = (0.0, -1.0)
    assert both.action(ranges, BEARINGS, 30.0, 0.0, right) == pytest.approx([0.0, -math.pi / 2])
    assert both.action(ranges, BEARINGS, 30.0, 0.0) == pytest.approx([0.0, math.pi / 2])


def test_told_not_to_it_never_turns_by_a_heading():
    # For a brain that does not see the heading: in the open both sides are alike, and it
    # turns left (the open-side rule's tie) whichever side the heading is on.
    for heading in (2.5, -2.5):
        action = Oracle(turn_to_heading=False).action(OPEN, BEARINGS, 30.0, heading)
        assert action == pytest.approx([0.0, math.pi / 2])


def test_a_faster_body_gets_more_speeds_not_coarser_ones():
    from dav.world.robot import RobotSpec

    # the speeds of its arcs forward (a turn on the spot is the other rule)
    assert np.unique(Oracle()._v) == pytest.approx([0.25, 0.5, 0.75, 1.0])  # Dav, 1 m/s
    jackal = np.unique(Oracle(RobotSpec.jackal())._v)  # 2 m/s, in the same 0.25 m/s steps
    assert jackal == pytest.approx(np.arange(1, 9) * 0.25)
    with pytest.raises(ValueError, match="speed_step must be a positive speed"):
        Oracle(speed_step=0.0)


def corridor_scan(bearings, half_gap: float, length: float = 3.0) -> np.ndarray:
    """Ranges to two walls at y = +-half_gap from x = 0 to ``length`` (30 m past their end)."""
    s = np.abs(np.sin(bearings))
    to_wall = np.where(s > 1e-9, half_gap / np.maximum(s, 1e-9), np.inf)
    return np.where(to_wall * np.cos(bearings) <= length, to_wall, 30.0)


def test_it_creeps_through_a_gap_it_would_not_drive_through():
    from dav.world.robot import RobotSpec

    jackal = RobotSpec.jackal()  # half width 0.215 m: 0.07 m to spare each side
    bearings = np.linspace(-math.pi / 2, math.pi / 2, 361)
    ranges = corridor_scan(bearings, 0.215 + 0.07)
    strict = Oracle(jackal, margin=0.1)
    assert strict.action(ranges, bearings, 30.0, 0.0)[0] == 0.0  # no arc keeps 0.1 m
    creeping = Oracle(jackal, margin=0.1, creep_margin=0.05)
    # the slowest arc keeps 0.07 >= 0.05; the next (0.5 m/s, what the clutter allows) must
    # keep 0.1 and does not
    assert creeping.action(ranges, bearings, 30.0, 0.0) == pytest.approx([0.25, 0.0])
    assert creeping.intervene((0.25, 0.0), ranges, bearings, 30.0, 0.0) is None
    imposed = creeping.intervene((0.5, 0.0), ranges, bearings, 30.0, 0.0)
    assert imposed == pytest.approx([0.25, 0.0])
    # 0.04 m a side: too tight even to creep
    assert creeping.action(corridor_scan(bearings, 0.255), bearings, 30.0, 0.0)[0] == 0.0


def test_nearer_than_its_margin_it_leaves_only_when_an_arc_no_nearer_is_safe():
    # A wall along the robot's right side, 0.3 m from its flank (half width 0.35 m): every arc
    # starts nearer than the 0.5 m margin, so the plain teacher finds none safe and turns on
    # the spot (never forward); told that no nearer is safe, it drives on, keeping the 0.3 m.
    bearings = np.linspace(-math.pi / 2, math.pi / 2, 361)
    s = -np.sin(bearings)
    ranges = np.where(s > 1e-9, 0.65 / np.maximum(s, 1e-9), 30.0).clip(max=30.0)
    strict = Oracle(margin=0.5, turn_to_heading=False)
    assert strict.action(ranges, bearings, 30.0, 0.0)[0] == 0.0
    leaving = Oracle(margin=0.5, turn_to_heading=False, no_nearer=True)
    v, w = leaving.action(ranges, bearings, 30.0, 0.0)
    assert v > 0 and w >= 0  # straight on or away from the wall
    _, clear = arc_clearance(
        scan_points(ranges[::2], bearings[::2], 30.0), v, w, 0.35, 0.35, 2.0,
        dt=0.2, limits=(1.0, 2 * math.pi),
    )  # fmt: skip
    assert 0.299 - 1e-3 <= float(clear) < 0.5  # it never comes nearer than where it stood


def test_it_lets_through_exactly_the_safe_actions_near_its_own():
    # The robot's arc is checked in the same pass as the teacher's fan: whatever the scan, an
    # action passes iff the full check of its arc alone keeps the margin for the horizon and
    # it lies within the tolerances of the teacher's own choice.
    rng = np.random.default_rng(7)
    oracle = Oracle(margin=0.2)
    bearings = np.linspace(-math.pi / 2, math.pi / 2, 361)
    passed = 0
    for _ in range(60):
        ranges = rng.uniform(rng.uniform(0.4, 1.6), 6.0, 361)
        velocity = (rng.uniform(0, 1), rng.uniform(-1, 1))
        mine = oracle.action(ranges, bearings, 30.0, 0.3, velocity)
        near = mine + rng.uniform(-1, 1, 2) * (oracle.tolerance_v, oracle.tolerance_omega)
        for v, w in (near, (rng.uniform(0, 1), rng.uniform(-1.5, 1.5))):
            free, clear = arc_clearance(
                scan_points(ranges[::2], bearings[::2], 30.0), v, w, 0.35, 0.35, 2.0,
                dt=0.2, start=velocity, limits=(1.0, 2 * math.pi),
            )  # fmt: skip
            safe = free >= 2.0 and clear >= 0.2
            close = abs(v - mine[0]) <= oracle.tolerance_v and abs(w - mine[1]) <= 0.35
            imposed = oracle.intervene((v, w), ranges, bearings, 30.0, 0.3, velocity)
            assert (imposed is None) == (safe and close)
            if imposed is not None:
                assert imposed == pytest.approx(mine)
            passed += imposed is None
    assert 10 < passed < 100  # both outcomes are exercised


def test_its_choice_is_the_best_safe_arc_of_the_whole_fan_checked_in_full():
    # The teacher checks only the arcs it may take; the rule it follows, checked here over
    # every arc of its fan: of the arcs forward no faster than the clutter and the turn allow
    # that keep the margin for the horizon, the best by score; when none, a turn on the spot,
    # towards the heading unless no arc forward the clutter allows is safe (boxed in).
    rng = np.random.default_rng(11)
    oracle = Oracle(margin=0.2)
    bearings = np.linspace(-math.pi / 2, math.pi / 2, 361)
    v_all, w_all = oracle._v, oracle._w
    kinds = set()
    for _ in range(80):
        ranges = rng.uniform(rng.uniform(0.4, 1.6), 6.0, 361)
        heading, velocity = rng.uniform(-math.pi, math.pi), (rng.uniform(0, 1), rng.uniform(-1, 1))
        free, clear = arc_clearance(
            scan_points(ranges[::2], bearings[::2], 30.0), v_all, w_all, 0.35, 0.35, 2.0,
            dt=0.2, start=velocity, limits=(1.0, 2 * math.pi),
        )  # fmt: skip
        clear = np.minimum(clear, CLEARANCE_CAP)
        room = min(max((ranges.min() - 0.35) / oracle.slow_clearance, 0.25), 1.0)
        turning = min(max(1.0 - abs(heading) / (math.pi / 2), 0.2), 1.0)
        safe = (free >= 2.0) & (clear >= 0.2) & (v_all <= room + 1e-9)
        moving = safe & (v_all <= turning + 1e-9)
        action = oracle.action(ranges, bearings, 30.0, heading, velocity)
        if moving.any():
            turn_error = np.abs(np.angle(np.exp(1j * (heading - w_all * oracle.look_ahead))))
            score = np.where(moving, -0.5 * turn_error + v_all + 0.3 * clear, -np.inf)
            assert action == pytest.approx([v_all[np.argmax(score)], w_all[np.argmax(score)]])
            kinds.add("moves")
        else:
            assert action[0] == 0.0
            if safe.any() and action[1] != 0.0:  # held back by the heading alone
                assert math.copysign(1.0, action[1]) == math.copysign(1.0, heading)
            kinds.add("held back" if safe.any() else "boxed in")
    assert kinds == {"moves", "held back", "boxed in"}  # every branch is exercised


def test_bad_settings_and_scans_are_named_in_one_line():
    with pytest.raises(ValueError, match="horizon must be > 0, got 0"):
        Oracle(horizon=0.0)
    with pytest.raises(ValueError, match="slow_clearance must be > 0, got -1"):
        Oracle(slow_clearance=-1.0)
    with pytest.raises(ValueError, match="ranges and bearings must have one length > 0, got 0"):
        Oracle().action(np.array([]), np.array([]), 30.0, 0.0)  # a scan with no beam


def test_a_teacher_sent_to_another_process_chooses_as_before():
    import pickle

    ranges = np.where(BEARINGS > 0, 0.6, 0.9) / np.maximum(np.cos(BEARINGS), 0.2)
    oracle = Oracle(margin=0.15, turn_to_heading=False)
    copy = pickle.loads(pickle.dumps(oracle))
    assert copy == oracle  # the dataclass's fields; the core is rebuilt from them
    for heading in (-1.0, 0.0, 0.7):
        assert np.array_equal(copy.action(ranges, BEARINGS, 30.0, heading),
                              oracle.action(ranges, BEARINGS, 30.0, heading))  # fmt: skip


def test_a_setting_changed_later_cannot_leave_its_choice_behind():
    import dataclasses

    oracle = Oracle()
    with pytest.raises(dataclasses.FrozenInstanceError):
        oracle.horizon = 1.0  # the core was built with 2 s: replace() builds a new teacher
    shorter = dataclasses.replace(oracle, horizon=0.5)
    ranges = np.full(BEARINGS.shape, 1.2)  # a wall 1.2 m all round: 2 s allows only a creep
    assert (
        oracle.action(ranges, BEARINGS, 30.0, 0.0)[0]
        < shorter.action(ranges, BEARINGS, 30.0, 0.0)[0]
    )


def test_a_teacher_keeping_a_smaller_berth_drives_through_a_lane_a_wider_one_turns_back_from():
    # A 16 m x 3 m corridor, a block leaving a lane of 1.6 m beside it, the 0.7 m robot on its
    # way there: keeping 0.35 m it drives through to the far end; keeping 0.5 m it turns back
    # (it passes such a block only with 1.85 m beside it). The attention experiment's choice.
    from dataclasses import replace

    from dav.nav.drive import drive
    from dav.nav.presets import avoidance_teacher
    from dav.world import parse_world
    from dav.world.sim import Simulator

    lane = parse_world(
        "name: lane\nsize: [16.0, 3.0]\nwalls:\n  - [[0, 0], [16, 0], [16, 3], [0, 3], [0, 0]]\n"
        "obstacles:\n  - {polygon: [[7, 0], [8, 0], [8, 1.4], [7, 1.4]]}\n"
        "start: [1.5, 2.2, 0.0]\n",
        "lane.yaml",
    )
    farthest = {}
    for berth in (0.35, 0.5):
        teacher = replace(avoidance_teacher(), margin=berth)
        r = drive(Simulator(lane, seed=0), None, controller=teacher, seconds=40.0)
        assert r.collisions == 0
        farthest[berth] = r.trajectory[:, 0].max()
    assert farthest[0.35] > 14.0 and farthest[0.5] < 7.0
