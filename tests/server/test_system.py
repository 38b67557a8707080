"""Assembling a robot from a configuration file: errors name the file and the entry."""

import pytest

from dav.server.system import ConfigError, System, default_config, read_config


def nav(**changes):
    cfg = default_config("navigation")
    cfg["server"]["bind"] = "127.0.0.1:0"
    cfg.update(changes)
    return cfg


@pytest.mark.parametrize(
    "devices, problem",
    [
        ([{"name": "x", "driver": "sonar"}], r"device 1 \(x\): unknown driver 'sonar'"),
        ([{"driver": "laser"}], r"device 1 \(\?\): missing 'name'"),
        ([{"name": "l", "driver": "laser", "colour": 1}], r"unknown option.*colour"),
        ([{"name": "c", "driver": "camera", "size": [2, 2]}], "size must be within"),
        ([{"name": "x", "driver": "os:path"}], "is not a Device"),
        ([{"name": "x", "driver": "dav.nowhere:X"}], "No module named 'dav.nowhere'"),
    ],
)
def test_a_bad_device_entry_is_named(devices, problem):
    with pytest.raises(ConfigError, match=problem):
        System(nav(device=devices), source="my.toml")


def test_a_driver_of_ones_own_is_a_line_of_configuration():
    devices = [{"name": "time", "driver": "dav.server.drivers:Clock", "rate": 5.0}]
    system = System(nav(device=devices))
    try:
        assert system.server.devices["time"].rate == 5.0
    finally:
        system.server.sock.close()


def test_reading_configurations(tmp_path):
    assert [d["name"] for d in read_config("navigation")["device"]] == [
        "laser", "base", "clock", "truth"
    ]  # fmt: skip
    bad = tmp_path / "bad.toml"
    bad.write_text("[server\n")
    with pytest.raises(ConfigError, match="bad.toml: "):
        read_config(str(bad))
    with pytest.raises(ConfigError, match="missing.toml: No such file"):
        read_config(str(tmp_path / "missing.toml"))
    with pytest.raises(ConfigError, match=r"\[server\] bind: expected HOST:PORT"):
        System(nav(server={"bind": "nowhere"}), source="my.toml")


def test_the_default_configuration_has_the_thesis_s_devices():
    drivers = {d["name"]: d["driver"] for d in default_config()["device"]}
    assert drivers["laser"] == "laser" and drivers["base"] == "base"
    assert [n for n, d in drivers.items() if d == "camera"] == ["left_camera", "right_camera"]
    assert [n for n, d in drivers.items() if d == "joints"] == [
        "torso", "right_arm", "left_arm", "head", "hands", "wheels"
    ]  # fmt: skip
