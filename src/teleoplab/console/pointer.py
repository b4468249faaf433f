"""The browser's pointer as the hand tracker: the ``console`` tracker backend.

The page sends pointer samples (mouse, pen, touch; coalesced events, so the device's native
rate) in canvas pixels with the page's timestamps. :class:`PointerPad` turns pixels into the
operator's hand in the human shoulder frame [m]; :class:`PointerFeed` is the thread-safe
hand-off from the server's asyncio thread; :class:`PointerTracker` is the
:class:`~teleoplab.runtime.devices.HandTracker` the runtime reads every tick.

The page also turns the hand (the wheel, the q and e keys): each message's ``yaw_rad`` is the
hand's yaw about the vertical, the shoulder frame's +z (2.3: Z up), counterclockwise seen from
above positive. The tracker's samples carry it as ``quat_wxyz`` (a unit quaternion, scalar
first, in the shoulder frame: ``(cos(yaw/2), 0, 0, sin(yaw/2))``); a page that sends no yaw
has not turned the hand (yaw 0).

A pointer held still is still a measurement: browsers fire no event while it does not move,
so between samples the tracker repeats the latest position at ``rate_hz`` for as long as the
driver's newest message (a sample or a ping) is at most ``hold_s`` old. When messages stop it
delivers nothing and the runtime's dropout path takes over (hold, then ramp to a stop).
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Any

from teleoplab.errors import ConfigError, DeviceError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.devices import HandSample, HandTracker
from teleoplab.runtime.orientation import yaw_quaternion
from teleoplab.runtime.registry import BackendContext, register_backend


@dataclass(frozen=True)
class PointerPad:
    """The canvas as a window onto the operator's hand workspace (human shoulder frame).

    ``region_m`` ``(x_min, x_max, y_min, y_max)`` is fitted into the canvas with one scale
    (aspect kept, centred), x to the right and y (forward, away from the chest) up the
    screen, like the overhead view of Fig. 3.2. The default region (0.7 m by 0.6 m in front of
    the right shoulder) is mapped by the Table 3.1 population mapping onto the robot hand's
    targeting area; it is an assumption of the console, not a figure of the dissertation.
    """

    region_m: tuple[float, float, float, float] = (-0.30, 0.40, 0.10, 0.70)

    def __post_init__(self) -> None:
        x0, x1, y0, y1 = (float(v) for v in self.region_m)
        if not all(math.isfinite(v) for v in (x0, x1, y0, y1)) or x1 <= x0 or y1 <= y0:
            raise ConfigError(f"region_m must be (x_min, x_max, y_min, y_max), got {self.region_m}")
        if max(abs(x0), abs(x1), abs(y0), abs(y1)) > 3.0:
            raise ConfigError(f"region_m is in metres; {self.region_m} is beyond 3 m")

    def to_m(self, x_px: float, y_px: float, canvas_px: tuple[float, float]) -> tuple[float, float]:
        """Canvas pixel (origin top-left, y down) -> hand position [m]."""
        x0, x1, y0, y1 = self.region_m
        w, h = canvas_px
        scale_px_per_m = min(w / (x1 - x0), h / (y1 - y0))
        x_m = 0.5 * (x0 + x1) + (x_px - 0.5 * w) / scale_px_per_m
        y_m = 0.5 * (y0 + y1) - (y_px - 0.5 * h) / scale_px_per_m
        return (x_m, y_m)

    def to_px(self, x_m: float, y_m: float, canvas_px: tuple[float, float]) -> tuple[float, float]:
        """The inverse of :meth:`to_m` (tests, drawing the hand)."""
        x0, x1, y0, y1 = self.region_m
        w, h = canvas_px
        scale_px_per_m = min(w / (x1 - x0), h / (y1 - y0))
        return (
            0.5 * w + (x_m - 0.5 * (x0 + x1)) * scale_px_per_m,
            0.5 * h - (y_m - 0.5 * (y0 + y1)) * scale_px_per_m,
        )

    def to_json(self) -> dict[str, Any]:
        return {"region_m": list(self.region_m), "fit": "contain", "y_up": True}


@dataclass(frozen=True, slots=True)
class PointerSample:
    """One sample in metres, stamped on ``time.perf_counter``'s clock [s]."""

    t_perf_s: float
    x_m: float
    y_m: float
    seq: int
    yaw_rad: float = 0.0  # the hand's turn about the vertical (+z up), counterclockwise +


class PointerFeed:
    """The driver's pointer samples, from the server thread to the runtime thread.

    Page timestamps (``performance.timeOrigin + event.timeStamp``, ms) are put on this
    machine's ``perf_counter`` clock with the lower envelope of (arrival - page time) over the
    last ``window`` messages: the fastest delivery bounds the clock offset, so a sample is
    never stamped after it arrived, and sample spacing keeps the page's native timing.
    """

    def __init__(self, pad: PointerPad | None = None, window: int = 64) -> None:
        self.pad = pad or PointerPad()
        self._lock = threading.Lock()
        self._pending: PointerSample | None = None
        self._offsets: deque[float] = deque(maxlen=int(window))
        self.last_message_perf_s = -math.inf
        self.latest: PointerSample | None = None
        self.received = 0
        self.generation = 0  # one more at each forget: a new page numbers its seq from 1 again

    def push(self, msg: dict[str, Any], now_perf_s: float | None = None) -> None:
        """A validated ``pointer`` message of the driver."""
        now = time.perf_counter() if now_perf_s is None else now_perf_s
        canvas = (float(msg["canvas_px"][0]), float(msg["canvas_px"][1]))
        t_ms, x_px, y_px, _ = msg["samples"][-1]
        self._offsets.append(now - t_ms * 1e-3)
        offset = min(self._offsets)
        x_m, y_m = self.pad.to_m(float(x_px), float(y_px), canvas)
        yaw = float(msg.get("yaw_rad", 0.0))
        sample = PointerSample(t_ms * 1e-3 + offset, x_m, y_m, int(msg["seq"]), yaw)
        with self._lock:
            self._pending = sample
            self.latest = sample
            self.last_message_perf_s = now
            self.received += len(msg["samples"])

    def heartbeat(self, now_perf_s: float | None = None) -> None:
        """The driver is still there (a ``ping``): a held pointer keeps being measured."""
        with self._lock:
            self.last_message_perf_s = time.perf_counter() if now_perf_s is None else now_perf_s

    def take(self) -> PointerSample | None:
        """The newest sample since the last take (older ones are superseded)."""
        with self._lock:
            sample, self._pending = self._pending, None
        return sample

    def forget(self) -> None:
        """The driver left: nothing it sent may be repeated or re-delivered."""
        with self._lock:
            self._pending = None
            self.latest = None
            self.last_message_perf_s = -math.inf
            self._offsets.clear()
            self.generation += 1


class PointerTracker(HandTracker):
    """Hand samples from a :class:`PointerFeed`; needs the wall clock.

    ``rate_hz``: the rate at which a held pointer is repeated (120 Hz, Vicon's rate in 3.2.2);
    ``hold_s``: how old the driver's newest message may be for the repeat to go on (75 ms,
    so the runtime's dropout path, 30 ms later and 100 ms timeout, sees a silent driver).
    ``consumed_seq`` is the highest message ``seq`` delivered to the runtime (``ack_seq``).
    ``oriented``: the samples carry the page's yaw as ``quat_wxyz`` (the session log records
    it); off, position only, as before issue 17.
    """

    # The wall clock is checked when the run starts (on_start), not declared as the spec's
    # clock: a scripted run of an activity names this tracker and brings its own.
    SPEC = BackendSpec(
        "the browser's pointer (the console's driver page), human shoulder frame; "
        "needs the wall clock",
        options=(
            Option("feed", PointerFeed, None, "the server's pointer feed (the console binds it)"),
            Option("rate_hz", float, 120.0, "the repeat rate of a held pointer", "Hz", gt=0.0),
            Option(
                "hold_s",
                float,
                0.075,
                "how old the driver's newest message may be for a repeat",
                "s",
                gt=0.0,
            ),
            Option(
                "oriented",
                bool,
                True,
                "the samples carry the hand's yaw from the page's wheel or q/e keys, as a "
                "quaternion about the vertical (off: position only)",
            ),
        ),
        needs=("pointer_feed",),
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        feed: PointerFeed | None = None,
        rate_hz: float = 120.0,
        hold_s: float = 0.075,
        oriented: bool = True,
    ) -> None:
        super().__init__()
        if feed is None:
            raise ConfigError("the console tracker needs the server's PointerFeed (option feed)")
        if not (rate_hz > 0 and hold_s > 0):
            raise ConfigError(f"rate_hz and hold_s must be > 0, got {rate_hz}, {hold_s}")
        self.feed = feed
        self.rate_hz = float(rate_hz)
        self.hold_s = float(hold_s)
        self._oriented = bool(oriented)
        self.consumed_seq = -1
        self._generation = feed.generation
        self._origin = 0.0
        self._next_repeat_s = math.inf

    @property
    def received(self) -> int:
        return self.feed.received

    @property
    def oriented(self) -> bool:
        return self._oriented

    def _sample(self, t_s: float, sample: PointerSample) -> HandSample:
        quat = yaw_quaternion(sample.yaw_rad) if self._oriented else None
        return HandSample(t_s, sample.x_m, sample.y_m, True, 0.0, quat)

    def on_start(self, clock: Any) -> None:
        if not getattr(clock, "realtime", False):
            raise DeviceError("the console tracker needs the wall clock (clock='wall')")
        self._origin = float(clock.origin)
        # A sample sent before the run is no new measurement of it (nor acknowledged), but a
        # pointer held there while the page is alive still is: repeats start at once.
        self.feed.take()
        self._next_repeat_s = 0.0

    def read(self, now_s: float) -> HandSample | None:
        self._require_connected()
        sample = self.feed.take()
        if self.feed.generation != self._generation:  # the page was reloaded: its own seqs
            self._generation, self.consumed_seq = self.feed.generation, -1
        if sample is not None:
            self.consumed_seq = max(self.consumed_seq, sample.seq)
            t_s = min(sample.t_perf_s - self._origin, now_s)
            self._next_repeat_s = now_s + 1.0 / self.rate_hz
            return self._sample(t_s, sample)
        return self._repeat(now_s)

    def _repeat(self, now_s: float) -> HandSample | None:
        latest = self.feed.latest
        if latest is None or now_s < self._next_repeat_s - 1e-9:
            return None
        if now_s + self._origin - self.feed.last_message_perf_s > self.hold_s:
            return None
        # on the rate's grid (ticks are 1 ms apart, so a repeat lands up to 1 ms late), unless
        # the loop fell a whole period behind
        period = 1.0 / self.rate_hz
        late = now_s - self._next_repeat_s >= period
        self._next_repeat_s = (now_s if late else self._next_repeat_s) + period
        return self._sample(now_s, latest)


register_backend("tracker", "console", PointerTracker)

__all__ = ["PointerFeed", "PointerPad", "PointerSample", "PointerTracker"]
