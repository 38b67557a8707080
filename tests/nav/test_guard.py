"""The motor gate's innate veto: hand-built scans where the answer is known."""

import numpy as np
import pytest

from dav.nav.drive import Episode, drive
from dav.nav.guard import Guard
from dav.nav.navigator import Brain
from dav.nav.oracle import Oracle
from dav.world import parse_world
from dav.world.laser import Laser
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator

BEARINGS = np.linspace(-np.pi / 2, np.pi / 2, 361)
MAX = 50.0


def scan_of(points) -> np.ndarray:
    """The ranges at BEARINGS of a scan that sees ``points`` (robot frame), one a beam."""
    ranges = np.full(len(BEARINGS), MAX)
    for x, y in points:
        i = int(np.argmin(np.abs(BEARINGS - np.arctan2(y, x))))
        ranges[i] = min(ranges[i], float(np.hypot(x, y)))
    return ranges


def wall_ahead(x: float):
    return [(x, y) for y in np.linspace(-2, 2, 201)]


def test_a_fast_action_into_a_wall_gives_way_to_a_slower_primed_one():
    # Wall 0.8 m ahead, the front 0.45 m from it. From rest, (1, 0) ramps at 1 m/s^2: the
    # poses every 0.2 s put the centre 0.6 m on after 1 s, through the wall; (0.3, 0) 0.28 m,
    # 0.17 m short of it.
    ranges = scan_of(wall_ahead(0.8))
    action, veto = Guard().release([(1.0, 0.0), (0.3, 0.0)], ranges, BEARINGS, MAX, (0, 0))
    assert veto == "primed"
    np.testing.assert_array_equal(action, [0.3, 0.0])
    action, veto = Guard().release([(0.3, 0.0), (1.0, 0.0)], ranges, BEARINGS, MAX, (0, 0))
    assert veto is None
    np.testing.assert_array_equal(action, [0.3, 0.0])


def test_with_no_primed_action_clear_it_turns_on_the_spot_or_stops():
    # 0.6 m to the wall: turning in place sweeps the corners to 0.495 m, 0.105 m short of it.
    ranges = scan_of(wall_ahead(0.6))
    action, veto = Guard().release([(0.5, 1.0)], ranges, BEARINGS, MAX, (0, 0))
    assert veto == "turn"
    np.testing.assert_array_equal(action, [0.0, 1.0])
    # 0.45 m: the corners would reach it; no turn is clear, so it stops.
    ranges = scan_of(wall_ahead(0.45))
    action, veto = Guard().release([(0.5, 1.0)], ranges, BEARINGS, MAX, (0, 0))
    assert veto == "stop"
    np.testing.assert_array_equal(action, [0.0, 0.0])


def test_inside_the_margin_it_may_leave_but_not_come_nearer():
    # A person 0.02 m beside the robot's left side (inside the 0.05 m margin): driving on
    # straight comes no nearer and is released; turning left into them is not.
    person = [(x, 0.37) for x in np.linspace(-0.1, 0.1, 9)]
    ranges = scan_of(person)
    action, veto = Guard().release([(0.3, 0.0)], ranges, BEARINGS, MAX, (0, 0))
    assert veto is None
    action, veto = Guard().release([(0.3, 1.0)], ranges, BEARINGS, MAX, (0, 0))
    assert veto == "stop"
    assert action[0] == 0.0 and action[1] <= 0.0  # a stop (turning in place sweeps into them)


def dead_end(ahead: float):
    """A corridor 0.07 m wider than Dav a side, closed ``ahead`` metres on."""
    sides = [(x, s * 0.42) for x in np.linspace(0, ahead, 35) for s in (1, -1)]
    return scan_of([(ahead, y) for y in np.linspace(-0.42, 0.42, 41)] + sides)


def test_nearest_takes_the_only_arc_that_passes_where_the_stop_would_stand():
    # From rest at 1 m/s^2, poses every 0.2 s: 0.25 m/s drives 0.24 m in 1 s, leaving 0.09 m
    # to a wall 0.68 m ahead; 0.5 m/s is 0.01 m from it after 0.8 s (inside 0.05 m), faster
    # nearer still. Any turn sweeps a corner (0.35 m on, 0.35 m aside) into a side 0.07 m
    # off: at 0.26 rad in 1 s, the slowest turn of the fan, by 0.09 m. So of the fan only
    # (0.25, 0) passes, whatever the brain wanted; the default guard stands, on another
    # primed context's stand or for want of one.
    ranges = dead_end(0.68)
    for wanted in ([(1.0, 0.5), (0.0, 0.0)], [(0.5, -1.0)], [(0.25, 1.5)]):
        action, veto = Guard(nearest=True).release(wanted, ranges, BEARINGS, MAX, (0, 0))
        assert veto == "fan"
        np.testing.assert_array_equal(action, [0.25, 0.0])
        action, veto = Guard().release(wanted, ranges, BEARINGS, MAX, (0, 0))
        assert veto == "stop"
        np.testing.assert_array_equal(action, [0.0, 0.0])
    # 0.45 m ahead (0.1 m from the front) not even 0.25 m/s keeps 0.05 m: the stop is left.
    action, veto = Guard(nearest=True).release([(1.0, 0.0)], dead_end(0.45), BEARINGS, MAX, (0, 0))
    assert veto == "stop"
    np.testing.assert_array_equal(action, [0.0, 0.0])


@pytest.mark.parametrize("bad", [{"horizon": 0.0}, {"margin": -0.1}, {"horizon": float("nan")}])
def test_bad_settings_are_named(bad):
    name = next(iter(bad))
    with pytest.raises(ValueError, match=f"Guard.{name} must be"):
        Guard(**bad)


BOX = """\
name: box
size: [10.0, 6.0]
walls: [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]]
start: [2.0, 3.0, 0.0]
"""


def test_a_brain_taught_only_to_drive_on_stops_short_of_the_wall_when_guarded():
    world = parse_world(BOX, "box.yaml")
    robot = RobotSpec.dav().with_(laser=Laser(noise_sd=0.0))
    brain = Brain()
    sim = Simulator(world, robot=robot, seed=0)
    for _ in range(5):  # whatever it sees, it was taught full speed ahead
        brain.learn_one(sim.last.scan, (0.0, 0.0), 0.0, (1.0, 0.0))
    runs = {}
    for guarded in (False, True):
        sim = Simulator(world, robot=robot, seed=0)
        guard = Guard(robot) if guarded else None
        runs[guarded] = drive(sim, brain, seconds=20, stop_on_collision=False, guard=guard)
    assert runs[False].collisions >= 1
    assert runs[True].collisions == 0
    assert runs[True].trajectory[:, 0].max() > 10.0 - 0.35 - 0.6  # it did drive up to the wall


def rehearse_in_the_box(guard: Guard, **episode):
    """A brain taught only full speed ahead, driven 20 s in BOX behind ``guard`` learning its
    vetoes: (the episode, the brain, the cycles)."""
    world = parse_world(BOX, "box.yaml")
    robot = RobotSpec.dav().with_(laser=Laser(noise_sd=0.0))
    brain = Brain()
    sim = Simulator(world, robot=robot, seed=0)
    for _ in range(5):
        brain.learn_one(sim.last.scan, (0.0, 0.0), 0.0, (1.0, 0.0))
    run = Episode(sim, brain, guard=guard, learns_vetoes=True, **episode)
    return run, brain, [run.cycle() for _ in range(200)]


def test_a_rehearsal_learns_what_the_veto_released_and_holds_its_stops():
    robot = RobotSpec.dav().with_(laser=Laser(noise_sd=0.0))
    told = []  # what on_lesson hears, as other brains learning the same would
    run, brain, cycles = rehearse_in_the_box(
        Guard(robot, nearest=True),
        learns_stands=False,
        on_lesson=lambda *lesson: told.append(lesson),
    )
    moves = [c for c in cycles if c.veto is not None and c.action.any()]
    assert moves and run.rehearsed == len(moves) and brain.samples == 5 + len(moves)
    assert [tuple(lesson[-1]) for lesson in told] == [tuple(c.action) for c in moves]
    # each lesson is the vetoed cycle's executed action, learned at that cycle's context
    learned = [(tuple(s[0]), tuple(s[-1])) for s in brain.early[5:]]
    assert learned == [(tuple(c.scan), tuple(c.action)) for c in moves]
    assert all(c.veto in {"primed", "turn", "fan"} for c in moves)
    # the default guard only stops here (every primed action drives into the wall, and its
    # turn is a stop): nothing learned, unless stands are learned, when every veto is
    run, brain, cycles = rehearse_in_the_box(Guard(robot), learns_stands=False)
    assert run.vetoed > 0 and run.rehearsed == 0 and brain.samples == 5
    run, brain, cycles = rehearse_in_the_box(Guard(robot), learns_stands=True)
    assert run.rehearsed == run.vetoed > 0 and brain.samples == 5 + run.vetoed


def test_a_rehearsal_needs_a_guard():
    sim = Simulator(parse_world(BOX, "box.yaml"), seed=0)
    with pytest.raises(ValueError, match="learns the guard's vetoes needs a guard, no teacher"):
        Episode(sim, Brain(), learns_vetoes=True)
    with pytest.raises(ValueError, match="learns the guard's vetoes needs a guard, no teacher"):
        Episode(sim, Brain(), guard=Guard(), teacher=Oracle(), learns_vetoes=True)
