"""100,000 malformed, truncated, oversized and random datagrams (a fixed seed) through the
server's real socket: none crashes or stalls it; each is dropped and counted, or answered."""

import socket
import time

import numpy as np

from dav.server import Client
from dav.server.protocol import MAX_DATAGRAM, Header, Type, Writer, now_ns, pack

COUNT = 100_000


def datagrams(rng: np.random.Generator, fuzzer: dict):
    """An endless mix: random bytes; valid headers of random types over random payloads;
    real requests with a byte flipped, cut short or extended; oversized ones."""
    a = np.array([0.1, 0.2])
    requests = [
        (Type.OPEN, Writer().str("base").u8(3).done()),
        (Type.COMMAND, Writer().str("base").array(a).done()),
        (Type.SUBSCRIBE, Writer().u8(1).f32(20.0).done()),
        (Type.CLOSE, Writer().str("laser").done()),
        (Type.LIST, b""),
        (Type.READ, b""),
        (Type.PING, b"ping"),
    ]
    seq = 0
    while True:
        seq += 1
        kind = rng.integers(5)
        if kind == 0:
            yield rng.bytes(int(rng.integers(0, 120)))
        elif kind == 1:
            payload = rng.bytes(int(rng.integers(0, 64)))
            t = int(rng.integers(0, 20))
            t = Type.LIST if t == Type.BYE else t  # a BYE would end the fuzzing client
            yield pack(Header(t, fuzzer["id"], seq, now_ns()), payload)
        elif kind == 4 and rng.random() < 0.02:
            yield rng.bytes(MAX_DATAGRAM + int(rng.integers(1, 5000)))
        else:
            t, payload = requests[rng.integers(len(requests))]
            p = bytearray(payload)
            if p and kind == 2:
                p[rng.integers(len(p))] ^= 1 << int(rng.integers(8))
            elif kind == 3:
                p = p[: rng.integers(len(p) + 1)]
            else:
                p += rng.bytes(int(rng.integers(1, 8)))
            yield pack(Header(t, fuzzer["id"], seq, now_ns()), bytes(p))


def test_100k_bad_datagrams_neither_crash_nor_stall_the_server(serve):
    system = serve()
    server = system.server
    rng = np.random.default_rng(2004)
    fuzz = Client(system.address, name="fuzz")
    fuzzer = {"id": fuzz.id}
    stream = datagrams(rng, fuzzer)
    sent, before = 0, server.stats["received"]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as raw:
        raw.bind(("127.0.0.1", 0))
        while sent < COUNT:
            for _ in range(500):
                d = next(stream)
                fuzz.sock.send(d) if len(d) <= 65507 else raw.sendto(d[:65507], system.address)
                sent += 1
            deadline = time.monotonic() + 10.0
            while server.stats["received"] - before < sent:  # it keeps up: never stalled
                assert time.monotonic() < deadline, f"stalled at {server.stats['received']}"
                time.sleep(0.001)
            if fuzz.id not in server.clients:  # a mutated HELLO replaced it: say HELLO again
                fuzz._shut()
                fuzz = Client(system.address, name="fuzz")
                fuzzer["id"] = fuzz.id
    stats = server.stats
    accounted = ("malformed", "unauthenticated", "unknown_client", "replayed", "routed", "hellos")
    assert stats["received"] - before >= sent  # (and the client's own pings)
    assert stats["received"] == sum(stats[k] for k in accounted)
    assert stats["faults"] == 0  # no request reached a fault of ours
    assert stats["malformed"] > 15_000 and stats["routed"] > 50_000 and stats["errors"] > 40_000
    with Client(system.address) as c:  # still serving
        assert [d.name for d in c.list_devices()][0] == "laser"
        c.open("laser")
        assert c.read("laser", fresh=True).value.shape == (361,)
    fuzz._shut()
