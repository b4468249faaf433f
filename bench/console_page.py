# ruff: noqa: E501  (the JavaScript played in the page is kept on readable lines of its own)
"""The console page's own share of the loop, in Debian's Chromium (headless, Playwright).

The page as it ships (src/teleoplab/console/static) is served from the static folder on
127.0.0.1 and talks to a scripted WebSocket (the server's replies are played by this script:
welcome, states at 60 Hz, gripper mode's ``haptics`` at 30 Hz with 8 traces of 200 Hz samples
and ``vibration`` chunks at 3 kHz, the audio output switched on), so what is measured is the
page alone, not the server (``bench/console.py`` measures the round trip through it):

- ``pointer_hold_p50_ms`` / ``_p99_ms``: how long the newest pointer sample of a message waited
  in the page before the message was sent (event time stamp to ``send``): the page batches per
  animation frame, so at most one frame (16.7 ms at 60 Hz) is the bound;
- ``frame_work_p99_ms``: the page's drawing per frame (the overhead view plus the live traces);
- ``ping_gap_p99_ms``: the interval between pings, against the server's 75 ms held-pointer rule;
- ``frames_per_s``: animation frames drawn per second.

Headless Chromium draws without a display's vsync, and this machine is shared by seven agents:
the figures are pessimistic for a person's laptop.
"""

from __future__ import annotations

import functools
import itertools
import math
import os
import sys
import threading
import time
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from _harness import emit, parse_args
from teleoplab.console.browser import CHROMIUM as CHROMIUM_PATH
from teleoplab.console.browser import LOOPBACK_CHROMIUM_ARGS

STATIC = Path(__file__).parents[1] / "src" / "teleoplab" / "console" / "static"
CHROMIUM = str(CHROMIUM_PATH)
CHROMIUM_ARGS = list(LOOPBACK_CHROMIUM_ARGS)
TARGETS = {
    "pointer_hold_p99_ms": "<= 16.7",
    "frame_work_p99_ms": "<= 8",
    "ping_gap_p99_ms": "<= 75",
}
TRACE_FIELDS = (
    "motor_torque_nm", "coil_index_n", "coil_thumb_n", "grip_force_n",
    "pressure_index_n", "pressure_thumb_n", "device_aperture_m", "robot_aperture_m",
)  # fmt: skip

# The scripted server: records what the page sends, answers pings, plays states and gripper
# mode's messages; the page's draw calls are timed by wrapping its modules' prototypes.
INIT_JS = """(() => {
  window.__sends = [];
  class FakeSocket {
    static CONNECTING = 0; static OPEN = 1; static CLOSING = 2; static CLOSED = 3;
    constructor(url) { this.readyState = 0; window.__ws = this;
      setTimeout(() => { this.readyState = 1; this.onopen && this.onopen(); }, 0); }
    send(text) {
      const msg = JSON.parse(text); const now = performance.timeOrigin + performance.now();
      window.__sends.push({ type: msg.type, now, newest: msg.type === 'pointer' ? msg.samples[msg.samples.length - 1][0] : null });
      if (msg.type === 'ping') setTimeout(() => this.onmessage({ data: JSON.stringify({ type: 'pong', t_ms: msg.t_ms, server_s: 0 }) }), 0);
    }
    close() {}
  }
  window.WebSocket = FakeSocket;
  window.__serve = (m) => window.__ws.onmessage({ data: JSON.stringify(m) });
})()"""

TIME_DRAWS_JS = """async () => {
  window.__work = [];
  const { OverheadView } = await import('/static/view.js');
  const { Traces } = await import('/static/traces.js');
  let frameStart = null;
  const viewDraw = OverheadView.prototype.draw;
  OverheadView.prototype.draw = function (...a) { frameStart = performance.now(); return viewDraw.apply(this, a); };
  const tracesDraw = Traces.prototype.draw;
  Traces.prototype.draw = function (...a) { const r = tracesDraw.apply(this, a); if (frameStart !== null) { window.__work.push(performance.now() - frameStart); frameStart = null; } return r; };
}"""

PLAY_JS = """([durationMs, fields]) => new Promise((resolve) => {
  const t0 = performance.now(); let tick = 0;
  const id = setInterval(() => {
    const t = (performance.now() - t0) / 1000; tick += 1;
    const hand = [0.2 + 0.1 * Math.cos(t), 0.6 + 0.1 * Math.sin(t)];
    window.__serve({ type: 'state', t_s: t, ack_seq: window.teleoplab.seq, hand_m: hand,
      robot: { joints_m: [[0, 0], [0.35, 0.3], hand], command_m: hand },
      safety: { state: 'RUNNING', estop: false, clutch: false, dropout: false }, activity: 'gripper', phase: 'grasp' });
    if (tick % 2 === 0) {
      const trace = Object.fromEntries(fields.map((f, k) => [f, Array.from({ length: 7 }, (_, j) => Math.sin(t * (k + 1) + j / 200))]));
      window.__serve({ type: 'haptics', t_s: t, rate_hz: 200, safe: false, ...trace });
      window.__serve({ type: 'vibration', t_s: t, rate_hz: 3000, samples: Array.from({ length: 100 }, (_, j) => 0.3 * Math.sin(2 * Math.PI * 250 * (t + j / 3000))) });
    }
    if (performance.now() - t0 > durationMs) { clearInterval(id); resolve(); }
  }, 1000 / 60);
})"""


class _Static(SimpleHTTPRequestHandler):
    def do_GET(self) -> None:
        if self.path.startswith("/static/"):
            self.path = self.path[len("/static") :]
        super().do_GET()

    def log_message(self, *args: Any) -> None:
        pass


def descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (Chromium's browser, renderer and GPU processes)."""
    parents: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # the process ended meanwhile
        parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = [], [pid]
    while todo:
        children = parents.get(todo.pop(), [])
        out += children
        todo += children
    return out


def set_fifo(pids: list[int], priority: int) -> None:
    for pid in pids:
        try:
            for tid in (int(t.name) for t in Path(f"/proc/{pid}/task").iterdir()):
                os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
        except (OSError, ValueError):
            pass  # a process that ended meanwhile


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, math.ceil(q / 100 * len(ordered)) - 1)]


def move_pointer(page: Any, box: dict[str, float], duration_s: float) -> None:
    """A person's hand on the pad: a circle of 120 px at 0.5 Hz, small steps."""
    t0 = time.monotonic()
    while (t := time.monotonic() - t0) < duration_s:
        a = 2 * math.pi * 0.5 * t
        x = box["x"] + box["width"] / 2 + 120 * math.cos(a)
        y = box["y"] + box["height"] / 2 + 120 * math.sin(a)
        page.mouse.move(x, y, steps=2)


def measure(duration_s: float, rt_priority: int = 0) -> dict[str, float]:
    from playwright.sync_api import sync_playwright

    handler = functools.partial(_Static, directory=str(STATIC))
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_address[1]}/index.html"
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.add_init_script(INIT_JS)
            page.goto(url)
            page.wait_for_function("() => window.__ws && window.__sends.length >= 1")
            page.evaluate(TIME_DRAWS_JS)
            page.evaluate(
                "() => window.__serve({ type: 'welcome', role: 'driver', scene: { frame: 'shoulder', "
                "view_m: [-0.65, 0.75, -0.1, 1.05], target_radius_m: 0.02, pad: {} }, "
                "activities: ['free', 'calibration', 'targeting', 'gripper'], mappings: ['population'] })"
            )
            page.wait_for_function("() => window.teleoplab.connected")
            if rt_priority:  # the browser's threads under SCHED_FIFO, as bench/console.py's page
                set_fifo(descendants(os.getpid()), rt_priority)
            page.get_by_test_id("start-gripper").click()
            box = page.get_by_test_id("view-canvas").bounding_box()
            frames0 = page.evaluate("() => window.teleoplab.frames")
            page.evaluate(
                f"a => {{ window.__play = ({PLAY_JS})(a); }}",
                [duration_s * 1000, list(TRACE_FIELDS)],
            )
            page.get_by_test_id("audio-toggle").click()  # a user gesture: WebAudio may start
            t0 = time.monotonic()
            move_pointer(page, box, duration_s)
            page.evaluate("() => window.__play")
            frames_per_s = (page.evaluate("() => window.teleoplab.frames") - frames0) / (
                time.monotonic() - t0
            )
            sends = page.evaluate("() => window.__sends")
            work = page.evaluate("() => window.__work")
            audio = page.evaluate("() => window.teleoplab.audio")
            browser.close()
    finally:
        server.shutdown()
        server.server_close()
    holds = [s["now"] - s["newest"] for s in sends if s["type"] == "pointer"]
    pings = [s["now"] for s in sends if s["type"] == "ping"]
    gaps = [b - a for a, b in itertools.pairwise(pings)]
    return {
        "pointer_messages": float(len(holds)),
        "pointer_hold_p50_ms": percentile(holds, 50),
        "pointer_hold_p99_ms": percentile(holds, 99),
        "frame_work_p50_ms": percentile(work, 50),
        "frame_work_p99_ms": percentile(work, 99),
        "ping_gap_p50_ms": percentile(gaps, 50),
        "ping_gap_p99_ms": percentile(gaps, 99),
        "frames_per_s": frames_per_s,
        "audio_buffers": float(audio["buffers"]),
        "load_average_1min": os.getloadavg()[0],
    }


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="seconds of play [s]")
    parser.add_argument(
        "--rt-priority", type=int, default=0,
        help="SCHED_FIFO priority for Chromium's threads (root; 0: none), so that a loaded "
        "machine's scheduling does not count as the page's",
    )  # fmt: skip
    args = parse_args(__doc__.splitlines()[0], parser)
    if not os.access(CHROMIUM, os.X_OK):
        sys.exit(f"{CHROMIUM} is missing (apt-get install chromium)")
    figures = measure(args.duration, args.rt_priority)
    figures["rt_priority"] = float(args.rt_priority)
    emit("console page (Chromium, scripted server)", figures, TARGETS, as_json=args.json)


if __name__ == "__main__":
    main()
