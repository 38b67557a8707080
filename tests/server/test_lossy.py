"""Through 20 % loss and 20 % reordering each way: fresh data keeps coming, commands arrive."""

import threading
import time

import numpy as np

from dav.server import Client, Mode
from tests.server.lossy import LossyProxy


def test_data_stays_fresh_and_commands_arrive_through_a_lossy_network(serve):
    system = serve()
    proxy = LossyProxy(system.address, loss=0.2, reorder=0.2, seed=7)
    try:
        with Client(proxy.address, mode=Mode.ALL, rate=20, timeout=0.1, tries=30) as c:
            c.open("laser")
            c.open("base", "rw")
            start = c.wait_for("base", timeout=5.0).value[0]
            t_end = time.monotonic() + 3.0
            # pushes are counted on their own thread: a command's retries block this one
            arrivals = []
            watcher = threading.Thread(target=_watch, args=(c, t_end, arrivals))
            watcher.start()
            while time.monotonic() < t_end:
                c.command("base", [0.3, 0.0])  # retried until acknowledged
                time.sleep(0.1)
            watcher.join()
            laser_age = time.time_ns() - c.read("laser").stamp
            moved = c.read("base").value[0] - start
            received = c.received
    finally:
        proxy.close()
    total = proxy.dropped + proxy.delayed + proxy.passed  # the network was as bad as it says
    assert 0.12 < proxy.dropped / total < 0.28 and 0.12 < proxy.delayed / total < 0.28
    assert received > 0.5 * 3.0 * 20  # of about 60 pushes, 20 % lost
    assert np.diff(arrivals).max() < 0.5  # no long silence
    assert laser_age < 0.5e9  # the newest scan is recent (8 Hz laser)
    assert system.server.devices["base"].command.read().value.tolist() == [0.3, 0.0]
    assert moved > 0.5  # 0.3 m/s for 3 s, held up only by the lost commands


def _watch(client: Client, t_end: float, arrivals: list) -> None:
    """Appends the time of every poll (5 ms apart) that finds a new push."""
    seen = client.received
    while time.monotonic() < t_end:
        if client.received > seen:
            seen = client.received
            arrivals.append(time.monotonic())
        time.sleep(0.005)
