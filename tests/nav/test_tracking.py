"""People tracked from successive scans, and the teacher that yields to them."""

import math

import numpy as np
import pytest

from dav.experiments.crowd import Watch, corridor_route
from dav.nav import presets
from dav.nav.drive import drive
from dav.nav.oracle import Oracle
from dav.nav.tracking import MovingClusters
from dav.nav.yielding import YieldingTeacher
from dav.world.model import Person, World
from dav.world.sim import Simulator

BEARINGS = np.linspace(-math.pi / 2, math.pi / 2, 361)
MAX = 30.0


def scan(circles=(), wall_y=None) -> np.ndarray:
    """Ranges from the origin along BEARINGS to circles (cx, cy, r) and to a wall y = wall_y."""
    d = np.column_stack([np.cos(BEARINGS), np.sin(BEARINGS)])
    ranges = np.full(len(BEARINGS), MAX)
    for cx, cy, r in circles:
        b = d @ np.array([cx, cy])
        disc = b * b - (cx * cx + cy * cy - r * r)
        t = b - np.sqrt(np.where(disc >= 0, disc, 0.0))
        ranges = np.where((disc >= 0) & (t > 0), np.minimum(ranges, t), ranges)
    if wall_y is not None:
        with np.errstate(divide="ignore"):
            t = wall_y / d[:, 1]
        ranges = np.where((t > 0) & np.isfinite(t), np.minimum(ranges, t), ranges)
    return ranges


def test_a_walker_is_tracked_at_its_speed_and_a_wall_is_not_a_walker():
    tracker = MovingClusters(dt=0.1)
    for k in range(12):  # a person walks at (-1, 0.5) m/s towards a standing robot
        tracker.update(
            scan([(4.0 - 0.1 * k, -0.5 + 0.05 * k, 0.25)], wall_y=2.0), BEARINGS, MAX, (0, 0)
        )
    (walker,) = tracker.walking()
    assert walker.velocity == pytest.approx([-1.0, 0.5], abs=0.08)  # the hits shift on the body
    assert walker.centre == pytest.approx([4.0 - 1.1, -0.5 + 0.55], abs=0.05)


def test_the_robots_own_motion_is_undone_so_a_post_stands_still():
    tracker = MovingClusters(dt=0.1)
    for k in range(12):  # the robot drives at 1 m/s turning at 0.3 rad/s past a post
        x, y, yaw = _pose_on_arc(1.0, 0.3, 0.1 * k)
        c, s = math.cos(yaw), math.sin(yaw)
        px, py = 5.0 - x, 1.0 - y  # the post at (5, 1) in the robot's frame
        post = (c * px + s * py, -s * px + c * py, 0.2)
        tracker.update(scan([post]), BEARINGS, MAX, (1.0, 0.3))
    assert tracker.tracks and not tracker.walking()
    assert np.hypot(*tracker.tracks[0].velocity) < 0.1


def _pose_on_arc(v, w, t):
    """Where the tracker's integration (midpoint headings, 0.1 s steps) puts the robot."""
    x = y = yaw = 0.0
    for _ in range(round(t / 0.1)):
        h = yaw + 0.5 * w * 0.1
        x, y, yaw = x + v * math.cos(h) * 0.1, y + v * math.sin(h) * 0.1, yaw + w * 0.1
    return x, y, yaw


def test_a_repeated_scan_is_not_a_new_sighting():
    tracker = MovingClusters(dt=0.1)
    for k in range(4):
        ranges = scan([(3.0 - 0.1 * k, 0.0, 0.25)])
        tracker.update(ranges, BEARINGS, MAX, (0, 0))
        tracker.update(ranges, BEARINGS, MAX, (0, 0))  # the laser had nothing new
    (walker,) = tracker.walking()
    assert walker.seen == 4
    # 0.1 m between sightings 0.2 s apart: 0.5 m/s, not the 1 m/s of 0.1 s apart
    assert walker.velocity[0] == pytest.approx(-0.5, abs=0.05)


def test_predicted_points_are_the_walkers_hits_carried_along_its_velocity():
    tracker = MovingClusters(dt=0.1)
    for k in range(6):
        tracker.update(scan([(4.0 - 0.1 * k, 0.0, 0.25)]), BEARINGS, MAX, (0, 0))
    (walker,) = tracker.walking()
    ahead = tracker.predicted(1.0, step=0.25)
    assert len(ahead) == 4 * len(walker.points)
    assert ahead[:, 0].min() == pytest.approx(
        walker.points[:, 0].min() + walker.velocity[0], abs=1e-9
    )
    assert len(MovingClusters().predicted(1.0)) == 0


def test_the_teacher_yields_to_a_walker_the_oracle_would_drive_at():
    walker = lambda k: scan([(3.2 - 0.1 * k, 0.0, 0.25)])  # noqa: E731  1 m/s, head on
    yielding, oracle = YieldingTeacher(margin=0.1), Oracle(margin=0.1)
    for k in range(6):
        mine = yielding.action(walker(k), BEARINGS, MAX, 0.0, (0.5, 0.0))
    theirs = oracle.action(walker(5), BEARINGS, MAX, 0.0, (0.5, 0.0))
    # The oracle sees a person 2.7 m ahead and drives at it; the teacher knows the person
    # walks 1 m in the next second and will not meet them head on.
    assert theirs[0] > 0 and abs(theirs[1]) < 0.3
    assert mine[0] < theirs[0] or abs(mine[1]) > 0.3


def test_beside_a_person_nearer_than_its_margin_it_moves_away_rather_than_waits():
    # A standing person 0.05 m from the robot's right side (half width 0.35 m), a wall on the
    # left: every arc keeps less than the 0.1 m margin from the person at its start.
    ranges = scan([(0.0, -0.65, 0.25)], wall_y=1.5)
    oracle = Oracle(margin=0.1, turn_to_heading=False)
    assert oracle.action(ranges, BEARINGS, MAX, 0.0)[0] == 0.0  # it waits
    v, w = YieldingTeacher(margin=0.1, turn_to_heading=False).action(ranges, BEARINGS, MAX, 0.0)
    assert v > 0 and w >= 0  # away from the person, or straight on


def test_boxed_in_it_stands_its_patience_then_turns_the_way_that_stays_clear_longer():
    # A person 0.05 m ahead of the front (at 0.65 m), 0.15 m to the left of the nose: its
    # nearest point, 0.417 m from the centre, lies inside the 0.495 m the corners sweep. The
    # front edge's point at that distance sits 33 degrees off the nose and the person's
    # nearest at 13 degrees: a turn right meets them after 20 degrees, 0.35 s from rest
    # (pi/2 rad/s reached at 2 pi rad/s^2 after 0.25 s), a turn left after 46, 0.63 s.
    ranges = scan([(0.65, 0.15, 0.25)])
    waits = YieldingTeacher(margin=0.15)
    assert all(not waits.action(ranges, BEARINGS, MAX, 0.0).any() for _ in range(50))
    patient = YieldingTeacher(margin=0.15, patience=1.0)
    actions = [patient.action(ranges, BEARINGS, MAX, 0.0) for _ in range(12)]
    assert all(not a.any() for a in actions[:9])  # the cycles of its first second
    assert actions[9] == pytest.approx([0.0, patient.omega_max])  # left: clear for 0.6 s
    # A turn that touches sooner than turn_free is not taken: it goes on standing.
    picky = YieldingTeacher(margin=0.15, patience=1.0, turn_free=0.8)
    assert all(not picky.action(ranges, BEARINGS, MAX, 0.0).any() for _ in range(20))


def test_a_person_and_the_robot_who_wait_for_each_other_part_within_seconds():
    # The robot's left side 0.07 m from a person in the left lane who walks its way and waits
    # for it: every arc forward comes nearer to them and either turn on the spot sweeps into
    # them (a stand of 7.6 s on the crowd's tuning corridor, seed 219).
    walls = [[[0, 0], [10, 0]], [[0, 3], [10, 3]], [[0, 0], [0, 3]], [[10, 0], [10, 3]]]
    person = Person(path=np.array([[2.0, 2.3], [8.0, 2.3]]), speed=0.6)
    world = World("meet", (10.0, 3.0), tuple(np.array(w, float) for w in walls), people=(person,))
    stops = {}
    for patience in (None, 1.0):
        sim = Simulator(world, seed=1, start=(1.78, 1.63, 0.08))
        watch = Watch(sim)
        teacher = presets.crowd_teacher(patience=patience)
        r = drive(
            sim,
            None,
            controller=teacher,
            route=corridor_route(world),
            seconds=20,
            stop_on_collision=False,
            on_cycle=watch,
        )
        stops[patience] = (watch.longest, r.collisions, r.path_length)
    assert stops[None][0] == pytest.approx(20.0) and stops[None][2] < 0.01  # for ever
    longest, collisions, path = stops[1.0]
    assert longest < 1.5 and collisions == 0 and path > 5.0


def test_patience_and_turn_free_must_be_times():
    with pytest.raises(ValueError, match="patience"):
        YieldingTeacher(patience=-1.0)
    with pytest.raises(ValueError, match="turn_free"):
        YieldingTeacher(turn_free=0.0)
