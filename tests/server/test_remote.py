"""Driving the server's robot through the simulator's interface: lock-stepped, an episode
through the server is the in-process episode, bit for bit."""

import numpy as np
import pytest

from dav.nav import presets
from dav.nav.drive import drive
from dav.server import Client, Mode
from dav.server.remote import RemoteSimulator
from dav.world.load import load_world
from dav.world.sim import Simulator


def taught_run(sim, world):
    return drive(
        sim,
        presets.goal_brain(),
        seconds=8.0,
        goal=world.goals["corner1"],
        planner=presets.planner(world),
        teacher=presets.goal_teacher(),
    )


def test_a_taught_episode_through_the_server_equals_the_in_process_one(serve):
    world = load_world("msu-floor2")
    local = taught_run(Simulator(world, seed=3), world)
    system = serve(lockstep=True, seed=3)
    with Client(system.address, mode=Mode.PULL) as c:
        remote = taught_run(RemoteSimulator(c, world), world)
    assert local.imposed >= 1 and local.path_length > 5  # taught, then driven by the brain
    np.testing.assert_array_equal(remote.trajectory, local.trajectory)
    assert remote.summary() == local.summary()


def test_reset_puts_the_robot_back_through_the_ground_truth(serve):
    world = load_world("msu-floor2")
    with Client(serve(lockstep=True).address, mode=Mode.PULL) as c:
        sim = RemoteSimulator(c, world)
        for _ in range(5):
            sim.step([0.5, 0.0])
        assert sim.last.pose[0] > world.start[0] + 0.1
        back = sim.reset()
    np.testing.assert_allclose(back.pose, world.start)
    assert back.time == 0.0


def test_a_remote_simulator_refuses_another_world_and_push_modes(serve):
    address = serve().address
    with Client(address, mode=Mode.PULL) as c:
        with pytest.raises(ValueError, match="simulates 'msu-floor2', not 'msu-floor3'"):
            RemoteSimulator(c, load_world("msu-floor3"))
    with Client(address) as c:
        with pytest.raises(ValueError, match="PULL mode"):
            RemoteSimulator(c, load_world("msu-floor2"))


def test_a_teaching_session_teaches_the_servers_robot(serve, tmp_path):
    from dav.teach.session import Session

    world = load_world("msu-floor2")
    with Client(serve(lockstep=True).address, mode=Mode.PULL) as c:
        session = Session("msu-floor2", folder=tmp_path, sim=RemoteSimulator(c, world))
        try:
            for _ in range(40):
                session.cycle()
            learned, moved = session.brain.samples, session.sim.last.pose[0] - world.start[0]
            session.reset()
            back = session.sim.last.pose
        finally:
            session.close()
    assert learned > 0 and moved > 0.5  # the teacher taught, the robot drove
    np.testing.assert_allclose(back, world.start)
    assert session.recording.stat().st_size > 1000  # recorded as in-process


def test_the_ground_truth_carries_the_walking_people(serve):
    world = load_world("crowd")
    local = Simulator(world, seed=2)
    with Client(serve(lockstep=True, name="crowd", seed=2).address, mode=Mode.PULL) as c:
        sim = RemoteSimulator(c, world)
        for _ in range(5):
            local.step([0.3, 0.0])
            sim.step([0.3, 0.0])
        assert len(sim.circles()) == len(world.people) > 0
        np.testing.assert_array_equal(sim.circles(), local.circles())
