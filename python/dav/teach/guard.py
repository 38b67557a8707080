"""Who may reach the teaching server: Host, Origin and token checks on every request.

Browsers let any page open a WebSocket to ``ws://127.0.0.1:8000`` (the same-origin rule does
not apply to WebSockets), and a rebinding DNS name can make a foreign page look same-origin. So
every HTTP request and every WebSocket handshake must name, in its ``Host`` header, the host and
port the server serves (loopback names are one host); a handshake must carry an ``Origin`` that is
that same host; and, when a token is set (always, beyond loopback), the token must come with the
request as ``?token=...`` (Jupyter's URL), an ``Authorization: token ...`` header or the cookie
the page is given on its first visit. Anything else is answered 403, before the app sees it.
A server bound to every interface (``0.0.0.0``, ``::``) cannot know each name it is reached by,
so there any host name passes the Host check and the (then required) token is what protects it.
"""

from __future__ import annotations

import hmac
import secrets
from collections.abc import Iterable
from http.cookies import SimpleCookie
from urllib.parse import parse_qs, urlsplit

from dav.net import LOOPBACK_NAMES, is_loopback

WILDCARDS = frozenset({"0.0.0.0", "::", ""})
COOKIE = "dav_token"


def new_token() -> str:
    return secrets.token_urlsafe(24)


def _split_host(value: str) -> tuple[str, int | None] | None:
    """``'[::1]:8000'`` -> ``('::1', 8000)``; None when it does not parse."""
    try:
        parts = urlsplit("//" + value)
        return (parts.hostname or "").lower(), parts.port
    except ValueError:
        return None


class Guard:
    """ASGI middleware: refuses requests whose Host, Origin or token is not the server's own.

    Parameters
    ----------
    app : ASGI app
        The app behind the guard.
    host, port : str, int
        What the server serves; a loopback host accepts every loopback name.
    token : str or None
        The secret a request must carry; None only on loopback.
    """

    def __init__(self, app, *, host: str, port: int, token: str | None):
        if token is None and not is_loopback(host):
            raise ValueError(f"serving on {host} (not loopback) needs a token")
        self.app, self.port, self.token = app, port, token
        names: Iterable[str] = LOOPBACK_NAMES if is_loopback(host) else ()
        bare = host.lower().strip("[]")
        self.hosts = None if bare in WILDCARDS else frozenset({bare, *names})

    def _host_ok(self, value: str | None) -> bool:
        parsed = _split_host(value or "")
        if parsed is None or parsed[1] != self.port or not parsed[0]:
            return False
        return self.hosts is None or parsed[0] in self.hosts

    def _origin_ok(self, origin: str | None, host: str) -> bool:
        """The page that opens a WebSocket must come from this very host and port."""
        if origin is None:
            return False
        parts = urlsplit(origin)
        return parts.scheme in ("http", "https") and parts.netloc.lower() == host.lower()

    def _token_ok(self, scope: dict, headers: dict[str, str]) -> bool:
        if self.token is None:
            return True
        offered = parse_qs(scope.get("query_string", b"").decode("latin-1")).get("token", [])
        auth = headers.get("authorization", "")
        if auth.lower().startswith("token "):
            offered.append(auth[6:].strip())
        cookie = SimpleCookie()
        cookie.load(headers.get("cookie", ""))
        if COOKIE in cookie:
            offered.append(cookie[COOKIE].value)
        return any(hmac.compare_digest(t.encode(), self.token.encode()) for t in offered)

    def refusal(self, scope: dict) -> str | None:
        """Why this request is refused, or None when it may pass."""
        headers = {k.decode("latin-1"): v.decode("latin-1") for k, v in scope["headers"]}
        if not self._host_ok(headers.get("host")):
            return f"Host {headers.get('host')!r} is not this server"
        if scope["type"] == "websocket" and not self._origin_ok(
            headers.get("origin"), headers["host"]
        ):
            return f"Origin {headers.get('origin')!r} is not this server's page"
        if not self._token_ok(scope, headers):
            return "a valid token is required (open the URL the server printed)"
        return None

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        reason = self.refusal(scope)
        if reason is None:
            if scope["type"] == "http" and self.token is not None:
                send = self._with_cookie(send)
            return await self.app(scope, receive, send)
        if scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 1008, "reason": reason})
            return
        body = f"403 Forbidden: {reason}\n".encode()
        await send(
            {
                "type": "http.response.start",
                "status": 403,
                "headers": [(b"content-type", b"text/plain; charset=utf-8")],
            }
        )
        await send({"type": "http.response.body", "body": body})

    def _with_cookie(self, send):
        """The token as an HttpOnly, same-site cookie, so a reload without ``?token`` works."""
        cookie = f"{COOKIE}={self.token}; HttpOnly; SameSite=Strict; Path=/".encode()

        async def sending(message):
            if message["type"] == "http.response.start":
                message = dict(message)
                message["headers"] = [*message.get("headers", []), (b"set-cookie", cookie)]
            await send(message)

        return sending
