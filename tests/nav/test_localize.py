"""The Kalman filter keeps the pose error bounded where dead reckoning drifts."""

import math

import numpy as np
import pytest

from dav.nav.localize import Noise, PoseFilter
from dav.world import parse_world
from dav.world.beacons import observe_beacons
from dav.world.laser import Laser
from dav.world.robot import Limits, RobotSpec
from dav.world.sim import Simulator

HALL = """\
name: hall
size: [20.0, 14.0]
walls: [[[0, 0], [20, 0], [20, 14], [0, 14], [0, 0]]]
landmarks: [[0, 0], [10, 0], [20, 0], [20, 7], [20, 14], [10, 14], [0, 14], [0, 7]]
start: [4.0, 3.0, 0.0]
"""


def test_beacons_are_seen_in_range_and_view_only():
    sim = Simulator(
        parse_world(HALL), robot=RobotSpec.dav().with_(laser=Laser(noise_sd=0.0)), seed=0
    )
    obs = observe_beacons(sim, sigma_range=0.0, sigma_bearing=0.0)
    # Facing +x from (4, 3): (10, 0), (20, 0), (20, 7), (20, 14), (10, 14) are in front.
    want = sorted(
        math.hypot(mx - 4, my - 3) for mx, my in [(10, 0), (20, 0), (20, 7), (20, 14), (10, 14)]
    )
    assert sorted(obs[:, 0]) == pytest.approx(want)


def test_filter_error_stays_bounded_while_odometry_drifts():
    world = parse_world(HALL)
    sim = Simulator(
        world,
        encoder_noise=0.2,
        robot=RobotSpec.dav().with_(
            laser=Laser(noise_sd=0.0), limits=Limits(accel=5.0, alpha=10.0)
        ),
        seed=4,
    )
    ekf = PoseFilter(world.start, world.landmarks, Noise(velocity=0.1, turn=0.1))
    odo_errors, ekf_errors = [], []
    for i in range(1200):  # two minutes on a circle of radius 2 m around (4, 5)
        r = sim.step((0.6, 0.3))
        ekf.predict(r.velocity, 0.1)
        if i % 3 == 0:
            ekf.update(observe_beacons(sim))
        odo_errors.append(math.hypot(*(r.odometry[:2] - r.pose[:2])))
        ekf_errors.append(ekf.error(r.pose))
    assert not r.collision
    assert max(ekf_errors[100:]) < 0.3
    assert np.mean(ekf_errors[600:]) < 0.5 * np.mean(odo_errors[600:])


def test_bad_pose_is_named():
    with pytest.raises(ValueError, match="pose must be finite"):
        PoseFilter([0.0, np.nan, 0.0], np.zeros((1, 2)))
