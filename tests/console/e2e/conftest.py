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
import threading
from collections.abc import Callable, Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import pytest

from teleoplab.console.browser import CHROMIUM

from ._browser import CHROMIUM_ARGS, BrowserErrors, fail_on_errors, open_page
from ._server import ConsoleServer, start_server, stop_server


def _missing_browser_reason() -> str | None:
    if importlib.util.find_spec("playwright") is None:
        return "playwright is not installed (pip install -e '.[test]')"
    if not os.access(CHROMIUM, os.X_OK):
        return f"{CHROMIUM} is missing (apt-get install chromium; .ci/run installs it)"
    return None


# Module scope: a live sync Playwright keeps an asyncio loop running in this thread, which
# breaks every later asyncio test (and a second sync_playwright) in the same session.
@pytest.fixture(scope="module")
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


@pytest.fixture
def browser_errors() -> BrowserErrors:
    return BrowserErrors()


@pytest.fixture
def page(
    chromium: Any, browser_errors: BrowserErrors, start_console: Callable[..., ConsoleServer]
) -> Iterator[Any]:
    """A fresh page; the test fails on JS errors it did not `browser_errors.expect`.

    It asks for `start_console` so that every server a test starts outlives its page (pytest
    tears fixtures down in reverse order): a page never sees its server vanish.
    """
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


@pytest.fixture(scope="module")
def console(chromium: Any, tmp_path_factory: pytest.TempPathFactory) -> Iterator[ConsoleServer]:
    """One console on 127.0.0.1 (no token) shared by a module's tests, logs in a tmp folder.

    (It asks for `chromium` so that a missing browser skips before a server is started.)
    """
    server = start_server(tmp_path_factory.mktemp("console") / "out", [])
    try:
        yield server
    finally:
        stop_server(server.proc)


@pytest.fixture
def console_page(console: ConsoleServer, page: Any) -> Any:
    """The console's page, loaded, connected and the driver (window.teleoplab.role)."""
    for _ in range(3):
        page.goto(console.url("/"))
        page.wait_for_function("() => window.teleoplab && window.teleoplab.connected === true")
        if page.evaluate("() => window.teleoplab.role") == "driver":
            return page
        page.wait_for_timeout(300)  # the previous test's page may not have been let go yet
    raise AssertionError("the console's page could not become the driver")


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
