"""Dav's four CAN buses as python-can buses, with their timing modelled from the bit rate.

The buses are python-can's virtual buses (in-process; python-can's "socketcan" interface on
vcan0-3 is the same API where the kernel offers it), so every participant uses a real CAN
API and a real ACU could take a simulated one's place. The virtual bus delivers at once;
the time a frame would take on a 1 Mbit/s wire, its wait for the bus, and the bus load are
computed for every frame sent (ISO 11898-1 frame lengths, worst-case bit stuffing).
"""

from __future__ import annotations

import threading
import time
import uuid
from collections import deque

import can


def frame_bits(dlc: int, extended: bool = False) -> int:
    """Bits on the wire of a data frame with ``dlc`` bytes, worst-case stuffed: 47 + 8 dlc
    (67 + 8 dlc with a 29-bit id) plus a stuff bit per 4 of the 34 + 8 dlc (54 + 8 dlc)
    bits from start of frame to CRC; an 8-byte standard frame is 135 bits."""
    fixed, stuffed = (67, 54) if extended else (47, 34)
    return fixed + 8 * dlc + (stuffed + 8 * dlc - 1) // 4


class BusTiming:
    """One bus's modelled timing: each frame waits for the bus to be free, then takes its
    bits' time; :meth:`load` is the share of the last ``window`` seconds the bus was busy."""

    def __init__(self, bitrate: int, window: float = 1.0):
        self.bitrate, self.window = bitrate, window
        self.busy_until = 0.0
        self.frames, self.bits, self.worst = 0, 0, 0.0  # frames, bits, longest latency (s)
        self.total_latency = 0.0
        self._recent: deque = deque()
        self._lock = threading.Lock()

    def send(self, dlc: int, extended: bool = False, now: float | None = None) -> float:
        """Accounts a frame submitted at ``now``; returns its latency (s) to the last bit."""
        now = time.monotonic() if now is None else now
        bits = frame_bits(dlc, extended)
        with self._lock:
            start = max(now, self.busy_until)
            self.busy_until = start + bits / self.bitrate
            latency = self.busy_until - now
            self.frames += 1
            self.bits += bits
            self.total_latency += latency
            self.worst = max(self.worst, latency)
            self._recent.append((now, bits))
            while self._recent and self._recent[0][0] < now - self.window:
                self._recent.popleft()
        return latency

    def load(self, now: float | None = None) -> float:
        now = time.monotonic() if now is None else now
        with self._lock:
            bits = sum(b for t, b in self._recent if t >= now - self.window)
        return bits / (self.bitrate * self.window)

    def summary(self) -> dict:
        mean = self.total_latency / self.frames if self.frames else 0.0
        return {"frames": self.frames, "load": self.load(), "mean_latency_s": mean,
                "worst_latency_s": self.worst}  # fmt: skip


class CanNetwork:
    """``buses`` CAN buses at ``bitrate``; :meth:`open` connects a participant to one."""

    def __init__(
        self,
        buses: int = 4,
        bitrate: int = 1_000_000,
        *,
        interface: str = "virtual",
        channels: list[str] | None = None,
    ):
        if channels is None:
            tag = uuid.uuid4().hex[:8]  # buses of two networks in one process never meet
            channels = [f"dav-{tag}-can{k}" for k in range(buses)]
        if len(channels) != buses:
            raise ValueError(f"{buses} buses need {buses} channels, got {channels}")
        self.interface, self.channels = interface, channels
        self.timing = [BusTiming(bitrate) for _ in range(buses)]

    def open(self, bus: int, ids: list[int] | None = None) -> Port:
        """A connection to bus ``bus`` receiving only the frame ``ids`` (all without)."""
        if not 0 <= bus < len(self.channels):
            raise ValueError(f"no CAN bus {bus}: buses 0-{len(self.channels) - 1}")
        filters = None if ids is None else [{"can_id": i, "can_mask": 0x7FF} for i in ids]
        return Port(self, bus, can.Bus(interface=self.interface, channel=self.channels[bus],
                                       can_filters=filters))  # fmt: skip


class Port:
    """One participant's connection to a bus; every frame sent is timed by the bus model."""

    def __init__(self, network: CanNetwork, bus: int, raw: can.BusABC):
        self.bus, self.raw, self.timing = bus, raw, network.timing[bus]

    def send(self, message: can.Message) -> None:
        self.timing.send(message.dlc, message.is_extended_id)
        self.raw.send(message)

    def recv(self, timeout: float) -> can.Message | None:
        return self.raw.recv(timeout)

    def close(self) -> None:
        self.raw.shutdown()
