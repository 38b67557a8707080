"""The device server under load, against issue 15's targets: 50 clients each subscribed to
the laser and the base at 10 Hz (every client must receive >= 99 % of the packets sent to it,
delay from a device's update to the client's receipt p99 <= 5 ms on loopback), and commands
accepted from one writer (>= 10,000/s).

The server runs as `dav serve --config navigation` in a process of its own (real time); the
clients are raw protocol sockets in one selector loop here, so that the measured delay is
the server's and the network's, not 50 Python client threads': a datagram's receipt time is
the kernel's (SO_TIMESTAMPNS). A lost packet shows as a gap in the sequence numbers the
server gives a client's datagrams. "new" mode sends each device's update as it comes (a
device at most 10 times a second); "all" mode sends everything every 100 ms, so its delay
is up to a period and a device's period by design (the thesis's semantics).

    python bench/server.py [--clients 50] [--seconds 10]
"""

from __future__ import annotations

import argparse
import selectors
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from _report import report

from dav.server.client import parse_data
from dav.server.protocol import Header, Mode, Reader, Type, Writer, now_ns, pack, unpack

DAV = Path(sys.executable).with_name("dav")
SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)  # Linux


class Raw:
    """A bare protocol client: one socket, no threads."""

    def __init__(self, address, mode: Mode, rate: float = 10.0):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
        self.sock.connect(address)
        self.seq, self.id = 0, 0
        reply = self.ask(Type.HELLO, Writer().str("bench").u8(mode).f32(rate).done())
        r = Reader(reply)
        r.u32()  # the HELLO's sequence number
        self.id = r.u32()
        self.seqs: list[int] = []
        self.data = 0
        self.delays: list[float] = []  # s, device update -> receipt

    def send(self, kind: Type, payload: bytes = b"") -> int:
        self.seq += 1
        self.sock.send(pack(Header(kind, self.id, self.seq, now_ns()), payload))
        return self.seq

    def ask(self, kind: Type, payload: bytes = b"") -> bytes:
        seq = self.send(kind, payload)
        self.sock.settimeout(2.0)
        while True:
            h, p = unpack(self.sock.recv(65535))
            if h.type != Type.DATA and Reader(p).u32() == seq:
                if h.type == Type.ERROR:
                    raise RuntimeError(p[6:].decode(errors="replace"))
                return p

    def take(self) -> None:
        """Reads a datagram; its receipt time is the kernel's (SO_TIMESTAMPNS), so that the
        delay does not count the wait for this loop to come round to the socket."""
        datagram, ancillary, _, _ = self.sock.recvmsg(65535, 64)
        got = now_ns()
        for level, kind, data in ancillary:
            if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS:
                sec, nsec = struct.unpack("qq", data)
                got = sec * 10**9 + nsec
        h, p = unpack(datagram)
        self.seqs.append(h.seq)  # every datagram to this client, DATA or PONG, has the next
        if h.type == Type.DATA:
            self.data += 1
            self.delays += [(got - r.stamp) / 1e9 for r in parse_data(p, got)]


def wait_for_server(address, seconds: float = 20.0) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            Raw(address, Mode.PULL).sock.close()
            return
        except (TimeoutError, ConnectionRefusedError, OSError):
            time.sleep(0.2)
    raise SystemExit("the server did not start")


def subscribers(address, n: int, mode: Mode, seconds: float) -> dict:
    clients = [Raw(address, mode) for _ in range(n)]
    for c in clients:
        for device in ("laser", "base"):
            c.ask(Type.OPEN, Writer().str(device).u8(1).done())
        c.sock.setblocking(False)
    sel = selectors.DefaultSelector()
    for c in clients:
        sel.register(c.sock, selectors.EVENT_READ, c)
    end, last_ping = time.monotonic() + seconds, time.monotonic()
    while time.monotonic() < end:
        for key, _ in sel.select(timeout=0.05):
            try:
                key.data.take()
            except BlockingIOError:
                pass
        if time.monotonic() - last_ping > 1.0:  # keep-alive
            for c in clients:
                c.send(Type.PING)
            last_ping = time.monotonic()
    fractions = []
    for c in clients:
        fractions.append(len(set(c.seqs)) / (max(c.seqs) - min(c.seqs) + 1))
        c.sock.close()
    delays = np.concatenate([c.delays for c in clients]) * 1e3
    name = mode.name.lower()
    return {
        f"{name}: packets per client per s (mean)": float(
            np.mean([c.data for c in clients]) / seconds
        ),
        f"{name}: worst client's share of packets received": float(min(fractions)),
        f"{name}: delay p50 (ms)": float(np.percentile(delays, 50)),
        f"{name}: delay p99 (ms)": float(np.percentile(delays, 99)),
        f"{name}: delay max (ms)": float(delays.max()),
    }


def commands(address, seconds: float) -> dict:
    writer = Raw(address, Mode.PULL)
    writer.ask(Type.OPEN, Writer().str("base").u8(2).done())
    payload = Writer().str("base").array(np.array([0.1, 0.0])).done()
    t0, n = time.perf_counter(), 0
    while time.perf_counter() - t0 < seconds:  # one at a time, each acknowledged
        writer.ask(Type.COMMAND, payload)
        n += 1
    acked_rate = n / (time.perf_counter() - t0)
    writer.sock.setblocking(False)
    sent = acked = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:  # pipelined: up to 64 unanswered at a time
        while sent - acked < 64:
            writer.send(Type.COMMAND, payload)
            sent += 1
        try:
            while True:
                h, _ = unpack(writer.sock.recv(65535))
                acked += h.type == Type.OK
        except BlockingIOError:
            pass
    elapsed = time.perf_counter() - t0
    return {
        "commands accepted per s, each awaited": acked_rate,
        "commands accepted per s, pipelined (64 in flight)": acked / elapsed,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--port", type=int, default=6780)
    ap.add_argument("--out", type=Path, default=Path("results/bench/server.json"))
    args = ap.parse_args()
    address = ("127.0.0.1", args.port)
    server = subprocess.Popen(
        [str(DAV), "serve", "--config", "navigation", "--bind", f"127.0.0.1:{args.port}"],
        stdout=subprocess.DEVNULL,
    )
    try:
        wait_for_server(address)
        rows = {"clients": args.clients}
        for mode in (Mode.NEW, Mode.ALL):
            rows |= subscribers(address, args.clients, mode, args.seconds)
        rows |= commands(address, min(args.seconds, 3.0))
    finally:
        server.terminate()
        server.wait()
    report(rows, f"device server: {args.clients} clients on loopback", args.out)


if __name__ == "__main__":
    main()
