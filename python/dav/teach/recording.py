"""Teaching sessions recorded sample by sample to MCAP, and brains retrained from them.

An MCAP file (the log format of Foxglove and ROS 2) that Foxglove opens as it opens a robot's
log: the scans are ``foxglove.LaserScan`` messages and the robot's pose a
``foxglove.FrameTransform`` (Foxglove's well-known schemas, protobuf-encoded by foxglove-sdk),
so the 3D panel shows the laser around the robot in the world. Each event is a scan on
``/dav/scan``, the pose on ``/tf`` (world -> base_link) and then, at the same time stamp, a
JSON message:

* ``/dav/sample``: an imposed action the brain learned: ``t`` (simulated seconds),
  ``velocity`` (v, omega), ``heading`` (rad, robot frame, as the context carried it),
  ``action`` (v, omega) and ``source`` (person | teacher);
* ``/dav/reward``: a reward the value system received: ``t``, ``r`` and the ``velocity`` and
  ``heading`` of the context it was given in.

The raw scan is kept, not the post-attentional one, so that a recording can teach a brain
with any attention threshold. Recordings of format 1 (the scan inside the JSON as
``ranges``) are read as before.

Messages are written unchunked and flushed at every autosave, so a crash leaves a file whose
complete records :func:`read` still returns. Replaying the samples in order into a fresh
brain (:func:`replay`) rebuilds the same tree.
"""

from __future__ import annotations

import json
import math
import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from foxglove.messages import FrameTransform, LaserScan
from google.protobuf.message import DecodeError
from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from mcap_protobuf.decoder import DecoderFactory

from dav import __version__
from dav.nav.navigator import Brain
from dav.server.schemas import frame_transform, laser_scan

SAMPLE, REWARD, SCAN, TF = "/dav/sample", "/dav/reward", "/dav/scan", "/tf"
FORMAT = "2"
_MAGIC = b"\x89MCAP0\r\n"
_SCHEMAS = {
    SAMPLE: ["t", "velocity", "heading", "action", "source"],
    REWARD: ["t", "r", "velocity", "heading"],
}


@dataclass(frozen=True)
class Event:
    topic: str  # SAMPLE or REWARD
    data: dict


class Recorder:
    """Appends a session's samples and rewards to an MCAP file; ``angles`` are the laser's
    first and last bearings (rad)."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        metadata: dict[str, str] | None = None,
        *,
        angles: tuple[float, float] = (-math.pi / 2, math.pi / 2),
    ):
        self.path = os.fspath(path)
        self.angles = tuple(float(a) for a in angles)
        self._file = open(self.path, "wb")  # noqa: SIM115 -- closed by close()
        self._writer = Writer(self._file, use_chunking=False, compression=CompressionType.NONE)
        self._writer.start(profile="", library=f"dav {__version__}")
        info = {"dav_version": __version__, "format": FORMAT} | (metadata or {})
        self._writer.add_metadata("dav", info)
        self._channels = {}
        for topic, fields in _SCHEMAS.items():
            schema = {"type": "object", "required": fields}
            sid = self._writer.register_schema(topic, "jsonschema", json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", sid)
        for topic, message in ((SCAN, LaserScan), (TF, FrameTransform)):
            schema = message.get_schema()
            sid = self._writer.register_schema(schema.name, schema.encoding, schema.data)
            self._channels[topic] = self._writer.register_channel(topic, "protobuf", sid)
        self.counts = dict.fromkeys(self._channels, 0)

    def _write(self, topic: str, t: float, payload: bytes) -> None:
        stamp = int(round(t * 1e9))
        self._writer.add_message(self._channels[topic], stamp, payload, stamp, self.counts[topic])
        self.counts[topic] += 1

    def _event(self, topic: str, t: float, ranges, velocity, heading, pose, data: dict) -> None:
        """The scan, the pose (if known) and the event's JSON, all at time ``t``."""
        self._write(SCAN, t, laser_scan(t, ranges, self.angles).encode())
        if pose is not None:
            self._write(TF, t, frame_transform(t, pose).encode())
        context = {"velocity": [float(v) for v in velocity], "heading": float(heading)}
        payload = json.dumps({"t": float(t)} | data | context, separators=(",", ":")).encode()
        self._write(topic, t, payload)

    def sample(self, t, ranges, velocity, heading, action, source: str, pose=None) -> None:
        data = {"action": [float(a) for a in action], "source": source}
        self._event(SAMPLE, t, ranges, velocity, heading, pose, data)

    def reward(self, t, r, ranges, velocity, heading, pose=None) -> None:
        self._event(REWARD, t, ranges, velocity, heading, pose, {"r": float(r)})

    def flush(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        if not self._file.closed:
            self._writer.finish()
            self._file.close()


def info(path: str | os.PathLike[str]) -> dict[str, str]:
    """The session's metadata (dav_version, world, loop) written at the start of a recording."""
    for event in read(path, metadata=True):
        if event.topic == "metadata":
            return event.data
    return {}


def read(path: str | os.PathLike[str], metadata: bool = False) -> Iterator[Event]:
    """The events of a recording in order, each with the ``ranges`` of its scan (with
    ``metadata``, the metadata records too, as topic "metadata"); a file cut short by a crash
    yields what it holds."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    decoders: dict[int, object] = {}
    scan: tuple[int, list[float]] | None = None  # (log time, ranges) of the last scan
    with open(path, "rb") as f:
        if f.read(len(_MAGIC)) != _MAGIC:
            raise ValueError(f"{path} is not an MCAP recording (bad magic bytes)")
        f.seek(0)
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Metadata) and metadata and record.name == "dav":
                    yield Event("metadata", dict(record.metadata))
                elif isinstance(record, Message) and record.channel_id in channels:
                    channel = channels[record.channel_id]
                    if channel.topic == SCAN:
                        if record.channel_id not in decoders:
                            schema = schemas[channel.schema_id]
                            decoders[record.channel_id] = DecoderFactory().decoder_for(
                                channel.message_encoding, schema
                            )
                        message = decoders[record.channel_id](record.data)
                        scan = (record.log_time, list(message.ranges))
                    elif channel.topic in _SCHEMAS:
                        data = json.loads(record.data)
                        if "ranges" not in data:  # format 2: the scan logged with it
                            if scan is None or scan[0] != record.log_time:
                                continue
                            data["ranges"] = scan[1]
                        yield Event(channel.topic, data)
        except (McapError, EOFError, ValueError, struct.error, DecodeError):
            return  # cut short by a crash: the complete records were all yielded


def replay(path: str | os.PathLike[str], brain: Brain | None = None) -> Brain:
    """Teaches ``brain`` (default: an empty teaching brain like the session's) every sample of
    a recording, and gives its value system the rewards at the contexts they were given in;
    returns it."""
    if brain is None:
        brain = Brain.for_teaching(info(path).get("loop") == "1")
    n = 0
    for event in read(path):
        d = event.data
        ranges, v, heading = np.asarray(d["ranges"]), d["velocity"], d["heading"]
        if event.topic == SAMPLE:
            brain.learn_one(ranges, v, heading, d["action"])
            n += 1
        elif brain.samples:
            brain.decide(brain.features(ranges, v, heading)[0])
            brain.reward(d["r"])
    if n == 0:
        raise ValueError(f"{path} holds no samples to learn from")
    return brain
