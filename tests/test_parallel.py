"""The same trials give the same results whichever executor runs them."""

import math

import pytest

from dav.experiments.parallel import map_runs


def trial(seed: int) -> float:
    """A small seeded simulation: where the robot is after 3 s of a seeded command."""
    import numpy as np

    from dav.world import parse_world
    from dav.world.sim import Simulator

    world = parse_world(
        "name: box\nsize: [10.0, 6.0]\n"
        "walls: [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]]\n"
        "start: [2.0, 3.0, 0.0]\n"
    )
    sim = Simulator(world, seed=seed)
    rng = np.random.default_rng(seed)
    command = (rng.uniform(0.2, 0.8), rng.uniform(-0.5, 0.5))
    for _ in range(30):
        r = sim.step(command)
    return float(r.odometry[0] + 10 * r.odometry[1] + math.sin(r.scan[180]))


JOBS = list(range(6))


def test_workers_and_serial_agree():
    serial = list(map_runs(trial, JOBS, workers=1))
    assert len(set(serial)) == len(JOBS)  # the seeds matter
    assert list(map_runs(trial, JOBS, workers=2)) == serial


def test_a_local_ray_instance_agrees():
    pytest.importorskip("ray")
    serial = list(map_runs(trial, JOBS, workers=1))
    assert list(map_runs(trial, JOBS, workers=2, ray_address="local")) == serial
