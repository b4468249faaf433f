"""Debian's Chromium, held to this machine: how the console's tests and benchmarks start it.

A lab that drives the console with a headless browser (a kiosk, a test rig) can use the same:
``playwright.chromium.launch(executable_path=str(CHROMIUM), args=LOOPBACK_CHROMIUM_ARGS)``.
Playwright never downloads a browser here; it drives the system one.
"""

from __future__ import annotations

from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
"""Debian's ``chromium`` package (``.ci/run`` installs it with apt)."""

LOOPBACK_CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
)
"""Talk to nothing but loopback: no updates, no sync, no name resolves but 127.0.0.1 (issue 8)."""

__all__ = ["CHROMIUM", "LOOPBACK_CHROMIUM_ARGS"]
