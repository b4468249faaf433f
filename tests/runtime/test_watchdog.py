"""The watchdog fires once the kicks stop for its timeout, and sleeps while it is kicked: it
wakes about once per timeout (each wake-up takes the GIL from the loop), not on a polling grid."""

from __future__ import annotations

import threading
import time

import pytest

from teleoplab.errors import ConfigError
from teleoplab.runtime.watchdog import Watchdog


class _CountingEvent(threading.Event):
    def __init__(self) -> None:
        super().__init__()
        self.waits = 0

    def wait(self, timeout: float | None = None) -> bool:
        self.waits += 1
        return super().wait(timeout)


def _kick_for(wd: Watchdog, seconds: float) -> None:
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        wd.kick()
        time.sleep(1e-3)


def test_a_kicked_watchdog_sleeps_and_a_starved_one_fires_after_its_timeout():
    fired_at: list[float] = []
    wd = Watchdog(0.05, lambda: fired_at.append(time.perf_counter()))
    wd._stop = events = _CountingEvent()
    wd.start()
    try:
        _kick_for(wd, 0.4)
        assert not fired_at and not wd.fired
        assert events.waits <= 0.4 / 0.05 + 2  # a timeout/4 polling grid would wake 32 times
        last_kick = time.perf_counter()
        wd.kick()
        deadline = last_kick + 2.0
        while not fired_at and time.perf_counter() < deadline:
            time.sleep(1e-3)
    finally:
        wd.stop()
    assert wd.fired and len(fired_at) == 1
    # never early; late only by the thread's wake-up (a loaded machine: tens of ms)
    assert 0.05 <= fired_at[0] - last_kick < 0.5


def test_it_stops_promptly_and_refuses_a_nonpositive_timeout():
    wd = Watchdog(10.0, lambda: None).start()
    t0 = time.perf_counter()
    wd.stop()
    assert time.perf_counter() - t0 < 0.5 and not wd._thread.is_alive()
    with pytest.raises(ConfigError, match="timeout_s"):
        Watchdog(0.0, lambda: None)
