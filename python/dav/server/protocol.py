"""The device server's wire format (thesis 2.6.2; ``docs/protocol.md`` is its description).

Every datagram is a 24-byte header, a payload and, when the server requires it, a 32-byte
HMAC-SHA256 tag over both. All integers are little-endian. The header:

    magic "DV" | version u8 | type u8 | flags u16 | client u32 | seq u32 | stamp u64 ns | length u16

A payload is built from three things: strings (u8 length, UTF-8), numbers, and arrays
(dtype code u8, ndim u8, u16 per dimension, the elements' bytes), so that a client in any
language decodes it with a few lines. A datagram is at most :data:`MAX_DATAGRAM` bytes; a
larger one is refused, never cut.
"""

from __future__ import annotations

import hashlib
import hmac
import socket
import struct
import time
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

MAGIC = b"DV"
VERSION = 1
HEADER = struct.Struct("<2sBBHIIQH")
TAG_SIZE = 32
MAX_DATAGRAM = 60000  # bytes, header and tag included (below UDP's 65,507 on IPv4)
MAX_PAYLOAD = MAX_DATAGRAM - HEADER.size - TAG_SIZE
AUTHENTICATED = 0x1  # flags: a tag follows the payload


class Type(IntEnum):
    """Message types; a reply names the request it answers by that request's sequence number."""

    HELLO = 1  # -> WELCOME: name str, mode u8, rate f32 (0: the server's period)
    WELCOME = 2  # client u32 (assigned), period f32, timeout f32, server str
    BYE = 3  # -> OK; releases everything the client holds
    LIST = 4  # -> DEVICES
    DEVICES = 5  # count u16, then per device: name, driver, access u8, rate f32, fields str
    OPEN = 6  # name str, access u8 (1 read, 2 write, 3 both) -> OK | ERROR
    CLOSE = 7  # name str -> OK | ERROR
    COMMAND = 8  # name str, array -> OK | ERROR
    DATA = 9  # count u8, then per device: name str, update u32, stamp u64 ns, array
    SUBSCRIBE = 10  # mode u8, rate f32 -> OK | ERROR
    READ = 11  # (pull) -> DATA with every device the client has open for read
    PING = 12  # any bytes -> PONG with the same bytes
    PONG = 13
    OK = 14  # request seq u32
    ERROR = 15  # request seq u32, code u16, message str
    CAN = 16  # (gateway) count u8, then per frame: bus u8, id u32, flags u8, dlc u8, 8 bytes


class Mode(IntEnum):
    """How a client receives data: thesis 2.6.2's "all current data every period", Player's
    "only new data" (sent as soon as it arrives, at most ``rate`` times a second), or only
    when it asks (READ)."""

    ALL = 0
    NEW = 1
    PULL = 2


class Access(IntEnum):
    READ = 1
    WRITE = 2
    BOTH = 3


class Code(IntEnum):
    """ERROR codes."""

    MALFORMED = 1
    UNKNOWN_TYPE = 2
    UNKNOWN_DEVICE = 3
    BUSY = 4  # the device has another writer
    NOT_OPEN = 5
    BAD_COMMAND = 6
    TOO_LARGE = 7
    UNAUTHENTICATED = 8
    UNKNOWN_CLIENT = 9
    VERSION = 10


class ProtocolError(ValueError):
    """A datagram or a payload that does not follow the protocol; ``code`` says how."""

    def __init__(self, message: str, code: Code = Code.MALFORMED):
        super().__init__(message)
        self.code = code


# dtype codes of arrays; all little-endian
DTYPES = {1: np.dtype("<f4"), 2: np.dtype("<f8"), 3: np.dtype("u1"), 4: np.dtype("<i2"),
          5: np.dtype("<i4")}  # fmt: skip
CODES = {dt: code for code, dt in DTYPES.items()}


@dataclass(frozen=True)
class Header:
    type: int
    client: int
    seq: int
    stamp: int  # sender's clock, ns since the epoch
    flags: int = 0


def now_ns() -> int:
    return time.time_ns()


def datagrams(sock: socket.socket, running):
    """(datagram, sender) as they come on ``sock`` (with a timeout set) while ``running``
    (an Event) is set, or until the socket is closed."""
    while running.is_set():
        try:
            yield sock.recvfrom(65535)
        except TimeoutError:
            continue
        except OSError:
            return


def pack(header: Header, payload: bytes, secret: bytes | None = None) -> bytes:
    """A datagram; with a ``secret`` it carries an HMAC-SHA256 tag. Refuses one that would
    exceed :data:`MAX_DATAGRAM`."""
    if len(payload) > MAX_PAYLOAD:
        raise ProtocolError(
            f"payload of {len(payload)} bytes exceeds the {MAX_PAYLOAD}-byte limit", Code.TOO_LARGE
        )
    flags = header.flags | (AUTHENTICATED if secret else 0)
    head = HEADER.pack(
        MAGIC, VERSION, header.type, flags, header.client, header.seq, header.stamp, len(payload)
    )
    body = head + payload
    return body + hmac.digest(secret, body, hashlib.sha256) if secret else body


def unpack(datagram: bytes, secret: bytes | None = None) -> tuple[Header, bytes]:
    """(header, payload) of a datagram; with a ``secret`` its tag must be right."""
    if len(datagram) > MAX_DATAGRAM:
        problem = f"datagram of {len(datagram)} bytes exceeds {MAX_DATAGRAM}"
        raise ProtocolError(problem, Code.TOO_LARGE)
    if len(datagram) < HEADER.size:
        raise ProtocolError(f"datagram of {len(datagram)} bytes is shorter than a header")
    magic, version, kind, flags, client, seq, stamp, length = HEADER.unpack_from(datagram)
    if magic != MAGIC:
        raise ProtocolError(f"bad magic {magic!r}")
    if version != VERSION:
        raise ProtocolError(f"protocol version {version}, this side speaks {VERSION}", Code.VERSION)
    tagged = bool(flags & AUTHENTICATED)
    end = HEADER.size + length
    if len(datagram) != end + (TAG_SIZE if tagged else 0):
        raise ProtocolError(f"length field {length} does not match the datagram's size")
    if secret is not None:
        if not tagged:
            raise ProtocolError("datagram carries no authentication tag", Code.UNAUTHENTICATED)
        expected = hmac.digest(secret, datagram[:end], hashlib.sha256)
        if not hmac.compare_digest(expected, datagram[end:]):
            raise ProtocolError("authentication tag does not match", Code.UNAUTHENTICATED)
    return Header(kind, client, seq, stamp, flags), datagram[HEADER.size : end]


class Writer:
    """Builds a payload."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []

    def _num(self, fmt: str, v) -> Writer:
        self.parts.append(struct.pack(fmt, v))
        return self

    def u8(self, v: int) -> Writer:
        return self._num("<B", v)

    def u16(self, v: int) -> Writer:
        return self._num("<H", v)

    def u32(self, v: int) -> Writer:
        return self._num("<I", v)

    def u64(self, v: int) -> Writer:
        return self._num("<Q", v)

    def f32(self, v: float) -> Writer:
        return self._num("<f", v)

    def f64(self, v: float) -> Writer:
        return self._num("<d", v)

    def str(self, s: str) -> Writer:
        b = s.encode()
        if len(b) > 255:
            raise ProtocolError(f"string of {len(b)} bytes exceeds 255: {s[:40]!r}...")
        self.parts += [struct.pack("<B", len(b)), b]
        return self

    def bytes(self, b: bytes) -> Writer:
        self.parts.append(b)
        return self

    def array(self, a: np.ndarray) -> Writer:
        self.parts.append(encode_array(a))
        return self

    def done(self) -> bytes:
        return b"".join(self.parts)


def encode_array(a: np.ndarray) -> bytes:
    """dtype code u8, ndim u8, u16 per dimension, the elements (C order, little-endian)."""
    a = np.asarray(a)
    code = CODES.get(a.dtype.newbyteorder("<") if a.dtype.byteorder == ">" else a.dtype)
    if code is None:
        raise ProtocolError(f"arrays of {a.dtype} cannot be sent (f4, f8, u1, i2, i4 can)")
    if a.ndim > 4 or any(n > 65535 for n in a.shape):
        raise ProtocolError(f"array of shape {a.shape}: at most 4 dimensions of 65535")
    head = struct.pack(f"<BB{a.ndim}H", code, a.ndim, *a.shape)
    return head + np.ascontiguousarray(a, DTYPES[code]).tobytes()


class Reader:
    """Reads a payload; every read checks that the bytes are there."""

    def __init__(self, payload: bytes):
        self.b, self.at = payload, 0

    def _take(self, n: int) -> bytes:
        if self.at + n > len(self.b):
            raise ProtocolError(f"payload ends at byte {len(self.b)}, {n} more needed at {self.at}")
        out = self.b[self.at : self.at + n]
        self.at += n
        return out

    def _num(self, fmt: str) -> int | float:
        s = struct.Struct(fmt)
        return s.unpack(self._take(s.size))[0]

    def u8(self) -> int:
        return self._num("<B")

    def u16(self) -> int:
        return self._num("<H")

    def u32(self) -> int:
        return self._num("<I")

    def u64(self) -> int:
        return self._num("<Q")

    def f32(self) -> float:
        return self._num("<f")

    def f64(self) -> float:
        return self._num("<d")

    def str(self) -> str:
        raw = self._take(self.u8())
        try:
            return raw.decode()
        except UnicodeDecodeError:
            raise ProtocolError("string is not UTF-8") from None

    def rest(self) -> bytes:
        return self._take(len(self.b) - self.at)

    def array(self) -> np.ndarray:
        code, ndim = self.u8(), self.u8()
        if code not in DTYPES:
            raise ProtocolError(f"unknown array dtype code {code}")
        if ndim > 4:
            raise ProtocolError(f"array of {ndim} dimensions (at most 4)")
        shape = struct.unpack(f"<{ndim}H", self._take(2 * ndim))
        dtype = DTYPES[code]
        count = int(np.prod(shape, dtype=np.int64))
        return np.frombuffer(self._take(count * dtype.itemsize), dtype).reshape(shape)

    def end(self) -> None:
        if self.at != len(self.b):
            raise ProtocolError(f"{len(self.b) - self.at} stray bytes after the payload")


# The fields of each request's payload, in order (Reader methods); PING carries any bytes.
REQUESTS = {
    Type.HELLO: ("str", "u8", "f32"),  # client name, mode, rate (Hz; 0: the server's period)
    Type.BYE: (),
    Type.LIST: (),
    Type.OPEN: ("str", "u8"),  # device, access
    Type.CLOSE: ("str",),  # device
    Type.COMMAND: ("str", "array"),  # device, value
    Type.SUBSCRIBE: ("u8", "f32"),  # mode, rate (Hz)
    Type.READ: (),
}


def parse_request(kind: int, payload: bytes) -> tuple:
    """The fields of a request's payload (see :data:`REQUESTS`), each checked: a mode or an
    access out of range, a rate outside 0.1-1000 Hz (HELLO's may be 0: the server's default),
    a short or overlong payload is refused."""
    if kind == Type.PING:
        return (payload,)
    if kind not in REQUESTS:
        raise ProtocolError(f"message type {kind} is not a request", Code.UNKNOWN_TYPE)
    r = Reader(payload)
    fields = tuple(getattr(r, f)() for f in REQUESTS[kind])
    r.end()
    if kind in (Type.HELLO, Type.SUBSCRIBE):
        mode, rate = fields[-2:]
        if mode not in Mode._value2member_map_:
            raise ProtocolError(f"mode must be 0 (all), 1 (new) or 2 (pull), got {mode}")
        default = kind == Type.HELLO and rate == 0  # HELLO: 0 asks for the server's period
        if not (default or 0.1 <= rate <= 1000):
            raise ProtocolError(f"rate must be within 0.1..1000 Hz, got {rate}")
        fields = (*fields[:-2], Mode(mode), rate)
    if kind == Type.OPEN and fields[1] not in (1, 2, 3):
        raise ProtocolError(f"access must be 1 (read), 2 (write) or 3 (both), got {fields[1]}")
    return fields


class ReplayWindow:
    """Refuses a replayed datagram (RFC 4303's sliding window over sequence numbers): a
    sequence number already seen, or more than ``size`` behind the newest, is a replay; so is a
    stamp further than ``skew`` seconds from this side's clock."""

    def __init__(self, size: int = 1024, skew: float = 30.0):
        self.size, self.skew = size, skew
        self.newest, self.seen = -1, 0  # bit k of seen: newest - k has arrived

    def accept(self, seq: int, stamp: int) -> bool:
        if abs(stamp - now_ns()) > self.skew * 1e9:
            return False
        if seq > self.newest:
            shift = seq - self.newest
            self.seen = ((self.seen << shift) | 1) & ((1 << self.size) - 1)
            self.newest = seq
            return True
        back = self.newest - seq
        if back >= self.size or self.seen >> back & 1:
            return False
        self.seen |= 1 << back
        return True


MAX_FRAMES = 64  # CAN frames in one datagram (thesis 2.6.2)
FRAME = struct.Struct("<BIBB8s")  # bus, id, flags (bit 0: 29-bit id), dlc, data


@dataclass(frozen=True)
class CanFrame:
    bus: int
    id: int
    data: bytes
    extended: bool = False


def pack_frames(frames: list[CanFrame], listen: int = 0) -> bytes:
    """A CAN payload: the bitmask of buses the sender listens to, the count, the frames."""
    if len(frames) > MAX_FRAMES:
        problem = f"{len(frames)} CAN frames exceed {MAX_FRAMES} a datagram"
        raise ProtocolError(problem, Code.TOO_LARGE)
    out = [struct.pack("<BB", listen, len(frames))]
    for f in frames:
        if len(f.data) > 8 or f.id >= (1 << (29 if f.extended else 11)):
            raise ProtocolError(f"CAN frame id {f.id:#x} with {len(f.data)} bytes is invalid")
        out.append(FRAME.pack(f.bus, f.id, int(f.extended), len(f.data), f.data))
    return b"".join(out)


def unpack_frames(payload: bytes) -> tuple[int, list[CanFrame]]:
    """(listen mask, frames) of a CAN payload."""
    r = Reader(payload)
    listen, count = r.u8(), r.u8()
    if count > MAX_FRAMES:
        raise ProtocolError(f"{count} CAN frames exceed {MAX_FRAMES} a datagram", Code.TOO_LARGE)
    frames = []
    for _ in range(count):
        bus, ident, flags, dlc, data = FRAME.unpack(r._take(FRAME.size))
        extended = bool(flags & 1)
        if dlc > 8 or ident >= (1 << (29 if extended else 11)):
            raise ProtocolError(f"CAN frame id {ident:#x}, dlc {dlc} is invalid")
        frames.append(CanFrame(bus, ident, data[:dlc], extended))
    r.end()
    return listen, frames
