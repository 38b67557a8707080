"""CANPC, the gateway between the main computer's UDP and the ACUs' CAN buses (thesis 2.6.1,
2.6.2): a CAN datagram (``Type.CAN``, up to 64 frames) is sent frame by frame onto the frames'
buses; the frames read from a bus are forwarded, up to 64 a datagram and at least every
``flush`` seconds, to every peer listening to that bus (a peer listens by naming the bus in
its datagrams' listen mask, and stops after ``timeout`` seconds of silence).
"""

from __future__ import annotations

import socket
import threading
import time
from collections import Counter

import can

from dav.net import is_loopback
from dav.server.can.bus import CanNetwork, Port
from dav.server.lifecycle import Running
from dav.server.protocol import (
    MAX_FRAMES,
    CanFrame,
    Header,
    ProtocolError,
    Type,
    datagrams,
    now_ns,
    pack,
    pack_frames,
    unpack,
    unpack_frames,
)


class Gateway(Running):
    def __init__(
        self,
        network: CanNetwork,
        *,
        bind: tuple[str, int] = ("127.0.0.1", 0),
        secret: bytes | None = None,
        flush: float = 0.005,
        timeout: float = 5.0,
    ):
        if not is_loopback(bind[0]) and not secret:
            raise ValueError(f"the gateway on {bind[0]} (beyond loopback) needs a shared secret")
        self.network, self.secret, self.flush, self.timeout = network, secret, flush, timeout
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self.sock.bind(bind)
        self.sock.settimeout(0.2)
        self.address = self.sock.getsockname()
        self.ports = [network.open(k) for k in range(len(network.channels))]
        self.listeners: dict[tuple, tuple[int, float]] = {}  # peer -> (bus mask, last heard)
        self.stats: Counter = Counter()
        self.seq = 0
        self._lock = threading.Lock()
        self._running = threading.Event()
        self._threads: list[threading.Thread] = []

    def start(self) -> Gateway:
        self._running.set()
        targets = [(self._from_udp, ())] + [(self._from_bus, (p,)) for p in self.ports]
        for k, (target, args) in enumerate(targets):
            t = threading.Thread(target=target, args=args, name=f"canpc-{k}", daemon=True)
            t.start()
            self._threads.append(t)
        return self

    def stop(self) -> None:
        self._running.clear()
        for t in self._threads:
            t.join(timeout=2.0)
        for p in self.ports:
            p.close()
        self.sock.close()

    def _from_udp(self) -> None:
        for datagram, peer in datagrams(self.sock, self._running):
            try:
                header, payload = unpack(datagram, self.secret)
                if header.type != Type.CAN:
                    raise ProtocolError(f"the gateway takes CAN datagrams, not type {header.type}")
                listen, frames = unpack_frames(payload)
                for f in frames:
                    if not 0 <= f.bus < len(self.ports):
                        raise ProtocolError(f"no CAN bus {f.bus}")
            except ProtocolError:
                self.stats["malformed"] += 1
                continue
            with self._lock:
                mask = listen | sum(1 << b for b in {f.bus for f in frames})
                old = self.listeners.get(peer, (0, 0.0))[0]
                self.listeners[peer] = (old | mask, time.monotonic())
            for f in frames:
                message = can.Message(arbitration_id=f.id, data=f.data, is_extended_id=f.extended)
                self.ports[f.bus].send(message)
            self.stats["to_can"] += len(frames)

    def _from_bus(self, port: Port) -> None:
        batch: list[CanFrame] = []
        first = 0.0
        while self._running.is_set():
            wait = self.flush if not batch else max(0.0, first + self.flush - time.monotonic())
            message = port.recv(timeout=wait)
            if message is not None:
                if not batch:
                    first = time.monotonic()
                frame = bytes(message.data)
                batch.append(CanFrame(port.bus, message.arbitration_id, frame,
                                      message.is_extended_id))  # fmt: skip
            full = len(batch) == MAX_FRAMES
            if batch and (full or time.monotonic() >= first + self.flush):
                self._forward(port.bus, batch)
                batch = []

    def _forward(self, bus: int, frames: list[CanFrame]) -> None:
        now = time.monotonic()
        with self._lock:
            for peer, (_, heard) in list(self.listeners.items()):
                if now - heard > self.timeout:
                    del self.listeners[peer]
            peers = [p for p, (mask, _) in self.listeners.items() if mask >> bus & 1]
            self.seq += 1
            seq = self.seq
        datagram = pack(Header(Type.CAN, 0, seq, now_ns()), pack_frames(frames), self.secret)
        for peer in peers:
            try:
                self.sock.sendto(datagram, peer)
            except OSError:
                self.stats["send_failures"] += 1
        self.stats["from_can"] += len(frames)
