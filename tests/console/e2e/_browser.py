"""The browser side of the e2e tests: Debian's Chromium, pages that record their JS errors."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from typing import Any

import pytest

from teleoplab.console.browser import LOOPBACK_CHROMIUM_ARGS

CHROMIUM_ARGS = list(LOOPBACK_CHROMIUM_ARGS)
VIEWPORT = {"width": 1280, "height": 800}  # a common laptop screen


@dataclass
class BrowserErrors:
    """Console errors and uncaught exceptions of one page; `expect` allows known ones."""

    messages: list[str] = field(default_factory=list)
    # The console serves no /favicon.ico, which Chromium asks for (reported to the lead; not
    # a JS error). Every other failed load or error fails the test.
    allowed: list[re.Pattern[str]] = field(
        default_factory=lambda: [re.compile(r"404 \(Not Found\) \(http://[^)]*/favicon\.ico\)")]
    )

    def expect(self, pattern: str) -> None:
        self.allowed.append(re.compile(pattern))

    def unexpected(self) -> list[str]:
        return [m for m in self.messages if not any(p.search(m) for p in self.allowed)]


def open_page(browser: Any, errors: BrowserErrors) -> tuple[Any, Any]:
    """A fresh context (no shared cookies or storage) and page that records its JS errors."""
    context = browser.new_context(viewport=VIEWPORT)
    context.set_default_timeout(15_000)
    new_page = context.new_page()

    def on_console(msg: Any) -> None:
        if msg.type == "error":
            where = (msg.location or {}).get("url", "")
            errors.messages.append(f"console: {msg.text} ({where})")

    def on_response(response: Any) -> None:
        if response.status >= 400:  # which load failed (the console message names no URL)
            errors.messages.append(f"http {response.status}: {response.url}")

    new_page.on("console", on_console)
    new_page.on("response", on_response)
    new_page.on("pageerror", lambda exc: errors.messages.append(f"pageerror: {exc}"))
    return context, new_page


def fail_on_errors(errors: BrowserErrors) -> None:
    unexpected = errors.unexpected()
    if unexpected:
        pytest.fail("browser reported errors:\n" + "\n".join(unexpected))


def _descendants(pid: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def prioritise_browser(nice: int = -10) -> int:
    """Give this test's Chromium processes a foreground app's share of the CPU (Linux, root).

    The console's safety path stops the robot after 100 ms without the page's messages; on a
    machine shared with other work a starved renderer goes silent that long. A person's
    browser is the foreground app on their own machine; this makes ours one. Returns how many
    processes were reniced (0 where not permitted)."""
    done = 0
    for pid in _descendants(os.getpid()):
        try:
            with open(f"/proc/{pid}/comm") as f:
                if "chrom" not in f.read():
                    continue
            os.setpriority(os.PRIO_PROCESS, pid, nice)
            done += 1
        except OSError:
            continue
    return done
