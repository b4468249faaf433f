"""Fixtures for the page's own tests: the static folder on a loopback port, Debian's Chromium.

Without Playwright or /usr/bin/chromium the tests skip (on CI, `CI=true`, they fail instead:
CI must run them), like the end-to-end tests in tests/console/e2e.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Iterator
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import pytest

import teleoplab.console
from teleoplab.console.browser import CHROMIUM, LOOPBACK_CHROMIUM_ARGS

STATIC = Path(teleoplab.console.__file__).parent / "static"
CHROMIUM_ARGS = list(LOOPBACK_CHROMIUM_ARGS)
BLANK = (
    b"<!doctype html><html><head><meta charset='utf-8'><title>t</title></head><body></body></html>"
)


class _StaticHandler(SimpleHTTPRequestHandler):
    """The static folder (at / and, as the page asks for it, /static/), plus a blank page at
    /blank to import modules into."""

    def do_GET(self) -> None:
        if self.path == "/blank":
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(BLANK)))
            self.end_headers()
            self.wfile.write(BLANK)
            return
        if self.path.startswith("/static/"):  # where the page asks for its files
            self.path = self.path[len("/static") :]
        super().do_GET()

    def log_message(self, *args: Any) -> None:
        pass


@pytest.fixture(scope="session")
def static_url() -> Iterator[str]:
    handler = functools.partial(_StaticHandler, directory=str(STATIC))
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


# Module scope: a live sync Playwright keeps an asyncio loop running in this thread, which
# breaks every later asyncio test (and a second sync_playwright) in the same session.
@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    pytest.importorskip("playwright")
    if not os.access(CHROMIUM, os.X_OK):
        if os.environ.get("CI") == "true":
            pytest.fail(f"{CHROMIUM} is missing on CI")
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()
