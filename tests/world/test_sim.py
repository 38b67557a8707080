"""The simulator: laser ranges, collisions, people, odometry, limits, the Gymnasium env."""

import math

import numpy as np
import pytest

from dav import _core
from dav.world import WorldError, load_world, parse_world
from dav.world.barn import barn_world
from dav.world.laser import Laser
from dav.world.robot import Limits, RobotSpec
from dav.world.sim import Simulator, index_cell

BOX = """\
name: box
size: [10.0, 6.0]
walls: [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]]
start: [2.0, 1.5, 0.0]
goals: {G1: [9.0, 3.0]}
"""


def sim(text=BOX, encoder_noise=0.0, dynamics=False, **body):
    body.setdefault("laser", Laser(noise_sd=0.0))
    robot = RobotSpec.dav().with_(**body)
    return Simulator(
        parse_world(text, "box.yaml"),
        robot=robot,
        encoder_noise=encoder_noise,
        seed=0,
        dynamics=dynamics,
    )


def test_scan_ranges_match_hand_computed_distances_in_a_box():
    s = sim()
    scan = s.reset().scan
    assert scan.shape == (361,)
    assert scan[180] == pytest.approx(8.0)  # straight ahead to x = 10
    assert scan[360] == pytest.approx(4.5)  # +90 deg, left, to y = 6
    assert scan[0] == pytest.approx(1.5)  # -90 deg, right, to y = 0
    assert scan[270] == pytest.approx(4.5 * math.sqrt(2))  # +45 deg hits the top wall
    assert scan[90] == pytest.approx(1.5 * math.sqrt(2))  # -45 deg hits the bottom wall


def test_max_range_noise_and_dropouts():
    s = sim(laser=Laser(max_range=5.0, noise_sd=0.0))
    assert s.reset().scan[180] == 5.0
    s = sim(laser=Laser(noise_sd=0.05, dropout=0.2))
    scans = np.array([s.step((0.0, 0.0)).scan for _ in range(80)])
    assert np.mean(scans == 50.0) == pytest.approx(0.2, abs=0.03)
    kept = scans[:, 180][scans[:, 180] < 50]
    assert np.std(kept) == pytest.approx(0.05, rel=0.3)


def test_scans_come_at_the_laser_rate_and_are_reused_between():
    s = sim()
    flags = [s.step((0.0, 0.0), 0.1).new_scan for _ in range(50)]
    assert sum(flags) == 40  # 8 Hz under a 10 Hz cycle


def test_driving_into_a_wall_stops_at_contact_and_flags_a_collision():
    s = sim()
    xs = []
    for _ in range(200):
        r = s.step((1.0, 0.0))
        xs.append(r.pose[0])
        if r.collision:
            break
    assert r.collision
    assert max(xs) <= 10.0 - 0.35 + 1e-9
    # within one sub-step of the wall: 0.1 m at 1 m/s (a sub-step is at most a quarter of the
    # footprint's side, 0.175 m); a footprint 2e-14 m short of the wall touches it
    assert max(xs) > 10.0 - 0.35 - 0.1 - 1e-9
    # Pressing on, it creeps up from a standstill and collides again, never through the wall.
    again = [s.step((1.0, 0.0)) for _ in range(5)]
    assert any(r.collision for r in again)
    assert max(r.pose[0] for r in again) <= 10.0 - 0.35 + 1e-9


def test_people_walk_their_paths_and_wait_for_the_robot():
    text = BOX + "people:\n  - {path: [[4, 5], [4, 1]], speed: 0.5, radius: 0.25, loop: false}\n"
    s = sim(text)
    s.reset(pose=(8.0, 3.0, 0.0))
    for _ in range(20):
        s.step((0.0, 0.0))
    np.testing.assert_allclose(s.circles()[0, :2], [4.0, 4.0], atol=1e-9)  # 2 s at 0.5 m/s
    s.reset(pose=(4.0, 2.0, 0.0))  # the robot stands on the person's path
    for _ in range(100):
        s.step((0.0, 0.0))
    cx, cy, r = s.circles()[0]
    assert s.footprint.distance_to(s.pose, cx, cy) > r
    assert cy == pytest.approx(2.0 + 0.35 + 0.25, abs=0.06)


def test_a_person_who_may_sidestep_walks_round_the_robot():
    person = "people:\n  - {path: [[9, 3], [1, 3]], speed: 0.8, loop: false, sidestep: 0.8}\n"
    s = sim(BOX + person)
    s.reset(pose=(5.0, 3.0, 0.0))  # the robot stands on the person's path
    least, widest = np.inf, 0.0
    for _ in range(150):
        s.step((0.0, 0.0))
        cx, cy, r = s.circles()[0]
        least = min(least, float(s.footprint.distance_to(s.pose, cx, cy)) - r)
        widest = max(widest, abs(cy - 3.0))
    assert cx == pytest.approx(1.0, abs=0.1)  # past the robot, at the end of the path
    assert cy == pytest.approx(3.0, abs=1e-9)  # and back on it
    assert least > 0.05 - 1e-9  # never closer than a person lets themselves come
    # It stepped aside by at least what it takes (half the footprint, its radius, 5 cm) and
    # never by more than its sidestep.
    assert 0.35 + 0.25 + 0.05 <= widest <= 0.8 + 1e-9
    sidestep = person.replace("sidestep: 0.8", "sidestep: -1")
    with pytest.raises(WorldError, match="sidestep"):
        parse_world(BOX + sidestep, "box.yaml")


def test_walking_into_a_person_is_a_collision():
    text = BOX + "people:\n  - {path: [[6, 1.5]], speed: 0.5, radius: 0.3}\n"
    s = sim(text)
    assert any(s.step((1.0, 0.0)).collision for _ in range(60))
    assert s.pose[0] <= 6.0 - 0.3 - 0.35 + 1e-9


@pytest.mark.parametrize("command", [(0.5, 0.0), (0.5, 0.5)])
def test_noise_free_odometry_follows_the_true_pose(command):
    s = sim(limits=Limits(accel=100.0, alpha=100.0))
    s.reset(pose=(5.0, 3.0, 0.0))
    for _ in range(40):
        r = s.step(command)
    assert not r.collision
    np.testing.assert_allclose(r.odometry, r.pose, atol=1e-9)
    if command[1]:  # a circle of radius v / omega = 1 m around (5, 4)
        assert math.hypot(r.pose[0] - 5.0, r.pose[1] - 4.0) == pytest.approx(1.0, abs=1e-9)
    else:
        np.testing.assert_allclose(r.pose, [7.0, 3.0, 0.0], atol=1e-9)


def test_dead_reckoning_drifts_with_encoder_noise():
    s = sim(encoder_noise=0.05)
    s.reset(pose=(1.0, 3.0, 0.0))
    errors = []
    for _ in range(150):
        r = s.step((0.5, 0.0))
        errors.append(np.hypot(*(r.odometry[:2] - r.pose[:2])))
    assert 0 < np.mean(errors[:20]) < np.mean(errors[100:]) < 0.5


def test_limits_clip_speed_and_acceleration():
    s = sim()
    s.reset(pose=(2.0, 3.0, 0.0))
    r = s.step((5.0, 9.0))
    np.testing.assert_allclose(s.velocity, [0.1, 0.0, 0.2 * math.pi])  # 1 m/s^2, 2 pi rad/s^2
    for _ in range(20):
        s.step((5.0, 9.0))
    np.testing.assert_allclose(s.velocity, [1.0, 0.0, math.pi / 2])
    assert r.velocity.shape == (3,)
    with pytest.raises(ValueError, match="command must be finite"):
        s.step((np.nan, 0.0))
    with pytest.raises(ValueError, match="dt must be"):
        s.step((0.1, 0.0), dt=0.0)


def test_same_seed_same_run():
    a, b = (Simulator(parse_world(BOX), seed=3) for _ in range(2))
    for _ in range(30):
        ra, rb = a.step((0.3, 0.1)), b.step((0.3, 0.1))
    np.testing.assert_array_equal(ra.scan, rb.scan)
    np.testing.assert_array_equal(ra.odometry, rb.odometry)


def test_the_dynamic_base_servos_to_the_command_and_its_tyres_slip():
    s = sim(dynamics=True)
    s.reset(pose=(2.0, 3.0, 0.0))
    s.step((0.5, 0.0))
    # the servo asks for 1 m/s^2 at most; on slipping tyres the plant is not quite the model
    assert 0.08 < s.velocity[0] < 0.12
    for _ in range(39):
        r = s.step((0.5, 0.3))
    # steady: the commanded body velocity, on a circle of radius v / omega
    np.testing.assert_allclose(s.velocity, [0.5, 0.0, 0.3], atol=2e-3)
    # dead reckoning by eq. 5.16 parts from the truth by the tyres' slip: cornering takes
    # m v omega = 37.5 N, a slip of 2 mm/s at 5000 N s/m, an error of omega of 0.006 rad/s
    gap = np.hypot(*(r.odometry[:2] - r.pose[:2]))
    assert 1e-3 < gap < 0.1
    stiff = sim(dynamics=True, tyre=1e5)
    stiff.reset(pose=(2.0, 3.0, 0.0))
    for _ in range(40):
        rs = stiff.step((0.5, 0.0) if _ == 0 else (0.5, 0.3))
    assert np.hypot(*(rs.odometry[:2] - rs.pose[:2])) < gap


def test_the_dynamic_base_stops_at_a_wall_and_needs_inertias():
    s = sim(dynamics=True)
    assert any(s.step((1.0, 0.0)).collision for _ in range(200))
    assert s.pose[0] <= 10.0 - 0.35 + 1e-9 and np.all(s.velocity == 0)
    with pytest.raises(ValueError, match="no base inertias"):
        Simulator(parse_world(BOX), robot=RobotSpec.jackal(), dynamics=True)


def test_the_robot_description_carries_the_upper_body():
    body = RobotSpec.dav().upper_body()
    assert body.n == 20 and body.tree.joints[:2] == ("torso_roll", "torso_pitch")
    # torso 8 + 12, arms 2 x 9.3, neck and eye tilt 4.1 kg (the data file)
    assert sum(k.mass for k in body.links) == pytest.approx(42.7)
    with pytest.raises(ValueError, match="'jackal' has no arms"):
        RobotSpec.jackal().upper_body()


def scans(world, cell=None, *, beam_by_beam=False, n=40):
    """Scans of ``world`` from ``n`` random poses among its segments, with the people, at the
    index pitch ``cell`` (default the simulator's). A scan of one beam goes through the grid
    (a scan goes segment by segment only with 2 beams or more a segment, dav_core::geometry)."""
    s = Simulator(world, seed=0)
    segs = np.ascontiguousarray(world.segments(unknown=True))
    index = _core.SegmentIndexCore(segs, cell or index_cell(len(segs), world.size))
    rng = np.random.default_rng(0)
    lo, hi = segs[:, :2].min(0), segs[:, :2].max(0)
    poses = np.column_stack([rng.uniform(lo, hi, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    bearings, circles = s.laser.bearings, s.circles()
    groups = [bearings[i : i + 1] for i in range(len(bearings))] if beam_by_beam else [bearings]
    return np.array(
        [np.concatenate([index.scan(tuple(p), b, 50.0, circles) for b in groups]) for p in poses]
    )


@pytest.mark.parametrize("name", ["barn-000", "crowd", "msu-floor2"])
def test_the_index_pitch_changes_no_range(name):
    world = barn_world(0) if name.startswith("barn") else load_world(name)
    segs = world.segments(unknown=True)
    assert 0.5 <= index_cell(len(segs), world.size) <= 2.0
    want = scans(world, beam_by_beam=True)
    for cell in (0.37, 1.0, 3.1):
        got = scans(world, cell, beam_by_beam=True)
        np.testing.assert_array_equal(got, want, err_msg=f"pitch {cell}")


@pytest.mark.parametrize("name", ["crowd", "msu-floor3", "unknown-obstacles", "scenarios-16"])
def test_a_scan_segment_by_segment_gives_the_grid_s_ranges_to_the_bit(name):
    world = load_world(name)
    assert len(world.segments(unknown=True)) <= 361 / 2, "the whole scan must go by segment"
    by_segment, by_beam = scans(world), scans(world, beam_by_beam=True)
    np.testing.assert_array_equal(by_segment.view(np.int64), by_beam.view(np.int64))
    assert (by_segment < 50.0).mean() > 0.5, "most beams must meet something"
