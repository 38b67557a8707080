"""A whole robot behind a device server, assembled from a configuration file (TOML; the
default is ``dav/server/data/dav.toml``): the simulated world, the CAN buses with their
simulated ACUs and CANPC (or a real CANPC's address), the devices, and the server.
"""

from __future__ import annotations

import importlib
import tomllib
from importlib.resources import files
from pathlib import Path

from dav.server import drivers
from dav.server.can.acu import BodyPlant, SimulatedAcu
from dav.server.can.bus import CanNetwork
from dav.server.can.gateway import Gateway
from dav.server.can.joints import JointGroup
from dav.server.can.layout import layout
from dav.server.devices import Device
from dav.server.hardware import SimulatedRobot
from dav.server.lifecycle import Running
from dav.server.server import DeviceServer
from dav.world.load import load_world

DRIVERS: dict[str, type[Device]] = {
    c.driver: c
    for c in (
        drivers.Laser,
        drivers.Base,
        drivers.Clock,
        drivers.Truth,
        drivers.Camera,
        drivers.Microphone,
        JointGroup,
    )  # fmt: skip
}


class ConfigError(ValueError):
    """A configuration that cannot be served; the message names the file and the entry."""


BUILT_IN = ("dav", "navigation")  # the configurations in dav/server/data


def default_config(name: str = "dav") -> dict:
    """A built-in configuration: "dav" (every device) or "navigation" (no CAN side)."""
    if name not in BUILT_IN:
        raise ConfigError(f"no built-in configuration {name!r}: {', '.join(BUILT_IN)}")
    return tomllib.loads(files("dav.server").joinpath("data", f"{name}.toml").read_text())


def read_config(name_or_path: str) -> dict:
    """A built-in configuration by name, or a TOML file."""
    if name_or_path in BUILT_IN:
        return default_config(name_or_path)
    try:
        return tomllib.loads(Path(name_or_path).read_text())
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{name_or_path}: {e}") from None
    except OSError as e:
        raise ConfigError(f"{name_or_path}: {e.strerror}") from None


def address(text: str, where: str) -> tuple[str, int]:
    """("host", port) of "host:port"."""
    host, sep, port = str(text).rpartition(":")
    if not sep or not port.isdigit() or not 0 <= int(port) < 65536:
        raise ConfigError(f"{where}: expected HOST:PORT, got {text!r}")
    return host or "127.0.0.1", int(port)


def driver_class(name: str, where: str) -> type[Device]:
    if ":" in name:
        module, _, cls = name.partition(":")
        try:
            found = getattr(importlib.import_module(module), cls)
        except (ImportError, AttributeError) as e:
            raise ConfigError(f"{where}: driver {name!r}: {e}") from None
        if not (isinstance(found, type) and issubclass(found, Device)):
            raise ConfigError(f"{where}: driver {name!r} is not a Device")
        return found
    if name not in DRIVERS:
        raise ConfigError(f"{where}: unknown driver {name!r}; built in: {', '.join(DRIVERS)}")
    return DRIVERS[name]


class System(Running):
    """The assembled robot (see the module docstring); ``with System(config):`` runs it."""

    def __init__(self, config: dict, *, secret: bytes | None = None, source: str = "config"):
        world_cfg, can_cfg = config.get("world", {}), config.get("can", {})
        server_cfg = config.get("server", {})
        self.robot = SimulatedRobot(
            load_world(world_cfg.get("name", "msu-floor2")),
            seed=int(world_cfg.get("seed", 0)),
            lockstep=bool(world_cfg.get("lockstep", False)),
            step=float(world_cfg.get("step", 0.02)),
            dynamics=bool(world_cfg.get("dynamics", False)),
        )
        entries = config.get("device", [])
        self.network = self.gateway = self.plant = None
        self.acus: list[SimulatedAcu] = []
        joints_used = any(e.get("driver") == "joints" for e in entries)
        gateway_at = address(can_cfg.get("gateway", "127.0.0.1:0"), f"{source}: [can] gateway")
        if joints_used and gateway_at[1] == 0:
            self.network = CanNetwork(bitrate=layout().bitrate)
            self.plant = BodyPlant(self.robot)
            rate = float(can_cfg.get("feedback_rate", 100.0))
            self.acus = [SimulatedAcu(a, self.network, self.plant, feedback_rate=rate)
                         for a in layout().acus.values()]  # fmt: skip
            self.gateway = Gateway(self.network, bind=gateway_at, secret=secret)
            gateway_at = self.gateway.address
        devices = []
        for k, entry in enumerate(entries):
            where = f"{source}: device {k + 1} ({entry.get('name', '?')})"
            options = dict(entry)
            try:
                name, cls = options.pop("name"), driver_class(options.pop("driver"), where)
            except KeyError as e:
                raise ConfigError(f"{where}: missing {e}") from None
            if cls is JointGroup:
                options |= {"gateway": gateway_at, "secret": secret}
            elif issubclass(cls, drivers.WorldDevice) or cls is drivers.Clock:
                options["robot"] = self.robot
            try:
                devices.append(cls(name, **options))
            except (TypeError, ValueError) as e:
                raise ConfigError(f"{where}: {e}") from None
        self.server = DeviceServer(
            devices,
            bind=address(server_cfg.get("bind", "127.0.0.1:6665"), f"{source}: [server] bind"),
            secret=secret,
            period=float(server_cfg.get("period", 0.1)),
            timeout=float(server_cfg.get("timeout", 5.0)),
            name=f"dav: {self.robot.world.name}",
        )

    @property
    def address(self) -> tuple[str, int]:
        return self.server.address

    def start(self) -> System:
        if self.gateway is not None:
            self.gateway.start()
            for a in self.acus:
                a.start()
            self.plant.start()
        self.robot.start()
        self.server.start()
        return self

    def stop(self) -> None:
        self.server.stop()
        self.robot.stop()
        if self.gateway is not None:
            self.plant.stop()
            for a in self.acus:
                a.stop()
            self.gateway.stop()
