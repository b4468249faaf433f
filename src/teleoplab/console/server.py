"""The console's web server (aiohttp): the page, ``/ws``, ``/files/``, token and origin checks.

- ``GET /`` the experimenter's console (``static/index.html``, shipped as package data),
  ``GET /participant`` the participant's view (``static/participant.html``: the task only),
  ``GET /static/...`` their files, ``GET /ws`` the WebSocket (:class:`ConsoleHub`),
  ``GET /files/<session>/<path>`` files of ``--out`` (never a path outside it; a folder gets
  a page listing it), ``GET /sessions`` every run of every participant
  (:mod:`teleoplab.console.sessions`).
- Loopback hosts need no token, but the ``Host`` header must name the loopback or the
  address the console is bound to (a DNS rebinding page cannot reach the console). Any
  other host requires the token on every request (``?token=``; a correct one sets an
  HttpOnly cookie, so the page's own ``/static`` files load without it), else 401.
- The WebSocket handshake's ``Origin`` must be the server's own origin (plus the loopback
  names on loopback), else 403 before the upgrade. A missing Origin is accepted: browsers
  always send one, so only non-browser clients omit it, and they cannot be the cross-site
  page that the check is about.
- A connection must send its request headers within :data:`HEADER_TIMEOUT_S`; a WebSocket
  that has not said ``hello`` within :data:`~teleoplab.console.hub.HELLO_TIMEOUT_S` is closed
  (1008), so silent sockets cannot use up the :data:`~teleoplab.console.hub.MAX_CLIENTS` seats.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import ipaddress
import secrets
import signal
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

from aiohttp import web

from teleoplab.console.hub import MAX_CLIENTS, ConsoleHub
from teleoplab.console.messages import MAX_MESSAGE_BYTES
from teleoplab.console.sessions import folder_page, sessions_page

STATIC_DIR = Path(__file__).parent / "static"
TOKEN_COOKIE = "teleoplab_token"
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
# aiohttp closes (1009) above this; frames between 64 KiB and this get error/too_large.
WS_HARD_LIMIT_BYTES = 4 * MAX_MESSAGE_BYTES
WS_HEARTBEAT_S = 5.0  # WebSocket ping period; no pong within half of it closes the socket
# A connection must have sent its request's headers this long after it opened (or after its
# last response): a client that trickles headers (slowloris) cannot hold sockets open. An
# open WebSocket is not affected (its handler runs).
HEADER_TIMEOUT_S = 10.0
HUB_KEY = web.AppKey("hub", ConsoleHub)
SECURITY_KEY = web.AppKey("security", object)

Handler = Callable[[web.Request], Awaitable[web.StreamResponse]]
# The page and the results pages load nothing from elsewhere and run no inline script.
CONTENT_SECURITY_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
    "img-src 'self' data: blob:; media-src 'self' blob:; connect-src 'self'; "
    "object-src 'none'; base-uri 'none'; frame-ancestors 'none'; form-action 'none'"
)


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


@dataclass
class Security:
    """The server's address and token; ``port`` is filled in once the socket is bound."""

    host: str
    port: int = 0
    token: str | None = None
    extra_origins: tuple[str, ...] = field(default_factory=tuple)

    @property
    def loopback(self) -> bool:
        return is_loopback(self.host)

    def allowed_hosts(self) -> set[str]:
        """``Host`` values the console answers to: its own address, and on loopback also the
        loopback names (the console may be bound to any address of 127.0.0.0/8)."""
        own = _url_host(self.host)
        names = {*LOOPBACK_NAMES, own} if self.loopback else {own}
        return {f"{name}:{self.port}" for name in names}

    def allowed_origins(self, request: web.Request) -> set[str]:
        origins = {f"http://{h}" for h in self.allowed_hosts()} | set(self.extra_origins)
        if _wildcard(self.host):  # 0.0.0.0 / ::: whatever address the page was opened on
            origins.add(f"http://{request.host}")
        return origins

    def token_ok(self, request: web.Request) -> bool:
        if self.token is None:
            return True
        given = request.query.get("token") or request.cookies.get(TOKEN_COOKIE) or ""
        return hmac.compare_digest(given.encode(), self.token.encode())


def _url_host(host: str) -> str:
    return f"[{host}]" if ":" in host and not host.startswith("[") else host


def _wildcard(host: str) -> bool:
    return host in ("0.0.0.0", "::", "[::]", "")


def security_for(host: str, token: str | None) -> Security:
    """Loopback needs no token; any other host gets the given one or a random one."""
    if token is None and not is_loopback(host):
        token = secrets.token_urlsafe(16)
    return Security(host, token=token)


@web.middleware
async def _guard(request: web.Request, handler: Handler) -> web.StreamResponse:
    sec: Security = request.app[SECURITY_KEY]  # type: ignore[assignment]
    if sec.loopback and request.host not in sec.allowed_hosts():
        raise web.HTTPForbidden(text="this console answers only to its loopback address")
    if not sec.token_ok(request):
        raise web.HTTPUnauthorized(text="a token is required: open the address printed at start")
    response = await handler(request)
    if sec.token is not None and request.query.get("token") and not response.prepared:
        response.set_cookie(TOKEN_COOKIE, sec.token, httponly=True, samesite="Strict")
    if not response.prepared:
        response.headers.setdefault("X-Content-Type-Options", "nosniff")
        response.headers.setdefault("Cache-Control", "no-store")
        response.headers.setdefault("X-Frame-Options", "DENY")
        response.headers.setdefault("Content-Security-Policy", CONTENT_SECURITY_POLICY)
        response.headers.setdefault("Referrer-Policy", "no-referrer")  # the token is in URLs
    return response


async def _index(request: web.Request) -> web.StreamResponse:
    return web.FileResponse(STATIC_DIR / "index.html")


async def _participant(request: web.Request) -> web.StreamResponse:
    return web.FileResponse(STATIC_DIR / "participant.html")


async def _sessions(request: web.Request) -> web.StreamResponse:
    hub = request.app[HUB_KEY]
    text = await asyncio.to_thread(sessions_page, hub.out_dir)
    return web.Response(text=text, content_type="text/html")


async def _static(request: web.Request) -> web.StreamResponse:
    return _file_under(STATIC_DIR, request.match_info["path"])


async def _files(request: web.Request) -> web.StreamResponse:
    hub = request.app[HUB_KEY]
    rel = request.match_info["path"]
    folder = _path_under(hub.out_dir, rel)
    if folder is not None and folder.is_dir() and folder != hub.out_dir.resolve():
        if not rel.endswith("/"):  # relative links in the listing need the slash
            raise web.HTTPFound(f"/files/{rel}/")
        text = await asyncio.to_thread(folder_page, hub.out_dir.resolve(), folder)
        return web.Response(text=text, content_type="text/html")
    return _file_under(hub.out_dir, rel)


def _path_under(root: Path, rel: str) -> Path | None:
    """``root / rel`` resolved (links, ``..``) if it is inside ``root``, else None."""
    base = root.resolve()
    try:
        target = (base / rel).resolve()
    except (OSError, RuntimeError, ValueError):
        return None
    return target if target.is_relative_to(base) else None


def _file_under(root: Path, rel: str) -> web.FileResponse:
    """``root / rel`` if it is a file inside ``root`` (after resolving links and ``..``)."""
    target = _path_under(root, rel)
    if target is None or not target.is_file():
        raise web.HTTPNotFound()
    return web.FileResponse(target)


async def _websocket(request: web.Request) -> web.StreamResponse:
    sec: Security = request.app[SECURITY_KEY]  # type: ignore[assignment]
    origin = request.headers.get("Origin")
    if origin is not None and _origin_of(origin) not in sec.allowed_origins(request):
        raise web.HTTPForbidden(text=f"WebSocket from origin {origin!r} refused")
    if len(request.app[HUB_KEY].clients) >= MAX_CLIENTS:
        raise web.HTTPServiceUnavailable(text=f"at most {MAX_CLIENTS} pages at once")
    # A peer that vanished without closing (cable, sleep) is dropped after a missed ping, so a
    # dead driver cannot hold the driver's seat (its silence has already stopped the robot).
    ws = web.WebSocketResponse(max_msg_size=WS_HARD_LIMIT_BYTES, heartbeat=WS_HEARTBEAT_S)
    await ws.prepare(request)
    await request.app[HUB_KEY].serve(ws)
    return ws


def _origin_of(origin: str) -> str:
    parts = urlsplit(origin.strip().lower())
    return f"{parts.scheme}://{parts.netloc}" if parts.scheme and parts.netloc else origin


def make_app(hub: ConsoleHub, security: Security) -> web.Application:
    app = web.Application(middlewares=[_guard], client_max_size=1024**2)
    app[HUB_KEY] = hub
    app[SECURITY_KEY] = security
    app.router.add_get("/", _index)
    app.router.add_get("/participant", _participant)
    app.router.add_get("/sessions", _sessions)
    app.router.add_get("/static/{path:.+}", _static)
    app.router.add_get("/files/{path:.+}", _files)
    app.router.add_get("/ws", _websocket)

    async def _close(app: web.Application) -> None:
        await hub.shutdown()

    app.on_shutdown.append(_close)
    return app


@dataclass
class RunningConsole:
    """A started server: its address, and how to stop it."""

    runner: web.AppRunner
    hub: ConsoleHub
    security: Security

    @property
    def url(self) -> str:
        sec = self.security
        base = f"http://{_url_host(sec.host)}:{sec.port}/"
        return base + (f"?token={sec.token}" if sec.token else "")

    async def close(self) -> None:
        await self.runner.cleanup()


async def start_console(
    hub: ConsoleHub, *, host: str = "127.0.0.1", port: int = 0, token: str | None = None
) -> RunningConsole:
    """Bind and start serving (port 0: any free port); returns once it accepts connections."""
    security = security_for(host, token)
    app = make_app(hub, security)
    # aiohttp's keep-alive timer runs from the connection's start and closes it while no
    # complete request has arrived: the request-header timeout
    runner = web.AppRunner(
        app, handle_signals=False, access_log=None, keepalive_timeout=HEADER_TIMEOUT_S
    )
    await runner.setup()
    site = web.TCPSite(runner, host, port)
    await site.start()
    security.port = int(runner.addresses[0][1])
    return RunningConsole(runner, hub, security)


async def serve_forever(console: RunningConsole) -> None:
    """Serve until cancelled (Ctrl-C) or SIGTERM; then stop the running activity safely (the
    robot ramped to a stop, its log closed) and close every socket."""
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    with contextlib.suppress(*_NO_SIGNAL_HANDLERS):
        loop.add_signal_handler(signal.SIGTERM, stop.set)
    try:
        await stop.wait()
    finally:
        with contextlib.suppress(*_NO_SIGNAL_HANDLERS):
            loop.remove_signal_handler(signal.SIGTERM)
        await console.close()


# asyncio has no signal handlers on Windows (NotImplementedError), nor in a loop that is not
# the main thread's (RuntimeError, ValueError: a test serving from a thread); there SIGTERM
# keeps its default and Ctrl-C or cancelling still stops the console
_NO_SIGNAL_HANDLERS = (NotImplementedError, RuntimeError, ValueError)


__all__ = [
    "RunningConsole",
    "Security",
    "is_loopback",
    "make_app",
    "security_for",
    "serve_forever",
    "start_console",
]
