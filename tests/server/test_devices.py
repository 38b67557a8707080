"""Latest-value buffers and the device threads around them."""

import threading

import numpy as np
import pytest

from dav.server.devices import Device, Latest
from dav.server.protocol import Code, ProtocolError


def test_latest_keeps_only_the_newest_value_and_counts_updates():
    b = Latest()
    assert b.read() is None
    for k in range(3):
        b.write(np.full(2, k), time_s=0.1 * k)
    first, second = b.read(), b.read()
    assert first is second and first.update == 3 and first.value.tolist() == [2, 2]
    assert first.time == pytest.approx(0.2)
    with pytest.raises(ValueError, match="read-only"):
        first.value[0] = 9  # a snapshot cannot be changed under its readers


def test_a_value_written_is_a_copy_of_the_writers_array():
    b, a = Latest(), np.zeros(3)
    b.write(a, 0.0)
    a[:] = 7
    assert b.read().value.tolist() == [0, 0, 0]


def test_no_reader_ever_sees_a_torn_value():
    """A writer fills each value with its update count; a reader checks every element of
    every snapshot it sees agrees with the others and with the count."""
    b, stop, torn = Latest(), threading.Event(), []

    def writer():
        k = 0
        while not stop.is_set():
            k += 1
            b.write(np.full(1000, k), 0.0)

    def reader():
        while not stop.is_set():
            s = b.read()
            if s is not None and not (s.value == s.update).all():
                torn.append(s.update)

    threads = [threading.Thread(target=writer)] + [threading.Thread(target=reader) for _ in "ab"]
    for t in threads:
        t.start()
    threading.Event().wait(0.3)
    stop.set()
    for t in threads:
        t.join()
    assert b.read().update > 100 and torn == []


def test_wait_returns_a_newer_snapshot_or_times_out():
    b = Latest()
    assert b.wait(0, timeout=0.01) is None
    threading.Timer(0.02, b.write, [np.ones(1), 0.0]).start()
    assert b.wait(0, timeout=2.0).update == 1
    assert b.wait(1, timeout=0.01).update == 1  # nothing newer: the same one


class Counter(Device):
    driver = "counter"
    command_fields, command_shape = "value", (1,)

    def __init__(self, name, **options):
        super().__init__(name, **options)
        self.seen = []

    def act(self, command):
        if command[0] < 0:
            raise RuntimeError("the motor is on fire")
        self.seen.append(float(command[0]))

    def sample(self):
        return np.array([len(self.seen)]), 0.0


def test_commands_are_checked_for_shape_and_finiteness():
    d = Counter("c", rate=10)
    with pytest.raises(ProtocolError, match=r"shape \(1,\) \(value\), got \(2,\)") as e:
        d.check(np.zeros(2))
    assert e.value.code == Code.BAD_COMMAND
    with pytest.raises(ProtocolError, match="not finite"):
        d.check(np.array([np.nan]))
    assert d.check(np.array([1], dtype=np.int16)).dtype == np.float64


@pytest.mark.parametrize("rate", [0.0, -1.0, float("nan"), 5000.0])
def test_a_device_rate_outside_0_to_1000_hz_is_refused(rate):
    with pytest.raises(ValueError, match="rate must be in"):
        Counter("c", rate=rate)


def test_unknown_options_are_named():
    with pytest.raises(ValueError, match="unknown option.*colour"):
        Counter("c", rate=1, colour="red")


def test_a_failing_driver_is_counted_and_its_thread_carries_on():
    d = Counter("c", rate=1000)
    d.start()
    try:
        d.submit(np.array([-1.0]), 0.0)
        d.wait_acted()
        d.submit(np.array([2.0]), 0.0)
        d.wait_acted()
        assert d.errors == 1 and "on fire" in d.last_error and d.seen == [2.0]
        d.wait_sampled(d.samples + 1)
        assert d.data.read().value.tolist() == [1]
    finally:
        d.stop()
