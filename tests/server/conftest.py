import pytest

from dav.server.system import System, default_config


@pytest.fixture
def serve():
    """serve(config="navigation", **world) -> a running System on a free loopback port,
    stopped at the end of the test; ``timeout`` and ``secret`` go to the server."""
    running = []

    def start(config="navigation", *, timeout=5.0, secret=None, bind="127.0.0.1:0", **world):
        cfg = default_config(config)
        cfg["server"] |= {"bind": bind, "timeout": timeout}
        cfg["world"] |= world
        system = System(cfg, secret=secret).start()
        running.append(system)
        return system

    yield start
    for system in running:
        system.stop()
