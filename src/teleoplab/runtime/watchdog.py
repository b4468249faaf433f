"""A watchdog thread: if the loop stops kicking it for ``timeout_s``, it calls ``on_timeout``.

The real-time loop kicks it every tick; a device call that blocks (a stuck USB read, a lost
network robot) stops the kicks and the watchdog e-stops the supervisor, which the loop obeys
as soon as it runs again. Kicking is one attribute write, free in the loop. The thread sleeps
until the last kick's deadline rather than polling: each wake-up takes the GIL from the loop
(the loop waits for it if it wakes meanwhile), so a kicked watchdog wakes once per
``timeout_s`` and fires as soon as the deadline passes.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from teleoplab.errors import ConfigError


class Watchdog:
    def __init__(self, timeout_s: float, on_timeout: Callable[[], None]) -> None:
        if not timeout_s > 0:
            raise ConfigError(f"watchdog timeout_s must be > 0, got {timeout_s}")
        self.timeout_s = float(timeout_s)
        self.on_timeout = on_timeout
        self.fired = False
        self._last_kick = time.perf_counter()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="teleoplab-watchdog", daemon=True)

    def start(self) -> Watchdog:
        self.kick()
        self._thread.start()
        return self

    def kick(self) -> None:
        self._last_kick = time.perf_counter()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)

    def _watch(self) -> None:
        while True:
            overdue = time.perf_counter() - self._last_kick - self.timeout_s
            if overdue > 0 and not self.fired:
                self.fired = True
                self.on_timeout()
            # until the latest kick's deadline (after firing: a timeout's worth, to see a resume)
            wait_s = -overdue if overdue < 0 else self.timeout_s
            if self._stop.wait(wait_s + 1e-4):  # just past the deadline, not just before it
                return


__all__ = ["Watchdog"]
