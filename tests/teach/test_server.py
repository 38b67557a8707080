"""The server's command handling (the Hub), without a browser."""

import json

import pytest

from dav.teach import server
from dav.teach.server import Hub
from dav.teach.session import Session


@pytest.fixture
def hub(tmp_path):
    s = Session("msu-floor2", folder=tmp_path)
    yield Hub(s)
    s.recorder.close()


def test_only_the_speeds_this_machine_delivers_are_offered(hub):
    hub.session.cycle_ms = 30.0  # a slow cycle: 2 fit in the 80 ms budget of a tick, 5 do not
    assert hub.speeds() == [1, 2]
    reply = hub.command(1, {"type": "speed", "speed": 5})
    assert "more than this machine delivers" in reply["message"] and hub.speed == 1
    hub.session.cycle_ms = 5.0
    assert hub.speeds() == [1, 2, 5, 10]
    assert hub.command(1, {"type": "speed", "speed": 10}) is None and hub.speed == 10
    hub.session.cycle_ms = 12.0  # the cycles grew slower: 10 no longer fits
    hub.keep_pace(sim_seconds=0.6, wall_seconds=0.1)
    assert hub.speed == 5 and "lowered from 10x to 5x" in hub.notice
    assert json.loads(hub.state(1))["speeds"] == [1, 2, 5]


def test_the_history_records_learning_once_a_simulated_second(hub):
    s = hub.session
    for _ in range(35):
        s.cycle()
    points = list(s.history)
    assert [p["t"] for p in points] == [0.1, 1.1, 2.1, 3.1]
    assert points[-1]["samples"] == s.brain.samples > 0  # the scripted teacher taught
    assert 0 < points[-1]["corrected"] <= 1
    assert json.loads(hub.state(1))["point"] == points[-1]


def test_commands_reach_the_session(hub):
    hub.session.cycle_ms = 5.0  # as if cycles were cheap, so that 5x is offered
    assert hub.command(1, {"type": "teacher", "on": False}) is None
    assert hub.session.teacher_on is False
    reply = hub.command(1, {"type": "impose", "v": 2.0, "omega": -9.0})
    assert reply == {"type": "imposed", "v": 1.0, "omega": pytest.approx(-1.5707963)}  # clipped
    assert hub.command(1, {"type": "step"}) is None
    assert hub.session.paused and hub.session.brain.samples == 1
    assert hub.command(1, {"type": "speed", "speed": 5}) is None and hub.speed == 5
    state = json.loads(hub.state(1))
    assert state["teaching"] == "you" and state["speed"] == 5 and state["samples"] == 1


def test_bad_commands_get_a_reason_and_change_nothing(hub):
    assert "unknown command" in hub.command(1, {"type": "fly"})["message"]
    assert "speed must be one of" in hub.command(1, {"type": "speed", "speed": 3})["message"]
    assert "impose" in hub.command(1, {"type": "impose", "v": "fast"})["message"]
    assert "nothing has been learned" in hub.command(1, {"type": "reward", "r": 1})["message"]
    assert "load" in hub.command(1, {"type": "load", "path": "/no/such/brain"})["message"]
    assert hub.speed == 1 and hub.session.brain.samples == 0


def test_one_page_teaches_until_it_leaves_or_falls_silent(hub, monkeypatch):
    assert hub.command(1, {"type": "pause"}) is None
    assert "another page" in hub.command(2, {"type": "resume"})["message"]
    assert hub.session.paused
    assert json.loads(hub.state(2))["teaching"] == "other"
    monkeypatch.setattr(server, "TEACHER_TIMEOUT", 0.0)
    assert hub.command(2, {"type": "resume"}) is None  # page 1 fell silent
    assert not hub.session.paused
    monkeypatch.setattr(server, "TEACHER_TIMEOUT", 10.0)
    hub.leave(2)
    assert hub.command(1, {"type": "pause"}) is None
