"""The device server of thesis 2.6.2 (Fig. 2.21): a main thread on a well-known UDP port, a
client stub (a thread) per client, and the devices' own daemon threads, meeting only in the
devices' latest-value buffers.

Any number of clients may read a device; one at a time may write it ("if no conflict
exists"). A client that has been silent for ``timeout`` seconds is dropped and its devices
released. Bound beyond loopback, the server requires a shared secret: every datagram then
carries an HMAC-SHA256 tag and a sequence number inside a replay window.
"""

from __future__ import annotations

import itertools
import math
import queue
import socket
import threading
import time
from collections import Counter

from dav.net import is_loopback
from dav.server.devices import Device
from dav.server.lifecycle import Running
from dav.server.protocol import (
    MAX_PAYLOAD,
    Access,
    Code,
    Header,
    Mode,
    ProtocolError,
    ReplayWindow,
    Type,
    Writer,
    datagrams,
    now_ns,
    pack,
    parse_request,
    unpack,
)


def data_records(devices: list[Device]) -> list[bytes]:
    """The DATA record of each device that has data."""
    return [r for r in (d.record() for d in devices) if r is not None]


def data_packets(records: list[bytes]) -> list[bytes]:
    """DATA payloads holding the records, as few as fit in :data:`MAX_PAYLOAD` each."""
    packets, batch, size = [], [], 1
    for r in records:
        if len(r) + 1 > MAX_PAYLOAD:
            raise ProtocolError(f"a device's record of {len(r)} bytes exceeds a datagram")
        if batch and (size + len(r) > MAX_PAYLOAD or len(batch) == 255):
            packets.append(bytes([len(batch)]) + b"".join(batch))
            batch, size = [], 1
        batch.append(r)
        size += len(r)
    if batch:
        packets.append(bytes([len(batch)]) + b"".join(batch))
    return packets


class ClientStub:
    """One client's thread: answers its requests and pushes its data."""

    def __init__(
        self, server: DeviceServer, client: int, address, name: str, mode: Mode, rate: float
    ):
        self.server, self.id, self.address, self.name = server, client, address, name
        self.mode, self.rate = mode, rate
        self.reading: dict[str, Device] = {}
        self.sent: dict[str, tuple[int, float]] = {}  # NEW mode: (update, when) per device
        self.inbox: queue.SimpleQueue = queue.SimpleQueue()
        self.heard = time.monotonic()
        self._seq = itertools.count(1)  # shared by this stub and the publisher: next() is atomic
        self.hello = 0  # the sequence number of the HELLO that made this client
        self.window = ReplayWindow()
        self.alive = True
        self._thread = threading.Thread(target=self._run, name=f"client-{client}", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def send(self, kind: Type, payload: bytes = b"") -> None:
        header = Header(kind, self.id, next(self._seq), now_ns())
        self.server.send(header, payload, self.address)

    def reply_ok(self, request: Header) -> None:
        self.send(Type.OK, Writer().u32(request.seq).done())

    def error(self, request: Header, e: ProtocolError) -> None:
        self.send(Type.ERROR, Writer().u32(request.seq).u16(e.code).str(str(e)[:255]).done())

    def push(self, devices: list[Device]) -> None:
        for p in data_packets(data_records(devices)):
            self.send(Type.DATA, p)

    def schedule(self, mode: Mode, rate: float) -> None:
        """Sets how this client gets its data: everything every period (ALL), each device's
        update as it comes (NEW), or only on READ (PULL)."""
        self.mode, self.rate = mode, rate
        self.due = time.monotonic() + 1.0 / rate if mode == Mode.ALL else float("inf")

    def _run(self) -> None:
        self.schedule(self.mode, self.rate)
        while self.alive:
            wait = min(max(0.0, self.due - time.monotonic()), 0.25)
            try:
                item = self.inbox.get(timeout=wait)
            except queue.Empty:
                item = None
            now = time.monotonic()
            if isinstance(item, tuple):
                self.heard = now
                self._answer(*item)
            if now - self.heard > self.server.timeout:
                self.server.count("timeouts")
                self.server.drop(self)
                return
            if now >= self.due:
                self.push(list(self.reading.values()))
                self.due += 1.0 / self.rate
                if self.due < now:  # fell behind: start afresh rather than burst
                    self.due = now + 1.0 / self.rate

    def _answer(self, header: Header, payload: bytes) -> None:
        try:
            self.server.request(self, header, payload)
        except ProtocolError as e:
            self.server.count("errors")
            self.error(header, e)
        except Exception as e:  # a fault of ours: answered and counted, never fatal
            self.server.count("faults")
            self.error(header, ProtocolError(f"{type(e).__name__}: {e}"))

    def push_new(self, d: Device, now: float) -> None:
        """NEW mode (called by the server's publisher): a device's update goes out at once,
        unless this client had one of that device within the last 3/4 of its period
        (1/rate); then it is skipped: a faster device reaches the client at its rate, each
        update fresh, none delayed."""
        snap = d.data.read()
        last_update, last_time = self.sent.get(d.name, (0, -math.inf))
        if snap is None or snap.update <= last_update or now - last_time < 0.75 / self.rate:
            return
        self.sent[d.name] = (snap.update, now)
        self.push([d])


class DeviceServer(Running):
    """Serves ``devices`` on ``bind`` (host, port; port 0 picks a free one, see
    :attr:`address`). ``period`` is the default push period (thesis: 100 ms)."""

    def __init__(
        self,
        devices: list[Device],
        *,
        bind: tuple[str, int] = ("127.0.0.1", 6665),
        secret: bytes | None = None,
        period: float = 0.1,
        timeout: float = 5.0,
        max_clients: int = 256,
        name: str = "dav",
    ):
        if not is_loopback(bind[0]) and not secret:
            raise ValueError(
                f"serving on {bind[0]} (beyond loopback) requires a shared secret (--secret)"
            )
        names = [d.name for d in devices]
        if len(set(names)) != len(names):
            raise ValueError(f"device names must differ: {names}")
        self.devices = {d.name: d for d in devices}
        self.secret, self.period, self.timeout, self.name = secret, period, timeout, name
        self.max_clients = max_clients
        self.clients: dict[int, ClientStub] = {}
        self.writers: dict[str, int] = {}  # device -> the client holding it for write
        self.stats: Counter = Counter()
        self._lock = threading.Lock()
        self._next_id = 1
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self.sock.bind(bind)
        self.sock.settimeout(0.2)
        self.address = self.sock.getsockname()
        self._running = threading.Event()
        self._thread: threading.Thread | None = None
        self._updates: queue.SimpleQueue = queue.SimpleQueue()
        for d in devices:
            d.on_update = self._updated

    # -- life -----------------------------------------------------------------------------

    def start(self) -> DeviceServer:
        """Starts the devices' threads and the main thread; returns self."""
        for d in self.devices.values():
            d.start()
        self._running.set()
        self._thread = threading.Thread(target=self._serve, name="server-main", daemon=True)
        self._thread.start()
        self._publisher = threading.Thread(target=self._publish, name="publisher", daemon=True)
        self._publisher.start()
        return self

    def stop(self) -> None:
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._publisher.join(timeout=2.0)
        for stub in list(self.clients.values()):
            self.drop(stub)
        for d in self.devices.values():
            d.stop()
        self.sock.close()

    def count(self, what: str) -> None:
        with self._lock:
            self.stats[what] += 1

    def send(self, header: Header, payload: bytes, address) -> None:
        try:
            self.sock.sendto(pack(header, payload, self.secret), address)
            self.count("sent")
        except OSError:
            self.count("send_failures")

    # -- the main thread ------------------------------------------------------------------

    def _serve(self) -> None:
        for datagram, address in datagrams(self.sock, self._running):
            self.count("received")
            self.receive(datagram, address)

    def receive(self, datagram: bytes, address) -> None:
        """Routes a datagram to its client's stub; answers HELLO; refuses the rest."""
        try:
            header, payload = unpack(datagram, self.secret)
        except ProtocolError as e:
            self.count("unauthenticated" if e.code == Code.UNAUTHENTICATED else "malformed")
            return  # dropped: an answer to a forgery or to noise helps no one
        if header.type == Type.HELLO:
            self.count("hellos")
            self._hello(header, payload, address)
            return
        stub = self.clients.get(header.client)
        if stub is None or stub.address != address:
            self.count("unknown_client")
            text = f"client {header.client} is not connected: say HELLO first"
            self._refuse(address, header.seq, Code.UNKNOWN_CLIENT, text)
            return
        if self.secret and not stub.window.accept(header.seq, header.stamp):
            self.count("replayed")
            return
        self.count("routed")
        stub.inbox.put((header, payload))

    def _refuse(self, address, seq: int, code: Code, text: str) -> None:
        """An ERROR to whoever sent a datagram that no client stub takes."""
        reply = Writer().u32(seq).u16(code).str(text[:255]).done()
        self.send(Header(Type.ERROR, 0, 0, now_ns()), reply, address)

    def _hello(self, header: Header, payload: bytes, address) -> None:
        """A new client, or the same WELCOME again for a HELLO repeated (its WELCOME was
        lost). A new HELLO from an address that has a client replaces that client."""
        try:
            name, mode, rate = parse_request(Type.HELLO, payload)
            rate = rate or 1.0 / self.period
        except ProtocolError as e:
            self.count("errors")
            self._refuse(address, header.seq, Code.MALFORMED, f"HELLO: {e}")
            return
        old = next((c for c in list(self.clients.values()) if c.address == address), None)
        if old is not None and old.hello == header.seq:
            self._welcome(old)
            return
        if old is not None:
            self.drop(old)
        with self._lock:
            full = len(self.clients) >= self.max_clients
            if not full:
                client, self._next_id = self._next_id, self._next_id + 1
                stub = ClientStub(self, client, address, name, mode, rate)
                stub.hello = header.seq
                self.clients[client] = stub
                if self.secret:
                    stub.window.accept(header.seq, header.stamp)
        if full:
            self._refuse(address, header.seq, Code.BUSY, f"server full: {self.max_clients} clients")
            return
        stub.start()
        self._welcome(stub)
        self.count("clients")

    def _welcome(self, stub: ClientStub) -> None:
        w = Writer().u32(stub.hello).u32(stub.id).f32(self.period).f32(self.timeout)
        stub.send(Type.WELCOME, w.str(self.name).done())

    # -- the stubs' requests ----------------------------------------------------------------

    def device(self, name: str) -> Device:
        d = self.devices.get(name)
        if d is None:
            raise ProtocolError(f"no device {name!r} (LIST names them)", Code.UNKNOWN_DEVICE)
        return d

    def request(self, stub: ClientStub, header: Header, payload: bytes) -> None:
        """Carries out one request of ``stub``'s client (in the stub's thread)."""
        kind, fields = header.type, parse_request(header.type, payload)
        if kind == Type.COMMAND:
            d, value = self.device(fields[0]), fields[1]
            if self.writers.get(d.name) != stub.id:
                problem = f"open {d.name!r} for write before commanding it"
                raise ProtocolError(problem, Code.NOT_OPEN)
            d.submit(value, 0.0)
            self.count("commands")
            stub.reply_ok(header)
        elif kind == Type.READ:
            stub.push(list(stub.reading.values()))
        elif kind == Type.PING:
            stub.send(Type.PONG, payload)
        elif kind == Type.OPEN:
            self._open(stub, self.device(fields[0]), fields[1])
            stub.reply_ok(header)
        elif kind == Type.CLOSE:
            self._close(stub, self.device(fields[0]))
            stub.reply_ok(header)
        elif kind == Type.LIST:
            w = Writer().u32(header.seq).u16(len(self.devices))
            for d in self.devices.values():
                w.str(d.name).str(d.driver).u8(d.access).f32(d.rate).str(d.fields[:255])
                w.str(d.command_fields[:255])
            stub.send(Type.DEVICES, w.done())
        elif kind == Type.SUBSCRIBE:
            stub.schedule(*fields)
            stub.reply_ok(header)
        elif kind == Type.BYE:
            stub.reply_ok(header)
            self.drop(stub)

    def _open(self, stub: ClientStub, d: Device, access: int) -> None:
        if access & Access.WRITE:
            if not d.access & Access.WRITE:
                raise ProtocolError(f"device {d.name!r} is read-only", Code.BAD_COMMAND)
            with self._lock:
                holder = self.writers.get(d.name)
                if holder is not None and holder != stub.id:
                    raise ProtocolError(
                        f"device {d.name!r} is open for write by client {holder}", Code.BUSY
                    )
                self.writers[d.name] = stub.id
        if access & Access.READ:
            stub.reading[d.name] = d

    def _close(self, stub: ClientStub, d: Device) -> None:
        if d.name not in stub.reading and self.writers.get(d.name) != stub.id:
            raise ProtocolError(f"device {d.name!r} is not open", Code.NOT_OPEN)
        stub.reading.pop(d.name, None)
        with self._lock:
            if self.writers.get(d.name) == stub.id:
                del self.writers[d.name]

    def drop(self, stub: ClientStub) -> None:
        """Forgets a client: its stub ends, its write locks are released."""
        stub.alive = False
        with self._lock:
            self.clients.pop(stub.id, None)
            for name in [n for n, c in self.writers.items() if c == stub.id]:
                del self.writers[name]

    def _updated(self, device: Device) -> None:
        """A device has new data (called from its thread): over to the publisher."""
        self._updates.put(device)

    def _publish(self) -> None:
        """The publisher: sends each update to the NEW-mode clients that read the device.
        One thread sending to every client, rather than each client's stub woken in turn:
        in CPython the hand-offs of the lock between 50 woken threads cost milliseconds."""
        while self._running.is_set():
            try:
                device = self._updates.get(timeout=0.2)
            except queue.Empty:
                continue
            now = time.monotonic()
            for stub in list(self.clients.values()):
                if stub.mode == Mode.NEW and device.name in stub.reading:
                    stub.push_new(device, now)
