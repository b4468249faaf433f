"""What the issue-15 safety checks cost, where they run.

- ``poll_us``: the per-tick check that the session-log process is alive
  (``ProcessLog.flush_if_due``: one ``poll`` of its pipe), in the 1 kHz tick.
- ``event_4k_*_us``: logging one 4 KiB event (the largest ``answer`` the console accepts) on
  the loop's thread: encoding and a queue put; the pipe is written by the log's sender thread.
  ``..._stalled_...``: the same with the log process stopped (SIGSTOP: a disk that stalls),
  250 of them (1 MB, several socket buffers: before, the send blocked once the buffer was full).
- ``parse_pointer_us`` / ``parse_answer_us``: the console's pydantic validation of one pointer
  message (8 samples) and of one answer, on the server's thread (not the tick);
  ``json_loads_pointer_us`` is the bare JSON decode for scale.
- ``supervisor_step_us``: ``SafetySupervisor.step`` with a new sample, the jump check that no
  longer expires included.

``python bench/safety_checks.py [--json]``
"""

from __future__ import annotations

import json
import os
import signal
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

from _harness import emit, parse_args

sys.path.insert(0, str(Path(__file__).parents[1] / "src"))

from teleoplab.console.messages import parse_message
from teleoplab.runtime.devices import HandSample
from teleoplab.runtime.log_process import ProcessLog
from teleoplab.runtime.safety import SafetySupervisor

ANSWER = {"answer": "x" * 3900}


def _per_call_us(fn, n: int) -> float:
    return min(timeit.repeat(fn, number=n, repeat=5)) / n * 1e6


def _event_costs(log: ProcessLog, n: int) -> np.ndarray:
    costs = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        log.event(float(i), "answer", ANSWER)
        costs[i] = time.perf_counter() - t0
    return costs * 1e6


def main() -> None:
    args = parse_args(__doc__ or "")
    figures: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp, ProcessLog(Path(tmp) / "b.mcap") as log:
        figures["poll_us"] = _per_call_us(log.flush_if_due, 20_000)
        live = _event_costs(log, 250)
        log.flush()
        os.kill(log._proc.pid, signal.SIGSTOP)
        try:
            stalled = _event_costs(log, 250)
        finally:
            os.kill(log._proc.pid, signal.SIGCONT)
    figures["event_4k_p50_us"] = float(np.median(live))
    figures["event_4k_max_us"] = float(live.max())
    figures["event_4k_stalled_p50_us"] = float(np.median(stalled))
    figures["event_4k_stalled_max_us"] = float(stalled.max())
    pointer = json.dumps(
        {
            "type": "pointer",
            "seq": 7,
            "canvas_px": [700, 600],
            "samples": [[1.7e12 + i, 350.5 + i, 300.25, 1] for i in range(8)],
        }
    )
    answer = json.dumps({"type": "answer", "screen": "tlx-1", "data": {"ratings": {"m": 50}}})
    figures["parse_pointer_us"] = _per_call_us(lambda: parse_message(pointer), 5000)
    figures["json_loads_pointer_us"] = _per_call_us(lambda: json.loads(pointer), 5000)
    figures["parse_answer_us"] = _per_call_us(lambda: parse_message(answer), 5000)
    sup = SafetySupervisor()
    sup.reset((0.15, 0.6), 0.0)
    k = [0]

    def step() -> None:
        k[0] += 1
        t = k[0] * 1e-3
        sup.step(t, HandSample(t, 0.15, 0.6, True), (0.15, 0.6))

    figures["supervisor_step_us"] = _per_call_us(step, 20_000)
    emit(
        "the safety checks of issue 15",
        figures,
        {"poll_us": "<= 5"},
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
