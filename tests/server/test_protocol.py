"""The wire format: round trips, the limits, authentication and the replay window."""

import hashlib
import hmac
import struct

import numpy as np
import pytest

from dav.server.protocol import (
    HEADER,
    MAX_DATAGRAM,
    MAX_FRAMES,
    MAX_PAYLOAD,
    CanFrame,
    Code,
    Header,
    ProtocolError,
    Reader,
    ReplayWindow,
    Type,
    Writer,
    now_ns,
    pack,
    pack_frames,
    unpack,
    unpack_frames,
)


def test_header_is_24_bytes_little_endian_as_documented():
    d = pack(Header(Type.PING, client=7, seq=258, stamp=1), b"xy")
    assert HEADER.size == 24 and len(d) == 26
    assert d[:2] == b"DV" and d[2] == 1 and d[3] == Type.PING
    assert struct.unpack_from("<I", d, 6)[0] == 7 and d[10:14] == bytes([2, 1, 0, 0])
    assert struct.unpack_from("<H", d, 22)[0] == 2 and d[24:] == b"xy"


def test_round_trip_of_header_strings_numbers_and_arrays():
    a = np.arange(12, dtype=np.float32).reshape(3, 4)
    payload = Writer().str("laser").u8(3).u16(65535).u32(2**32 - 1).u64(2**63).f64(0.1)
    payload = payload.array(a).array(np.array([-3, 7], dtype=np.int16)).done()
    h, p = unpack(pack(Header(Type.DATA, 1, 2, 3), payload))
    assert (h.type, h.client, h.seq, h.stamp) == (Type.DATA, 1, 2, 3)
    r = Reader(p)
    assert (r.str(), r.u8(), r.u16(), r.u32(), r.u64(), r.f64()) == (
        "laser",
        3,
        65535,
        2**32 - 1,
        2**63,
        0.1,
    )
    np.testing.assert_array_equal(r.array(), a)
    np.testing.assert_array_equal(r.array(), [-3, 7])
    r.end()


def test_an_oversized_payload_is_refused_not_cut():
    pack(Header(Type.DATA, 0, 0, 0), b"\0" * MAX_PAYLOAD)  # the largest fits
    with pytest.raises(ProtocolError, match="exceeds") as e:
        pack(Header(Type.DATA, 0, 0, 0), b"\0" * (MAX_PAYLOAD + 1))
    assert e.value.code == Code.TOO_LARGE
    assert len(pack(Header(Type.DATA, 0, 0, 0), b"\0" * MAX_PAYLOAD, b"k")) == MAX_DATAGRAM


@pytest.mark.parametrize(
    "datagram, problem",
    [
        (b"DV\x01", "shorter than a header"),
        (b"XX" + bytes(22), "bad magic"),
        (b"DV\x09" + bytes(21), "version 9"),
        (pack(Header(1, 0, 0, 0), b"abc")[:-1], "does not match"),
        (pack(Header(1, 0, 0, 0), b"abc") + b"!", "does not match"),
    ],
)
def test_malformed_datagrams_say_what_is_wrong(datagram, problem):
    with pytest.raises(ProtocolError, match=problem):
        unpack(datagram)


def test_reads_past_the_end_and_stray_bytes_are_errors():
    with pytest.raises(ProtocolError, match="ends at byte 3, 5 more needed at 1"):
        Reader(b"\x05ab").str()
    with pytest.raises(ProtocolError, match="1 stray bytes"):
        r = Reader(b"\x01\x02")
        r.u8()
        r.end()
    with pytest.raises(ProtocolError, match="dtype code 9"):
        Reader(b"\x09\x01\x01\x00").array()


def test_the_tag_is_hmac_sha256_of_header_and_payload():
    d = pack(Header(Type.PING, 1, 1, 5), b"p", secret=b"s3")
    assert d[-32:] == hmac.digest(b"s3", d[:-32], hashlib.sha256)
    assert unpack(d, b"s3")[1] == b"p"
    with pytest.raises(ProtocolError, match="does not match") as e:
        unpack(d, b"other")
    assert e.value.code == Code.UNAUTHENTICATED
    forged = bytearray(d)
    forged[24] ^= 1
    with pytest.raises(ProtocolError, match="does not match"):
        unpack(bytes(forged), b"s3")
    with pytest.raises(ProtocolError, match="no authentication tag"):
        unpack(pack(Header(Type.PING, 1, 1, 5), b"p"), b"s3")


def test_replay_window_refuses_repeats_old_and_stale_datagrams():
    w, t = ReplayWindow(size=8), now_ns()
    assert [w.accept(s, t) for s in (5, 3, 5, 3, 9, 2, 4)] == [
        True, True, False, False, True, True, True
    ]  # fmt: skip
    assert not w.accept(1, t)  # 9 - 1 = 8: outside the window
    assert not w.accept(20, t - 60 * 10**9)  # a minute old
    assert w.accept(20, t)


def test_can_frames_round_trip_and_the_limit_of_64():
    frames = [CanFrame(k % 4, 0x100 + k, bytes([k]) * (k % 9)) for k in range(MAX_FRAMES)]
    frames.append(CanFrame(1, 0x1ABCDE, b"x", extended=True))
    listen, back = unpack_frames(pack_frames(frames[1:], listen=0b1010))
    assert listen == 0b1010 and back == frames[1:]
    with pytest.raises(ProtocolError, match="65 CAN frames exceed 64"):
        pack_frames(frames)
    with pytest.raises(ProtocolError, match="invalid"):
        pack_frames([CanFrame(0, 0x800, b"")])  # 12 bits in an 11-bit id
