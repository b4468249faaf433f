"""Cost of writing the Foxglove 3-D view beside the columnar streams (docs/foxglove.md).

Writes 20 s of the runtime's own streams (``teleoplab.runtime.recorder.runtime_streams``:
planar PR2 arm, then the Cartesian pick-and-place hand with the study's 100 Hz ``gripper``
stream) sample by sample at 1 kHz, as an in-process session does, with the view attached,
and times the view's work (every call of its block listener: transforms at 60 Hz, haptic plots
at 100 Hz, SDK encoding, MCAP writes). Target: <= 5 % of the 1 kHz loop's budget, i.e. at
most 50 ms of view work per second of session. (In a wall-clock run the view runs in the
log's child process, not in the loop's.)
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from _harness import emit, parse_args
from teleoplab.io.foxglove_sink import McapSink
from teleoplab.io.foxglove_view import FoxgloveView, ViewSpec
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec
from teleoplab.runtime.recorder import runtime_streams
from teleoplab.runtime.view3d import planar_view, table_view
from teleoplab.studies.pick_and_place.trial import session_streams

SECONDS = 20


def _rows(spec: StreamSpec, n: int, rng: np.random.Generator) -> np.ndarray:
    rows = rng.uniform(0.1, 0.9, size=(n, len(spec.fields)))  # angles, positions, apertures
    return rows * 0.1 if spec.name == "gripper_state" else rows


def _session(streams: list[StreamSpec], view: ViewSpec) -> tuple[float, float]:
    """(view work in s, total writing time in s) for SECONDS of 1 kHz samples."""
    rng = np.random.default_rng(0)
    rows = {s.name: _rows(s, 256, rng) for s in streams}
    spent = [0.0]
    with tempfile.TemporaryDirectory() as tmp:
        log = SessionLogWriter(Path(tmp) / "v.mcap", {}, flush_interval_s=0.1)
        for spec in streams:
            log.add_stream(spec)
        fox = FoxgloveView(view, McapSink(log))

        def timed(spec: StreamSpec, t_s: np.ndarray, values: np.ndarray) -> None:
            start = time.perf_counter()
            fox.block(spec, t_s, values)
            spent[0] += time.perf_counter() - start

        log.add_block_listener(timed)
        fox.start()
        start = time.perf_counter()
        for i in range(SECONDS * 1000):
            t = i * 1e-3
            for spec in streams:
                if spec.rate_hz >= 1000.0 or i % round(1000.0 / spec.rate_hz) == 0:
                    log.write(spec.name, t, rows[spec.name][i % 256])
            log.flush_if_due()
        log.close()
        return spent[0], time.perf_counter() - start


def main() -> None:
    args = parse_args(__doc__ or "")
    planar_s, planar_total_s = _session(runtime_streams(1000.0, 120.0, 2), planar_view())
    table = [*runtime_streams(1000.0, 100.0, 3), *session_streams(log_wrist=False)]
    table_s, table_total_s = _session(table, table_view(object_name="block"))
    figures = {
        "planar_view_ms_per_session_s": planar_s / SECONDS * 1e3,
        "planar_view_share_of_1khz_budget_pct": planar_s / SECONDS * 100,
        "table_view_ms_per_session_s": table_s / SECONDS * 1e3,
        "table_view_share_of_1khz_budget_pct": table_s / SECONDS * 100,
        "planar_all_logging_ms_per_session_s": planar_total_s / SECONDS * 1e3,
        "table_all_logging_ms_per_session_s": table_total_s / SECONDS * 1e3,
    }
    emit(
        "Foxglove 3-D view writing cost (transforms 60 Hz, plots 100 Hz)",
        figures,
        {
            "planar_view_share_of_1khz_budget_pct": "<= 5",
            "table_view_share_of_1khz_budget_pct": "<= 5",
        },
        as_json=args.json,
    )


if __name__ == "__main__":
    main()
