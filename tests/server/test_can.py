"""The CAN side: the DBC layout, the bus timing model, the ACUs' servo on the body model,
and the gateway between UDP and python-can's virtual buses."""

import socket
import time

import can
import numpy as np
import pytest

from dav.body import model
from dav.server.can.acu import BANDWIDTH, BodyPlant, SimulatedAcu
from dav.server.can.bus import BusTiming, CanNetwork, frame_bits
from dav.server.can.gateway import Gateway
from dav.server.can.joints import JointGroup
from dav.server.can.layout import POSITION, layout
from dav.server.protocol import CanFrame, Header, Type, pack, pack_frames, unpack, unpack_frames


def test_the_buses_and_acus_are_the_thesis_s():
    acus = layout().acus
    buses = {b: sorted(a for a, acu in acus.items() if acu.bus == b) for b in range(4)}
    assert buses == {
        0: ["R_ArmCB", "R_ChestCB", "R_HandCB", "TorsoCB"],
        1: ["L_ArmCB", "L_ChestCB", "L_HandCB"],
        2: ["HeadCB", "NeckCB"],
        3: ["L_BaseCB", "R_BaseCB"],
    }
    assert acus["HeadCB"].joints == ("eye_tilt", "eye_pan_left", "eye_pan_right", "mouth", "brows")
    assert acus["L_ChestCB"].joints == ("left_arm_2", "left_arm_3", "left_arm_4")
    every = [j for a in acus.values() for j in a.joints]
    assert sorted(every) == sorted(model.joints())  # each of the 42 joints in one ACU
    assert layout().bitrate == 1_000_000


def test_a_setpoint_encodes_as_the_dbc_says():
    m = layout().setpoint["torso_roll"]
    assert m.frame_id == 0x100 + list(model.joints()).index("torso_roll")
    data = m.encode({"Position": 0.5, "Velocity": -1.0, "Mode": POSITION})
    # 0.5 rad / 1e-6 = 500000 = 0x0007A120; -1 rad/s / 1e-3 = -1000 = 0xFC18; mode 1
    assert data == bytes([0x20, 0xA1, 0x07, 0x00, 0x18, 0xFC, 0x01, 0x00])
    back = layout().feedback["torso_roll"].decode(bytes([0x20, 0xA1, 0x07, 0x00, 0x18, 0xFC,
                                                         0xE8, 0x03]))  # fmt: skip
    assert back == {"Position": 0.5, "Velocity": -1.0, "Current": 1.0}


def test_frame_lengths_and_bus_time_follow_the_bit_rate():
    assert frame_bits(8) == 135 and frame_bits(0) == 55  # worst-case stuffed, standard id
    assert frame_bits(8, extended=True) == 160
    t = BusTiming(1_000_000)
    first = t.send(8, now=10.0)
    second = t.send(8, now=10.0)  # submitted together: waits for the first
    assert first == pytest.approx(135e-6) and second == pytest.approx(270e-6)
    assert t.load(now=10.5) == pytest.approx(2 * 135 / 1e6)  # busy 270 us of the last second
    assert t.send(8, now=12.0) == pytest.approx(135e-6)  # the bus was free again
    assert t.load(now=12.0) == pytest.approx(135 / 1e6)  # the first two are out of the window


def test_an_acu_holds_its_joints_where_plain_pd_must():
    """At rest under eq. 2.32, Kp (q_d - q) = g(q): plain PD holds the arm off its setpoint by
    exactly the gravity torque over the gain; the joints without gravity reach it."""
    network = CanNetwork()
    plant = BodyPlant()
    acus = [SimulatedAcu(a, network, plant) for a in layout().acus.values()]
    targets = {"right_arm_2": 0.4, "right_arm_4": -0.8, "torso_pitch": 0.2, "right_index": 1.0}
    for acu in acus[:-2]:  # every ACU but the base's: the targets, else hold at 0
        for joint in acu.acu.joints:
            m = layout().setpoint[joint]
            value = targets.get(joint, 0.0)
            data = m.encode({"Position": value, "Velocity": 0.0, "Mode": POSITION})
            acu.setpoint(can.Message(arbitration_id=m.frame_id, data=data, is_extended_id=False))
    for _ in range(4000):  # 4 s at 1 kHz
        plant.step()
    tree = model.dynamics("upper_body")
    t = plant.tree_joints
    g = tree.gravity_torques(plant.q[t])
    q_ref = np.zeros(len(plant.names))
    for joint, value in targets.items():
        q_ref[plant.index[joint]] = value
    error = plant.kp[t] * (q_ref[t] - plant.q[t]) - g
    assert np.abs(error).max() < 1e-3 * np.abs(g).max()
    assert np.abs(plant.qd).max() < 1e-3
    assert np.abs(q_ref[t] - plant.q[t]).max() > 1e-3  # gravity does pull the arm off
    # a finger's motor damps more than critically (B > 2 w J: Kd = 0), so its slow pole
    # Kp / B, 2 rad/s, leaves exp(-8) of the step after 4 s
    assert plant.q[plant.index["right_index"]] == pytest.approx(1.0, abs=1e-3)
    assert plant.kp[plant.index["right_index"]] == pytest.approx(plant.loose_inertia * BANDWIDTH**2)
    for a in acus:
        a.port.close()


def test_the_gateway_forwards_frames_both_ways_64_at_most():
    network = CanNetwork()
    gateway = Gateway(network, flush=0.002).start()
    listener = network.open(2)
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.settimeout(2.0)
            frames = [CanFrame(2, 0x123, bytes([k])) for k in range(64)]
            s.sendto(pack(Header(Type.CAN, 0, 1, 0), pack_frames(frames, listen=0b100)),
                     gateway.address)  # fmt: skip
            got = [listener.recv(1.0) for _ in range(64)]
            assert [m.data[0] for m in got] == list(range(64))
            for k in range(70):  # more than a datagram holds
                listener.send(can.Message(arbitration_id=0x300 + k, data=b"ab",
                                          is_extended_id=False))  # fmt: skip
            back = []
            while len(back) < 70:
                _, fs = unpack_frames(unpack(s.recv(65535))[1])
                assert len(fs) <= 64
                back += fs
        assert [f.id for f in back] == [0x300 + k for k in range(70)]
        assert all(f.bus == 2 and f.data == b"ab" for f in back)
        assert network.timing[2].frames == 64 + 70
    finally:
        listener.close()
        gateway.stop()


def test_a_joint_group_moves_its_joints_through_the_gateway_and_the_acus():
    network = CanNetwork()
    plant = BodyPlant()
    acus = [SimulatedAcu(a, network, plant, feedback_rate=200) for a in layout().acus.values()]
    gateway = Gateway(network, flush=0.002).start()
    head = JointGroup("head", acus=["NeckCB", "HeadCB"], gateway=gateway.address, rate=100)
    for part in (*acus, plant, head):
        part.start()
    try:
        target = np.array([0.1, -0.2, 0.3, 0.15, -0.3, 0.4, 0.2, 0.1])
        head.submit(target, 0.0)
        # The wait is in the plant's own time, which a loaded machine slows (periods slip rather
        # than burst): 8 s, the eyes' slow pole Kp / B (2 rad/s) leaving exp(-16) of the step.
        start, deadline = plant.time, time.monotonic() + 300.0
        while plant.time < start + 8.0 and time.monotonic() < deadline:
            state = head.data.read()
            if state is not None and np.abs(state.value[0, 3:] - target[3:]).max() < 1e-3:
                break
            time.sleep(0.05)
        q = head.data.read().value[0]
    finally:
        for part in (head, plant, *acus):
            part.stop()
        gateway.stop()
    assert head.joints[:3] == ["neck_roll", "neck_pitch", "neck_yaw"]
    np.testing.assert_allclose(q[3:], target[3:], atol=1e-3)  # the eyes, mouth, brows
    np.testing.assert_allclose(q[:3], target[:3], atol=0.05)  # the neck, against gravity
    assert head.fed > 0 and network.timing[2].frames > 100
