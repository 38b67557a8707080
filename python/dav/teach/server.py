"""The teaching UI's web server (Starlette + uvicorn + WebSockets).

The robot's 10 Hz mental cycle runs as an asyncio task whatever the browsers do; every cycle
the new state goes to every open page over ``/ws``. A page sends commands as JSON
(``{"type": "impose_point", "x": .., "y": ..}``, ``impose``, ``release``, ``reward``,
``pause``, ``resume``, ``step``, ``reset``, ``teacher``, ``speed``, ``save``, ``load``); several
pages can watch, and one teaches at a time: the first to send a command holds the session until
it closes or has been silent for ``TEACHER_TIMEOUT`` seconds. The brain is autosaved every
``AUTOSAVE`` seconds and when the server stops (Ctrl-C included).

Only the server's own page reaches it (:mod:`dav.teach.guard`: Host, Origin, token), and a page
names brains by file name inside the session folder, never by path.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import json
import time
from importlib import resources

from starlette.applications import Starlette
from starlette.responses import HTMLResponse, JSONResponse
from starlette.routing import Route, WebSocketRoute
from starlette.websockets import WebSocket, WebSocketDisconnect

from dav.teach.guard import Guard
from dav.teach.session import Session

CYCLE = 0.1  # the mental cycle (s)
AUTOSAVE = 30.0  # seconds between autosaves
TEACHER_TIMEOUT = 10.0  # seconds of silence after which another page may teach
SPEEDS = (1, 2, 5, 10)  # simulated time against wall time
BUDGET = 0.8  # the share of a 0.1 s tick the cycles of one tick may take


class Hub:
    """The session, the pages watching it and who is teaching."""

    def __init__(self, session: Session):
        self.session = session
        self.pages: dict[int, WebSocket] = {}
        self.teacher: int | None = None
        self._last_command = 0.0
        self._ids = itertools.count(1)
        self.speed = 1  # mental cycles per 0.1 s of wall time (simulated time runs faster)
        self.delivered = 1.0  # simulated seconds per wall second, as measured
        self.tick_ms = 0.0  # what a tick's broadcast costs, besides its cycles
        self.notice = ""  # a word for the pages, e.g. why the speed was lowered

    def speeds(self) -> list[int]:
        """The speeds this machine can deliver: those whose cycles fit in a tick's budget, as
        the cycles cost now (1 always)."""
        room = BUDGET * 1e3 * CYCLE - self.tick_ms
        cost = max(self.session.cycle_ms, 1e-3)
        return [s for s in SPEEDS if s == 1 or s * cost <= room]

    def may_teach(self, page: int) -> bool:
        free = self.teacher is None or time.monotonic() - self._last_command > TEACHER_TIMEOUT
        if self.teacher == page or free:
            self.teacher, self._last_command = page, time.monotonic()
            return True
        return False

    def command(self, page: int, msg: dict) -> dict | None:
        """Applies one command; returns a reply for the page, if any."""
        kind = msg.get("type")
        if not self.may_teach(page):
            return {"type": "error", "message": "another page is teaching; watch or wait"}
        s = self.session
        try:
            if kind == "impose_point":
                v, w = s.impose_point(float(msg["x"]), float(msg["y"]))
                return {"type": "imposed", "v": v, "omega": w}
            if kind == "impose":
                v, w = s.impose(float(msg["v"]), float(msg["omega"]))
                return {"type": "imposed", "v": v, "omega": w}
            if kind == "release":
                s.release()
            elif kind == "reward":
                s.reward(float(msg["r"]))
            elif kind in ("pause", "resume"):
                s.paused = kind == "pause"
            elif kind == "step":
                s.paused = True
                s.cycle()
            elif kind == "reset":
                s.reset()
            elif kind == "teacher":
                s.set_teacher(bool(msg["on"]))
            elif kind == "speed":
                speed = int(msg["speed"])
                if speed not in SPEEDS:
                    raise ValueError(f"speed must be one of {SPEEDS}, got {speed}")
                if speed not in self.speeds():
                    raise ValueError(
                        f"speed {speed}x is more than this machine delivers now (a cycle takes "
                        f"{self.session.cycle_ms:.1f} ms; up to {max(self.speeds())}x)"
                    )
                self.speed = speed
                self.notice = ""
            elif kind in ("save", "load") and "path" in msg:
                raise ValueError("a page names a brain by its file name ('name'), not by a path")
            elif kind == "save":
                name = msg.get("name")
                target = s.save(s.brain_file(name) if name else None)
                return {"type": "saved", "name": target.name, "samples": s.brain.samples}
            elif kind == "load":
                s.load(s.brain_file(msg["name"]))
                return {"type": "loaded", "name": msg["name"], "samples": s.brain.samples}
            else:
                return {"type": "error", "message": f"unknown command {kind!r}"}
        except (KeyError, TypeError, ValueError, OSError) as e:
            return {"type": "error", "message": f"{kind}: {e}"}
        return None

    def state(self, page: int, snapshot: dict | None = None) -> str:
        """The state message for one page (``snapshot``: the session's, if already taken)."""
        teaching = "you" if self.teacher == page else ("other" if self.teacher else "nobody")
        snap = (snapshot or self.session.snapshot()) | {
            "type": "state",
            "teaching": teaching,
            "speed": self.speed,
            "speeds": self.speeds(),
            "delivered": round(self.delivered, 2),
            "notice": self.notice,
        }
        return json.dumps(snap, separators=(",", ":"))

    async def broadcast(self) -> None:
        if not self.pages:
            return
        t0 = time.perf_counter()
        snapshot = self.session.snapshot()  # once per tick, however many pages watch
        for page, ws in list(self.pages.items()):
            try:
                await ws.send_text(self.state(page, snapshot))
            except (WebSocketDisconnect, RuntimeError):
                self.leave(page)
        ms = 1e3 * (time.perf_counter() - t0)
        self.tick_ms = ms if self.tick_ms == 0 else 0.9 * self.tick_ms + 0.1 * ms

    def keep_pace(self, sim_seconds: float, wall_seconds: float) -> None:
        """Measures the speed delivered, and lowers the speed asked when the cycles have grown
        too slow for it (the tree grows; the teacher's checks cost), saying so."""
        if wall_seconds > 0:
            now = sim_seconds / wall_seconds
            self.delivered = 0.8 * self.delivered + 0.2 * now
        offered = self.speeds()
        if self.speed not in offered:
            self.notice = (
                f"speed lowered from {self.speed}x to {max(offered)}x: a cycle now takes "
                f"{self.session.cycle_ms:.1f} ms"
            )
            self.speed = max(offered)

    def join(self, ws: WebSocket) -> int:
        """Registers a page; returns its number."""
        page = next(self._ids)
        self.pages[page] = ws
        return page

    def leave(self, page: int) -> None:
        self.pages.pop(page, None)
        if self.teacher == page:
            self.teacher = None

    async def run(self) -> None:
        """The 10 Hz mental cycle, on deadlines so that slow pages never slow the robot."""
        loop = asyncio.get_running_loop()
        deadline = loop.time()
        saved = loop.time()
        last, sim_last = loop.time(), self.session.sim.time
        while True:
            for _ in range(self.speed if not self.session.paused else 0):
                self.session.cycle()
            await self.broadcast()
            now = loop.time()
            if not self.session.paused:
                self.keep_pace(self.session.sim.time - sim_last, now - last)
            last, sim_last = now, self.session.sim.time
            if loop.time() - saved >= AUTOSAVE:
                self.session.save()
                saved = loop.time()
            deadline += CYCLE
            delay = deadline - loop.time()
            if delay < -CYCLE:  # fell behind (a long save): start afresh, never burst
                deadline, delay = loop.time(), 0.0
            await asyncio.sleep(max(delay, 0.0))


def create_app(
    session: Session, *, host: str = "127.0.0.1", port: int = 8000, token: str | None = None
) -> Guard:
    """The teaching app behind its :class:`~dav.teach.guard.Guard` for ``host:port``."""
    hub = Hub(session)
    page = resources.files("dav.teach").joinpath("static/index.html").read_text()

    async def index(request):
        return HTMLResponse(page)

    async def state(request):
        return JSONResponse(session.snapshot() | {"scene": session.scene()})

    async def socket(ws: WebSocket):
        await ws.accept()
        me = hub.join(ws)
        await ws.send_text(json.dumps({"type": "scene", "page": me} | session.scene()))
        try:
            while True:
                try:
                    msg = json.loads(await ws.receive_text())
                except json.JSONDecodeError as e:
                    await ws.send_text(json.dumps({"type": "error", "message": f"bad JSON: {e}"}))
                    continue
                reply = hub.command(me, msg if isinstance(msg, dict) else {})
                if reply is not None:
                    await ws.send_text(json.dumps(reply))
        except WebSocketDisconnect:
            pass
        finally:
            hub.leave(me)

    @contextlib.asynccontextmanager
    async def lifespan(app):
        task = asyncio.create_task(hub.run())
        try:
            yield
        finally:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task
            session.close()

    app = Starlette(
        routes=[Route("/", index), Route("/api/state", state), WebSocketRoute("/ws", socket)],
        lifespan=lifespan,
    )
    app.state.hub = hub
    return Guard(app, host=host, port=port, token=token)


def serve(
    session: Session,
    host: str = "127.0.0.1",
    port: int = 8000,
    *,
    token: str | None = None,
    seconds: float | None = None,
) -> None:
    """Serves the teaching UI until Ctrl-C (or for ``seconds``); the brain is saved on the way
    out."""
    import threading

    import uvicorn

    app = create_app(session, host=host, port=port, token=token)
    server = uvicorn.Server(uvicorn.Config(app, host=host, port=port, log_level="warning"))
    if seconds is not None:
        timer = threading.Timer(seconds, lambda: setattr(server, "should_exit", True))
        timer.daemon = True
        timer.start()
    server.run()
