"""A coverage-guided fuzzing run (atheris, libFuzzer's engine) of everything that parses bytes
from the network: datagrams (header, tag), request payloads, DATA packets (the client's side)
and CAN datagrams (the gateway's). Any exception but a ProtocolError is a bug, and stops the
run with the input that caused it. The fixed-seed run of 100,000 datagrams against a live
server is a test (tests/server/test_fuzz.py); this one searches further.

    python bench/fuzz_protocol.py [-runs=200000] [-max_len=512]  (libFuzzer's options)
"""

from __future__ import annotations

import sys
from pathlib import Path

import atheris

with atheris.instrument_imports():
    from dav.server.client import parse_data
    from dav.server.protocol import ProtocolError, Type, parse_request, unpack, unpack_frames


def target(data: bytes) -> None:
    secret = b"k" if data[:1] == b"\x01" else None
    try:
        header, payload = unpack(data[1:], secret)
    except ProtocolError:
        return
    try:
        if header.type == Type.DATA:
            parse_data(payload, 0)
        elif header.type == Type.CAN:
            unpack_frames(payload)
        else:
            parse_request(header.type, payload)
    except ProtocolError:
        pass


def seeds(folder: Path) -> None:
    """A corpus to start from: one valid datagram of each kind, plain and signed."""
    import numpy as np

    from dav.server.protocol import CanFrame, Header, Writer, pack, pack_frames

    a = Writer().array(np.arange(6.0).reshape(2, 3)).done()
    payloads = {
        Type.HELLO: Writer().str("fuzz").u8(1).f32(10).done(),
        Type.OPEN: Writer().str("base").u8(3).done(),
        Type.COMMAND: Writer().str("base").done() + a,
        Type.SUBSCRIBE: Writer().u8(0).f32(5).done(),
        Type.DATA: Writer().u8(1).str("laser").u32(1).u64(2).f64(0.5).done() + a,
        Type.CAN: pack_frames([CanFrame(1, 0x123, b"abc")], listen=3),
        Type.LIST: b"",
    }
    folder.mkdir(parents=True, exist_ok=True)
    for kind, payload in payloads.items():
        for flag, secret in ((b"\0", None), (b"\1", b"k")):
            datagram = pack(Header(kind, 1, 1, 0), payload, secret)
            (folder / f"{kind.name.lower()}-{flag[0]}").write_bytes(flag + datagram)


def main() -> None:
    args = sys.argv + ([] if any(a.startswith("-runs") for a in sys.argv) else ["-runs=200000"])
    if not any(not a.startswith("-") for a in args[1:]):
        corpus = Path("results/fuzz-corpus")
        seeds(corpus)
        args.append(str(corpus))
    atheris.Setup(args, target)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
