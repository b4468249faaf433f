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
import re
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import pytest

from ._server import ConsoleServer, start_server, stop_server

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
VIEWPORT = {"width": 1280, "height": 800}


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


def open_page(browser: Any, errors: BrowserErrors) -> tuple[Any, Any]:
    """A fresh context (no shared cookies or storage) and page that records its JS errors."""
    context = browser.new_context(viewport=VIEWPORT)
    context.set_default_timeout(15_000)
    new_page = context.new_page()

    def on_console(msg: Any) -> None:
        if msg.type == "error":
            errors.messages.append(f"console: {msg.text}")

    new_page.on("console", on_console)
    new_page.on("pageerror", lambda exc: errors.messages.append(f"pageerror: {exc}"))
    return context, new_page


def fail_on_errors(errors: BrowserErrors) -> None:
    unexpected = errors.unexpected()
    if unexpected:
        pytest.fail("browser reported errors:\n" + "\n".join(unexpected))


@pytest.fixture
def page(chromium: Any, browser_errors: BrowserErrors) -> Iterator[Any]:
    """A fresh page; the test fails on JS errors it did not `browser_errors.expect`."""
    context, new_page = open_page(chromium, browser_errors)
    try:
        yield new_page
    finally:
        context.close()
    fail_on_errors(browser_errors)


@pytest.fixture
def start_console(tmp_path: Path) -> Iterator[Callable[..., ConsoleServer]]:
    """Factory: `start_console(*extra_args)` starts a console; all are stopped after the test."""
    started: list[ConsoleServer] = []

    def start(*extra_args: str, out_dir: Path | None = None) -> ConsoleServer:
        out = out_dir or tmp_path / f"out{len(started)}"
        server = start_server(out, list(extra_args))
        started.append(server)
        return server

    yield start
    for server in started:
        stop_server(server.proc)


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
