"""Fixtures for the console's end-to-end tests: a real `teleoplab console` and a real browser.

The server runs as a subprocess (`python -m teleoplab console`) on a free 127.0.0.1 port with
`--out` in the test's tmp_path, exactly as a person starts it; the browser is Debian's
Chromium (`/usr/bin/chromium`, installed by `.ci/run` with apt) driven headless by Playwright,
never Playwright's own browser download. Chromium is told to resolve nothing but 127.0.0.1.

Without Chromium or Playwright the tests skip with the reason, except on CI (`CI=true`),
where a missing browser fails them: CI must really run them. Every page records its console
errors and uncaught exceptions; a test that leaves any it did not expect fails.
"""

from __future__ import annotations

import importlib.util
import os
import queue
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlsplit

import pytest

import teleoplab

CHROMIUM = Path("/usr/bin/chromium")
# Issue 8: talk to nothing but loopback (no updates, no sync, no DNS except 127.0.0.1).
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
]
SERVER_START_TIMEOUT_S = 30.0
SERVER_STOP_TIMEOUT_S = 10.0
VIEWPORT = {"width": 1280, "height": 800}
_ADDRESS = re.compile(r"http://[0-9A-Za-z.\-]+:\d+/?\S*")
_SRC = Path(teleoplab.__file__).resolve().parents[1]


def _missing_browser_reason() -> str | None:
    if importlib.util.find_spec("playwright") is None:
        return "playwright is not installed (pip install -e '.[test]')"
    if not os.access(CHROMIUM, os.X_OK):
        return f"{CHROMIUM} is missing (apt-get install chromium; .ci/run installs it)"
    return None


@pytest.fixture(scope="session")
def chromium() -> Iterator[Any]:
    """A headless Debian Chromium under Playwright, shared by the session's tests."""
    reason = _missing_browser_reason()
    if reason is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"console e2e tests must run on CI: {reason}")
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS
        )
        try:
            yield browser
        finally:
            browser.close()


@dataclass
class BrowserErrors:
    """Console errors and uncaught exceptions of one page; `expect` allows known ones."""

    messages: list[str] = field(default_factory=list)
    allowed: list[re.Pattern[str]] = field(default_factory=list)

    def expect(self, pattern: str) -> None:
        self.allowed.append(re.compile(pattern))

    def unexpected(self) -> list[str]:
        return [m for m in self.messages if not any(p.search(m) for p in self.allowed)]


@pytest.fixture
def browser_errors() -> BrowserErrors:
    return BrowserErrors()


@pytest.fixture
def page(chromium: Any, browser_errors: BrowserErrors) -> Iterator[Any]:
    """A fresh page (own context: no shared cookies or storage); fails on unexpected JS errors."""
    context = chromium.new_context(viewport=VIEWPORT)
    context.set_default_timeout(15_000)
    new_page = context.new_page()
    new_page.on(
        "console",
        lambda msg: (
            browser_errors.messages.append(f"console: {msg.text}") if msg.type == "error" else None
        ),
    )
    new_page.on("pageerror", lambda exc: browser_errors.messages.append(f"pageerror: {exc}"))
    try:
        yield new_page
    finally:
        context.close()
    unexpected = browser_errors.unexpected()
    if unexpected:
        pytest.fail("browser reported errors:\n" + "\n".join(unexpected))


def free_port() -> int:
    """A port free on 127.0.0.1 right now (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@dataclass
class ConsoleServer:
    """A running `teleoplab console`: its printed address, output so far and --out folder."""

    proc: subprocess.Popen[str]
    address: str
    host: str
    port: int
    out_dir: Path
    token: str | None
    output: list[str]

    @property
    def base(self) -> str:
        return f"http://{self.host}:{self.port}"

    def url(self, path: str = "/", *, with_token: bool = True) -> str:
        """An address on this server, carrying the token when the server wants one."""
        if not with_token or self.token is None:
            return self.base + path
        sep = "&" if "?" in path else "?"
        return f"{self.base}{path}{sep}token={self.token}"

    def text(self) -> str:
        return "".join(self.output)


def _pump(stream: Any, lines: list[str], q: queue.Queue[str]) -> None:
    for line in stream:
        lines.append(line)
        q.put(line)


def _start_server(out_dir: Path, extra_args: list[str]) -> ConsoleServer:
    port = free_port()
    env = dict(os.environ)
    # The subprocess must run this checkout's teleoplab, as the tests' pythonpath does.
    env["PYTHONPATH"] = os.pathsep.join([str(_SRC), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.setdefault("MPLBACKEND", "Agg")
    env.setdefault("LSLAPICFG", str(_SRC / "teleoplab" / "runtime" / "lsl_api.cfg"))
    env["PYTHONUNBUFFERED"] = "1"
    cmd = [sys.executable, "-m", "teleoplab", "console", "--port", str(port)]
    cmd += ["--out", str(out_dir), *extra_args]
    if "--host" not in extra_args:
        cmd += ["--host", "127.0.0.1"]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
    )
    lines: list[str] = []
    q: queue.Queue[str] = queue.Queue()
    threading.Thread(target=_pump, args=(proc.stdout, lines, q), daemon=True).start()
    deadline = time.monotonic() + SERVER_START_TIMEOUT_S
    while time.monotonic() < deadline:
        try:
            line = q.get(timeout=0.1)
        except queue.Empty:
            if proc.poll() is not None:
                break
            continue
        match = _ADDRESS.search(line)
        if match and urlsplit(match.group(0)).port == port:
            address = match.group(0)
            token = parse_qs(urlsplit(address).query).get("token", [None])[0]
            host = urlsplit(address).hostname or "127.0.0.1"
            return ConsoleServer(proc, address, host, port, out_dir, token, lines)
    _stop(proc)
    pytest.fail(f"`{' '.join(cmd)}` printed no address on port {port}:\n{''.join(lines)}")


def _stop(proc: subprocess.Popen[str]) -> int | None:
    """Ctrl-C first (the server closes its logs), then kill; returns the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=SERVER_STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=SERVER_STOP_TIMEOUT_S)
    return proc.returncode


@pytest.fixture
def start_console(tmp_path: Path) -> Iterator[Callable[..., ConsoleServer]]:
    """Factory: `start_console(*extra_args)` starts a console; all are stopped after the test."""
    started: list[ConsoleServer] = []

    def start(*extra_args: str, out_dir: Path | None = None) -> ConsoleServer:
        out = out_dir or tmp_path / f"out{len(started)}"
        server = _start_server(out, list(extra_args))
        started.append(server)
        return server

    yield start
    for server in started:
        _stop(server.proc)


@pytest.fixture
def console(start_console: Callable[..., ConsoleServer]) -> ConsoleServer:
    """One console on 127.0.0.1 (no token), its logs in tmp_path."""
    return start_console()


@pytest.fixture
def console_page(page: Any, console: ConsoleServer) -> Any:
    """The console's page, loaded and connected (window.teleoplab.connected)."""
    page.goto(console.url("/"))
    page.wait_for_function("() => window.teleoplab && window.teleoplab.connected === true")
    return page


@pytest.fixture
def serve_html() -> Iterator[Callable[[str], str]]:
    """Factory: serve one HTML page on another 127.0.0.1 port (another origin); returns its URL."""
    servers: list[tuple[ThreadingHTTPServer, threading.Thread]] = []

    def serve(html: str) -> str:
        body = html.encode()

        class Handler(BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                self.send_response(200)
                self.send_header("Content-Type", "text/html; charset=utf-8")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args: Any) -> None:  # keep pytest's output clean
                pass

        httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        thread = threading.Thread(target=httpd.serve_forever, daemon=True)
        thread.start()
        servers.append((httpd, thread))
        return f"http://127.0.0.1:{httpd.server_address[1]}/"

    yield serve
    for httpd, thread in servers:
        httpd.shutdown()
        httpd.server_close()
        thread.join(timeout=5)
