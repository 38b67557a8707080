"""Teaching sessions recorded sample by sample to MCAP, and brains retrained from them.

An MCAP file (the log format of Foxglove and ROS 2) with JSON messages on two channels:

* ``/dav/sample``: an imposed action the brain learned: ``t`` (simulated seconds), ``ranges``
  (the raw laser scan, metres), ``velocity`` (v, omega), ``heading`` (rad, robot frame, as the
  context carried it), ``action`` (v, omega) and ``source`` (person | teacher);
* ``/dav/reward``: a reward the value system received: ``t``, ``r`` and the same ``ranges``,
  ``velocity``, ``heading`` of the context it was given in.

The raw scan is kept, not the post-attentional one, so that a recording can teach a brain
with any attention threshold.

Messages are written unchunked and flushed at every autosave, so a crash leaves a file whose
complete records :func:`read` still returns. Replaying the samples in order into a fresh
brain (:func:`replay`) rebuilds the same tree.
"""

from __future__ import annotations

import json
import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from dav import __version__
from dav.nav.navigator import Brain

SAMPLE, REWARD = "/dav/sample", "/dav/reward"
_MAGIC = b"\x89MCAP0\r\n"
_SCHEMAS = {
    SAMPLE: ["t", "ranges", "velocity", "heading", "action", "source"],
    REWARD: ["t", "r", "ranges", "velocity", "heading"],
}


@dataclass(frozen=True)
class Event:
    topic: str  # SAMPLE or REWARD
    data: dict


class Recorder:
    """Appends a session's samples and rewards to an MCAP file."""

    def __init__(self, path: str | os.PathLike[str], metadata: dict[str, str] | None = None):
        self.path = os.fspath(path)
        self._file = open(self.path, "wb")  # noqa: SIM115 -- closed by close()
        self._writer = Writer(self._file, use_chunking=False, compression=CompressionType.NONE)
        self._writer.start(profile="", library=f"dav {__version__}")
        self._writer.add_metadata("dav", {"dav_version": __version__} | (metadata or {}))
        self._channels = {}
        for topic, fields in _SCHEMAS.items():
            schema = {"type": "object", "required": fields}
            sid = self._writer.register_schema(topic, "jsonschema", json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", sid)
        self.counts = {SAMPLE: 0, REWARD: 0}

    def _write(self, topic: str, t: float, data: dict) -> None:
        stamp = int(round(t * 1e9))
        payload = json.dumps(data, separators=(",", ":")).encode()
        self._writer.add_message(self._channels[topic], stamp, payload, stamp, self.counts[topic])
        self.counts[topic] += 1

    @staticmethod
    def _context(ranges, velocity, heading) -> dict:
        return {
            "ranges": np.asarray(ranges, dtype=np.float64).tolist(),  # exact: json writes repr
            "velocity": [float(v) for v in velocity],
            "heading": float(heading),
        }

    def sample(self, t, ranges, velocity, heading, action, source: str) -> None:
        data = {"t": float(t)} | self._context(ranges, velocity, heading)
        self._write(SAMPLE, t, data | {"action": [float(a) for a in action], "source": source})

    def reward(self, t, r, ranges, velocity, heading) -> None:
        context = self._context(ranges, velocity, heading)
        self._write(REWARD, t, {"t": float(t), "r": float(r)} | context)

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
    """The events of a recording in order (with ``metadata``, the metadata records too, as
    topic "metadata"); a file cut short by a crash yields what it holds."""
    topics: dict[int, str] = {}
    with open(path, "rb") as f:
        if f.read(len(_MAGIC)) != _MAGIC:
            raise ValueError(f"{path} is not an MCAP recording (bad magic bytes)")
        f.seek(0)
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                elif isinstance(record, Metadata) and metadata and record.name == "dav":
                    yield Event("metadata", dict(record.metadata))
                elif isinstance(record, Message) and topics.get(record.channel_id) in _SCHEMAS:
                    yield Event(topics[record.channel_id], json.loads(record.data))
        except (McapError, EOFError, ValueError, struct.error):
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
