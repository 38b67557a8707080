"""The device server over real UDP sockets on loopback, with the Python client."""

import socket
import time

import numpy as np
import pytest

from dav.server import Client, Mode, ServerError
from dav.server.protocol import Code, Header, Type, Writer, now_ns, pack


def test_list_names_every_device_with_its_driver_access_and_fields(serve):
    with Client(serve().address) as c:
        devices = {d.name: d for d in c.list_devices()}
    assert list(devices) == ["laser", "base", "clock", "truth"]
    assert devices["laser"].rate == 8.0 and devices["laser"].command_fields == ""
    assert devices["base"].access == 3 and "omega" in devices["base"].command_fields
    assert "ranges[361]" in devices["laser"].fields


def test_a_command_reaches_the_robot_and_its_odometry_comes_back(serve):
    system = serve()
    with Client(system.address) as c:
        c.open("base", "rw")
        for _ in range(10):
            c.command("base", [0.4, 0.0])
            time.sleep(0.05)
        start = c.wait_for("base").value[0]
        odometry = c.wait_for("base", c.read("base").update).value
    assert system.server.devices["base"].command.read().value.tolist() == [0.4, 0.0]
    assert odometry[0] > start  # it drove forward
    assert odometry[3] == pytest.approx(0.4, abs=0.05)  # at the commanded speed


def test_one_writer_at_a_time_any_number_of_readers(serve):
    address = serve().address
    with Client(address) as a, Client(address) as b:
        a.open("base", "w")
        with pytest.raises(ServerError, match=f"open for write by client {a.id}") as e:
            b.open("base", "w")
        assert e.value.code == Code.BUSY
        b.open("base", "r")  # reading is no conflict
        with pytest.raises(ServerError, match="open 'base' for write") as e:
            b.command("base", [0.1, 0.0])
        assert e.value.code == Code.NOT_OPEN
        a.close("base")
        b.open("base", "w")  # released


@pytest.mark.parametrize(
    "call, problem, code",
    [
        (lambda c: c.open("sonar"), "no device 'sonar'", Code.UNKNOWN_DEVICE),
        (lambda c: c.open("laser", "w"), "'laser' is read-only", Code.BAD_COMMAND),
        (lambda c: c.close("laser"), "'laser' is not open", Code.NOT_OPEN),
        (lambda c: c.command("clock", [0.1, 0]), "open 'clock' for write", Code.NOT_OPEN),
    ],
)
def test_refusals_name_the_problem(serve, call, problem, code):
    with Client(serve().address) as c:
        with pytest.raises(ServerError, match=problem) as e:
            call(c)
    assert e.value.code == code


def test_a_bad_command_is_refused_and_the_last_good_one_stands(serve):
    system = serve()
    with Client(system.address) as c:
        c.open("base", "w")
        c.command("base", [0.2, 0.1])
        for bad, problem in [([1.0, np.nan], "not finite"), ([1.0], r"shape \(2,\)")]:
            with pytest.raises(ServerError, match=problem):
                c.command("base", bad)
        assert system.server.devices["base"].command.read().value.tolist() == [0.2, 0.1]


def test_all_mode_repeats_old_data_new_mode_never_does_pull_mode_only_on_read(serve):
    address = serve().address
    with (
        Client(address, mode=Mode.ALL, rate=50) as every,
        Client(address, mode=Mode.NEW, rate=50) as fresh,
        Client(address, mode=Mode.PULL) as pull,
    ):
        seen = {id(c): [] for c in (every, fresh)}
        for c in (every, fresh, pull):
            c.open("laser")  # 8 Hz: slower than the 50 Hz pushes
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            for c in (every, fresh):
                rec = c.latest.get("laser")
                if rec is not None and c.received > len(seen[id(c)]):
                    seen[id(c)].append((c.received, rec.update))
            time.sleep(0.002)
        assert pull.received == 0 and pull.latest == {}
        assert pull.read("laser").update >= 1 and pull.received == 1
    assert every.received > 2 * fresh.received  # pushed every period, new or not
    updates = [u for _, u in seen[id(fresh)]]
    assert len(updates) == len(set(updates))  # never the same scan twice


def test_a_silent_client_is_dropped_and_its_write_lock_released(serve):
    system = serve(timeout=0.4)
    gone = Client(system.address)
    gone.open("base", "w")
    gone._shut()  # vanishes without a BYE
    with Client(system.address) as c:
        deadline = time.monotonic() + 3.0
        while True:
            try:
                c.open("base", "w")
                break
            except ServerError:
                assert time.monotonic() < deadline, "the lock was never released"
                time.sleep(0.05)
    assert system.server.stats["timeouts"] >= 1 and gone.id not in system.server.clients


def test_a_datagram_from_an_unknown_client_is_answered_with_an_error(serve):
    address = serve().address
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.settimeout(2.0)
        s.sendto(pack(Header(Type.LIST, 99, 1, now_ns()), b""), address)
        reply = s.recv(65535)
    assert reply[3] == Type.ERROR and b"client 99 is not connected" in reply


def test_beyond_loopback_only_with_a_secret(serve):
    with pytest.raises(ValueError, match="requires a shared secret"):
        serve(bind="0.0.0.0:0")
    assert serve(bind="0.0.0.0:0", secret=b"k").server.secret == b"k"


def test_with_a_secret_unsigned_and_replayed_datagrams_are_dropped(serve):
    system = serve(secret=b"sesame")
    with pytest.raises(TimeoutError):
        Client(system.address, tries=2, timeout=0.1)
    assert system.server.stats["unauthenticated"] == 2
    with Client(system.address, secret=b"sesame") as c:
        c.open("base", "w")
        command = Writer().str("base").array(np.array([0.3, 0.0])).done()
        seq = c._send(Type.COMMAND, command)
        captured = pack(Header(Type.COMMAND, c.id, seq, now_ns()), command, b"sesame")
        time.sleep(0.1)
        c.sock.send(captured)  # the same sequence number again: a replay
        time.sleep(0.1)
        assert system.server.stats["replayed"] == 1
        c.command("base", [0.1, 0.0])  # and the real client carries on
    assert system.server.stats["commands"] == 2


def test_a_hello_without_a_rate_gets_the_servers_period(serve):
    system = serve()
    system.server.period = 0.05  # 20 Hz
    with Client(system.address) as c:
        stub = system.server.clients[c.id]
        assert c.period == pytest.approx(0.05) and stub.rate == pytest.approx(20.0)
    with Client(system.address, rate=4.0) as c:
        assert system.server.clients[c.id].rate == pytest.approx(4.0)
