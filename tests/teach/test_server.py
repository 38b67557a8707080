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


def test_commands_reach_the_session(hub):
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
