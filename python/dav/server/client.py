"""A Python client of the device server (``docs/protocol.md``).

    from dav.server import Client

    with Client(("127.0.0.1", 6665)) as robot:  # a running `dav serve`
        robot.open("laser")
        robot.open("base", "w")
        robot.command("base", [0.3, 0.0])
        scan = robot.wait_for("laser").value

(``docs/server.md`` has the same as a doctest, with a server of its own.)

Requests are retried with a fresh sequence number until answered (UDP may lose them), so a
request may be carried out twice: every request of the protocol is idempotent for that
reason (the clock's advance names the tick it starts from).
"""

from __future__ import annotations

import socket
import threading
import time
from dataclasses import dataclass

import numpy as np

from dav.server.protocol import (
    Access,
    Header,
    Mode,
    ProtocolError,
    Reader,
    Type,
    Writer,
    now_ns,
    pack,
    unpack,
)

REPLIES = (Type.WELCOME, Type.OK, Type.ERROR, Type.DEVICES)


class ServerError(RuntimeError):
    """The server refused a request; ``code`` is a :class:`~dav.server.protocol.Code`."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class DeviceInfo:
    name: str
    driver: str
    access: Access
    rate: float
    fields: str
    command_fields: str


@dataclass(frozen=True)
class Record:
    """A device's data as received: its ``update`` count, the server's wall ``stamp`` (ns),
    the robot's clock ``time`` (s), the ``value`` and when it arrived (``received``, ns)."""

    name: str
    update: int
    stamp: int
    time: float
    value: np.ndarray
    received: int


def parse_data(payload: bytes, received: int) -> list[Record]:
    r = Reader(payload)
    out = []
    for _ in range(r.u8()):
        name, update, stamp, t = r.str(), r.u32(), r.u64(), r.f64()
        out.append(Record(name, update, stamp, t, r.array(), received))
    r.end()
    return out


class Client:
    """A connection to a device server at ``address``; see the module docstring.

    ``mode`` and ``rate`` say how data comes (:class:`~dav.server.protocol.Mode`: all current
    data every period, only new data, or on :meth:`read`; ``rate`` 0 takes the server's
    period, 10 Hz by default); ``secret`` is the server's shared
    secret when it has one; ``timeout`` bounds the wait for each try of a request.
    """

    def __init__(
        self,
        address: tuple[str, int],
        *,
        name: str = "python",
        mode: Mode = Mode.ALL,
        rate: float = 0.0,
        secret: bytes | None = None,
        timeout: float = 0.25,
        tries: int = 8,
    ):
        self.address, self.secret, self.timeout, self.tries = address, secret, timeout, tries
        self.mode = Mode(mode)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
        self.sock.connect(address)
        self.sock.settimeout(0.1)
        self.id, self.seq = 0, 0
        self.latest: dict[str, Record] = {}
        self.received = 0  # DATA packets
        self.dropped = 0  # datagrams that did not parse or authenticate
        self._replies: dict = {}  # request seq (or ("pong", token)) -> (type, payload)
        self._token = 0
        self._arrived = threading.Condition()
        self._send_lock = threading.Lock()
        self._last_sent = time.monotonic()
        self._open = True
        self._receiver = threading.Thread(target=self._receive, name="client-rx", daemon=True)
        self._receiver.start()
        try:
            kind, payload = self.request(
                Type.HELLO, Writer().str(name).u8(self.mode).f32(rate).done()
            )
        except Exception:
            self._shut()
            raise
        r = Reader(payload)
        r.u32()
        self.id, self.period, self.server_timeout = r.u32(), r.f32(), r.f32()
        self.server_name = r.str()
        self._keeper = threading.Thread(target=self._keep_alive, name="client-ping", daemon=True)
        self._keeper.start()

    # -- the protocol's requests ----------------------------------------------------------

    def list_devices(self) -> list[DeviceInfo]:
        _, payload = self.request(Type.LIST)
        r = Reader(payload)
        r.u32()
        out = []
        for _ in range(r.u16()):
            name, driver, access, rate = r.str(), r.str(), Access(r.u8()), r.f32()
            out.append(DeviceInfo(name, driver, access, rate, r.str(), r.str()))
        return out

    def open(self, device: str, access: str = "r") -> None:
        """Opens ``device`` for "r" (read: its data comes with every push), "w" (write: its
        commands are yours alone) or "rw"."""
        codes = {"r": Access.READ, "w": Access.WRITE, "rw": Access.BOTH}
        if access not in codes:
            raise ValueError(f"access must be 'r', 'w' or 'rw', got {access!r}")
        self.request(Type.OPEN, Writer().str(device).u8(codes[access]).done())

    def close(self, device: str) -> None:
        self.request(Type.CLOSE, Writer().str(device).done())

    def command(self, device: str, value, *, wait: bool = True) -> None:
        """Sends a command; with ``wait`` false it is not acknowledged or retried."""
        payload = Writer().str(device).array(np.asarray(value, dtype=np.float64)).done()
        if wait:
            self.request(Type.COMMAND, payload)
        else:
            self._send(Type.COMMAND, payload)

    def subscribe(self, mode: Mode, rate: float = 10.0) -> None:
        self.request(Type.SUBSCRIBE, Writer().u8(Mode(mode)).f32(rate).done())
        self.mode = Mode(mode)

    def read(self, device: str | None = None, *, fresh: bool = False):
        """The latest record of ``device`` (all of them as a dict without one). In PULL mode,
        or with ``fresh``, asks the server first and waits for its answer."""
        if self.mode == Mode.PULL or fresh:
            before = self.received
            for _ in range(self.tries):
                self._send(Type.READ, b"")
                if self._wait(lambda: self.received > before, self.timeout):
                    break
            else:
                raise TimeoutError(f"no data from {self._where()} after {self.tries} tries")
        if device is None:
            return dict(self.latest)
        if device not in self.latest:
            raise KeyError(f"no data of {device!r} yet: open it for read first")
        return self.latest[device]

    def wait_for(self, device: str, newer_than: int = 0, timeout: float = 2.0) -> Record:
        """Waits for a record of ``device`` with an update count above ``newer_than``."""

        def arrived() -> bool:
            rec = self.latest.get(device)
            return rec is not None and rec.update > newer_than

        if not self._wait(arrived, timeout):
            raise TimeoutError(f"no new data of {device!r} from {self._where()} in {timeout} s")
        return self.latest[device]

    def ping(self) -> float:
        """Round-trip time (s)."""
        self._token += 1
        key = ("pong", self._token)
        for _ in range(self.tries):
            t0 = time.perf_counter()
            self._send(Type.PING, Writer().u32(self._token).done())
            if self._wait(lambda: key in self._replies, self.timeout):
                del self._replies[key]
                return time.perf_counter() - t0
        raise TimeoutError(f"no answer from {self._where()} after {self.tries} tries")

    def bye(self) -> None:
        if self._open:
            try:
                self.request(Type.BYE)
            except (TimeoutError, ServerError):
                pass
            self._shut()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc) -> None:
        self.bye()

    # -- the plumbing ---------------------------------------------------------------------

    def request(self, kind: Type, payload: bytes = b"") -> tuple[int, bytes]:
        """Sends until answered; returns the reply's (type, payload) or raises ServerError."""
        for _ in range(self.tries):
            seq = self._send(kind, payload)
            if self._wait(lambda seq=seq: seq in self._replies, self.timeout):
                got, body = self._replies.pop(seq)
                if got == Type.ERROR:
                    r = Reader(body)
                    r.u32()
                    code = r.u16()
                    raise ServerError(code, r.str())
                return got, body
        raise TimeoutError(f"no answer from {self._where()} after {self.tries} tries")

    def _where(self) -> str:
        return f"the server at {self.address[0]}:{self.address[1]}"

    def _send(self, kind: Type, payload: bytes) -> int:
        with self._send_lock:
            self.seq += 1
            datagram = pack(Header(kind, self.id, self.seq, now_ns()), payload, self.secret)
            self.sock.send(datagram)
            self._last_sent = time.monotonic()
            return self.seq

    def _wait(self, predicate, timeout: float) -> bool:
        with self._arrived:
            return self._arrived.wait_for(predicate, timeout)

    def _receive(self) -> None:
        while self._open:
            try:
                datagram = self.sock.recv(65535)
            except TimeoutError:
                continue
            except OSError:  # ICMP port unreachable, or closed
                if not self._open:
                    return
                time.sleep(0.01)
                continue
            received = now_ns()
            try:
                header, payload = unpack(datagram, self.secret)
                if header.type == Type.DATA:
                    records = parse_data(payload, received)
                elif header.type == Type.PONG and len(payload) == 4:
                    key = ("pong", Reader(payload).u32())
                elif header.type in REPLIES:
                    key = Reader(payload).u32()
                else:
                    continue
            except ProtocolError:
                self.dropped += 1
                continue
            with self._arrived:
                if header.type == Type.DATA:
                    self.received += 1
                    for rec in records:
                        self.latest[rec.name] = rec
                else:
                    self._replies[key] = (header.type, payload)
                self._arrived.notify_all()

    def _keep_alive(self) -> None:
        every = self.server_timeout / 4
        while self._open:
            time.sleep(min(every, 0.5))
            if self._open and time.monotonic() - self._last_sent > every:
                self._send(Type.PING, b"")

    def _shut(self) -> None:
        self._open = False
        self.sock.close()
