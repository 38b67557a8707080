"""The Foxglove live view, read by a client of Foxglove's WebSocket protocol: the channels
are advertised in Foxglove's schemas and their messages decode to what was published."""

import base64
import json
import struct
import threading

import numpy as np
import pytest
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory
from websockets.sync.client import connect

from dav.server import Client, Mode
from dav.server.liveview import LiveView, relay


class FoxgloveClient:
    """The few messages of the Foxglove WebSocket protocol a viewer needs."""

    def __init__(self, port: int):
        self.connection = connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"])
        self.channels: dict[str, dict] = {}
        self.subscribed: dict[int, str] = {}

    def __enter__(self):
        self.ws = self.connection.__enter__()
        return self

    def __exit__(self, *exc):
        self.connection.__exit__(*exc)

    def advertised(self, topics: set[str]) -> None:
        while not topics <= set(self.channels):
            message = self.ws.recv(timeout=5)
            if isinstance(message, str) and json.loads(message)["op"] == "advertise":
                for c in json.loads(message)["channels"]:
                    self.channels[c["topic"]] = c

    def subscribe(self, topics: list[str]) -> None:
        subs = [{"id": k, "channelId": self.channels[t]["id"]} for k, t in enumerate(topics)]
        self.subscribed = {k: t for k, t in enumerate(topics)}
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def decoded(self, topic: str):
        c = self.channels[topic]
        schema = Schema(id=c["id"], name=c["schemaName"], encoding=c["schemaEncoding"],
                        data=base64.b64decode(c["schema"]))  # fmt: skip
        decode = DecoderFactory().decoder_for(c["encoding"], schema)
        while True:
            message = self.ws.recv(timeout=5)
            if isinstance(message, bytes) and message[0] == 0x01:  # opcode: message data
                (sub,) = struct.unpack_from("<I", message, 1)
                if self.subscribed.get(sub) == topic:
                    return decode(message[13:])


def publishing(live, every, stop):
    def run():
        while not stop.wait(0.02):
            every()

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def test_the_stream_carries_foxglove_schemas_that_decode_to_what_was_sent():
    stop = threading.Event()
    with LiveView(port=0) as live:
        ranges = [1.5, 2.25, 0.5]

        def every():
            live.scan(3.0, ranges, (-1.0, 1.0))
            live.pose(3.0, (4.0, -2.0, np.pi))
            live.joints(3.0, ["neck_yaw"], np.array([[0.3], [0.0], [0.1]]))

        thread = publishing(live, every, stop)
        with FoxgloveClient(live.port) as fox:
            fox.advertised({"/scan", "/tf", "/joints", "/path", "/world"})
            names = {t: c["schemaName"] for t, c in fox.channels.items()}
            fox.subscribe(["/scan", "/tf", "/joints"])
            scan, tf, joints = fox.decoded("/scan"), fox.decoded("/tf"), fox.decoded("/joints")
        stop.set()
        thread.join()
    assert names["/scan"] == "foxglove.LaserScan" and names["/tf"] == "foxglove.FrameTransform"
    assert names["/path"] == names["/world"] == "foxglove.SceneUpdate"
    assert names["/joints"] == "foxglove.JointStates"
    assert list(scan.ranges) == ranges and scan.frame_id == "base_link"
    assert (scan.start_angle, scan.end_angle, scan.timestamp.seconds) == (-1.0, 1.0, 3)
    assert (tf.parent_frame_id, tf.child_frame_id) == ("world", "base_link")
    assert (tf.translation.x, tf.translation.y) == (4.0, -2.0)
    assert (tf.rotation.z, tf.rotation.w) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert joints.joints[0].name == "neck_yaw" and joints.joints[0].position == 0.3


def test_relay_shows_the_servers_laser_and_pose(serve):
    system = serve()
    with LiveView(port=0) as live, Client(system.address, mode=Mode.NEW, rate=20) as c:
        done = []
        t = threading.Thread(target=lambda: done.append(relay(c, live, seconds=3.0)))
        t.start()
        with FoxgloveClient(live.port) as fox:
            fox.advertised({"/scan", "/tf"})
            fox.subscribe(["/scan", "/tf"])
            scan, tf = fox.decoded("/scan"), fox.decoded("/tf")
        t.join()
    assert len(scan.ranges) == 361 and min(scan.ranges) > 0
    start = system.robot.world.start
    assert (tf.translation.x, tf.translation.y) == pytest.approx(start[:2], abs=0.01)
    assert done[0] > 10
