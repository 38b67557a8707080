"""The teaching server refuses foreign pages, foreign hosts, missing tokens and paths out of its
folder: a real uvicorn server on loopback, a real WebSocket client, real files."""

import asyncio
import json
import socket
import threading
import time
import urllib.error
import urllib.request

import pytest
import uvicorn
import websockets

from dav.teach.guard import Guard, is_loopback
from dav.teach.server import create_app
from dav.teach.session import Session

IMPOSE = {"type": "impose", "v": 0.5, "omega": 0.0}
IMPOSED = {"type": "imposed", "v": 0.5, "omega": 0.0}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def serving(tmp_path):
    """Starts a server; yields ``start(token=None) -> (session, port)``."""
    servers = []

    def start(token=None):
        session = Session("msu-floor2", folder=tmp_path / "session")
        port = free_port()
        app = create_app(session, host="127.0.0.1", port=port, token=token)
        server = uvicorn.Server(
            uvicorn.Config(app, host="127.0.0.1", port=port, log_level="critical")
        )
        thread = threading.Thread(target=server.run, daemon=True)
        thread.start()
        servers.append((server, thread))
        deadline = time.monotonic() + 20
        while not server.started:
            assert time.monotonic() < deadline, "the server did not start"
            time.sleep(0.05)
        return session, port

    yield start
    for server, thread in servers:
        server.should_exit = True
        thread.join(10)


def http_status(url: str, headers: dict | None = None) -> int:
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers or {})) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code


def talk(uri: str, origin: str | None, messages=()) -> list[dict]:
    """Opens a WebSocket as a page from ``origin`` would, sends ``messages`` and returns the
    replies (the scene and state broadcasts left out)."""

    async def run():
        async with websockets.connect(uri, origin=origin, open_timeout=5) as ws:
            replies = []
            for m in messages:
                await ws.send(json.dumps(m))
                for _ in range(200):  # state broadcasts come at 10 Hz; a reply comes first
                    reply = json.loads(await asyncio.wait_for(ws.recv(), 5))
                    if reply["type"] not in ("scene", "state"):
                        replies.append(reply)
                        break
            return replies

    return asyncio.run(run())


def refused_status(uri: str, origin: str | None) -> int:
    with pytest.raises(websockets.exceptions.InvalidStatus) as e:
        talk(uri, origin)
    return e.value.response.status_code


def handshake_status(port: int, host: str, origin: str) -> int:
    """The status of a WebSocket handshake written by hand with the given Host and Origin."""
    request = (
        f"GET /ws HTTP/1.1\r\nHost: {host}\r\nOrigin: {origin}\r\nUpgrade: websocket\r\n"
        "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
        "Sec-WebSocket-Version: 13\r\n\r\n"
    )
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(request.encode())
        return int(s.recv(1024).split(b" ")[1])


def test_a_websocket_from_a_foreign_origin_is_refused(serving):
    _, port = serving()
    uri = f"ws://127.0.0.1:{port}/ws"
    assert refused_status(uri, "http://evil.example") == 403
    assert refused_status(uri, f"http://evil.example:{port}") == 403
    assert refused_status(uri, f"http://127.0.0.1:{port + 1}") == 403
    assert refused_status(uri, None) == 403  # no Origin at all
    # the page's own origin, under any loopback name it was opened by, is let in
    assert talk(uri, f"http://127.0.0.1:{port}", [IMPOSE]) == [IMPOSED]
    assert talk(f"ws://localhost:{port}/ws", f"http://localhost:{port}", [IMPOSE]) == [IMPOSED]


def test_a_foreign_host_header_is_refused_dns_rebinding(serving):
    _, port = serving()
    base = f"http://127.0.0.1:{port}/"
    assert http_status(base) == 200
    assert http_status(base, {"Host": f"localhost:{port}"}) == 200
    assert http_status(base, {"Host": f"rebind.example:{port}"}) == 403
    assert http_status(base + "api/state", {"Host": f"rebind.example:{port}"}) == 403
    # a rebound page is same-origin with itself: Origin and Host agree, the host is foreign
    host = f"rebind.example:{port}"
    assert handshake_status(port, host, f"http://{host}") == 403
    assert handshake_status(port, f"127.0.0.1:{port}", f"http://127.0.0.1:{port}") == 101


def test_a_page_cannot_save_or_load_outside_the_session_folder(serving, tmp_path):
    session, port = serving()
    session.paused = True  # the server's cycle stands still: the brain's count is ours
    session.impose(0.5, 0.0)
    session.cycle()  # at least one sample, so that a save writes a file
    learned = session.brain.samples
    outside = tmp_path / "outside.dav"
    (tmp_path / "session" / "link").symlink_to(tmp_path)
    (tmp_path / "session" / "out.dav").symlink_to(outside)
    attempts = [
        {"type": "save", "path": str(outside)},
        {"type": "save", "name": str(outside)},
        {"type": "save", "name": "../outside.dav"},
        {"type": "save", "name": "link/outside.dav"},
        {"type": "save", "name": "out.dav"},
        {"type": "save", "name": ".."},
        {"type": "load", "name": "/etc/passwd"},
        {"type": "load", "path": "/etc/passwd"},
    ]
    origin = f"http://127.0.0.1:{port}"
    replies = talk(f"ws://127.0.0.1:{port}/ws", origin, attempts)
    assert [r["type"] for r in replies] == ["error"] * len(attempts)
    assert "not by a path" in replies[0]["message"] and "not a path" in replies[1]["message"]
    assert "out of the session folder" in replies[4]["message"]
    assert not outside.exists()
    assert session.brain.samples == learned  # nothing learned was lost
    # a plain file name is saved in the folder and loads back
    ok = talk(
        f"ws://127.0.0.1:{port}/ws",
        origin,
        [{"type": "save", "name": "mine.dav"}, {"type": "load", "name": "mine.dav"}],
    )
    assert ok == [
        {"type": "saved", "name": "mine.dav", "samples": learned},
        {"type": "loaded", "name": "mine.dav", "samples": learned},
    ]
    assert (tmp_path / "session" / "mine.dav").is_file()


def test_with_a_token_every_request_must_carry_it(serving):
    _, port = serving(token="s3cret-token")
    base = f"http://127.0.0.1:{port}/"
    origin = f"http://127.0.0.1:{port}"
    assert http_status(base) == 403
    assert http_status(base + "?token=wrong") == 403
    assert http_status(base + "api/state") == 403
    assert http_status(base + "?token=s3cret-token") == 200
    assert http_status(base + "api/state", {"Authorization": "token s3cret-token"}) == 200
    assert http_status(base, {"Cookie": "dav_token=s3cret-token"}) == 200
    assert refused_status(f"ws://127.0.0.1:{port}/ws", origin) == 403
    assert refused_status(f"ws://127.0.0.1:{port}/ws?token=wrong", origin) == 403
    assert talk(f"ws://127.0.0.1:{port}/ws?token=s3cret-token", origin, [IMPOSE]) == [IMPOSED]


def test_the_first_visit_with_the_token_leaves_a_cookie_for_reloads(serving):
    _, port = serving(token="abc")
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/?token=abc") as r:
        cookie = r.headers["set-cookie"]
    assert cookie.startswith("dav_token=abc;") and "HttpOnly" in cookie
    assert "SameSite=Strict" in cookie


def test_beyond_loopback_a_token_is_required():
    with pytest.raises(ValueError, match="needs a token"):
        Guard(None, host="0.0.0.0", port=8000, token=None)
    with pytest.raises(ValueError, match="needs a token"):
        Guard(None, host="192.0.2.7", port=8000, token=None)
    assert is_loopback("127.0.0.1") and is_loopback("127.8.9.1") and is_loopback("::1")
    assert is_loopback("localhost") and not is_loopback("0.0.0.0")
    assert not is_loopback("192.0.2.7") and not is_loopback("example.org")


def test_a_wildcard_bind_accepts_any_host_name_but_only_same_origin_pages():
    guard = Guard(None, host="0.0.0.0", port=8000, token="t")

    def scope(kind, host, origin=None, query=b"token=t"):
        headers = [(b"host", host.encode())]
        if origin:
            headers.append((b"origin", origin.encode()))
        return {"type": kind, "headers": headers, "query_string": query}

    assert guard.refusal(scope("http", "robot.lab:8000")) is None
    assert "token" in guard.refusal(scope("http", "robot.lab:8000", query=b""))
    assert "Host" in guard.refusal(scope("http", "robot.lab:9000"))
    ws_ok = scope("websocket", "robot.lab:8000", "http://robot.lab:8000")
    assert guard.refusal(ws_ok) is None
    ws_foreign = scope("websocket", "robot.lab:8000", "http://evil.example:8000")
    assert "Origin" in guard.refusal(ws_foreign)
