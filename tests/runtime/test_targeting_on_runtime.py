"""A targeting task driven through the runtime is scored by the study's own analysis code."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from teleoplab.io.sessionlog import read_session
from teleoplab.mapping import population_mapping
from teleoplab.runtime.session import SessionConfig, build_devices, run_session
from teleoplab.studies.targeting.metrics import score_session

REACH_S, PAUSE_S = 0.8, 0.5
REACTION_MS = 200  # the target appears this long before the operator starts to move


def test_runtime_logs_are_read_by_the_targeting_analysis(tmp_path: Path):
    config = SessionConfig(
        duration_s=6.2,
        gripper="none",
        haptic="none",
        options={"tracker": {"motion": "reaches", "reach_s": REACH_S, "pause_s": PAUSE_S}},
    )
    devices = build_devices(config)
    mapping = population_mapping()
    segment_ms = round((REACH_S + PAUSE_S) * 1000)

    def protocol(runtime, t_s):  # show each reach's mapped end a reaction time before it
        k, rest = divmod(round(t_s * 1000) + REACTION_MS, segment_ms)
        if rest == 0 and k >= 1:
            hx, hy = devices.tracker.position(k * (REACH_S + PAUSE_S) + REACH_S)
            x, y = mapping.transform_point(hx, hy)
            runtime.recorder.log.event(
                t_s,
                "target_shown",
                {"index": k, "set": 1, "mapping": "population", "x_m": x, "y_m": y},
            )

    run_session(config, tmp_path / "t.mcap", mapping=mapping, devices=devices, on_tick=protocol)
    scores = score_session(read_session(tmp_path / "t.mcap"))
    assert len(scores) == 4
    # The robot ends on each target (the operator reaches it exactly, the arm follows).
    assert scores["error"].eq("").all(), scores["error"]
    assert np.all(scores["final_distance_error_m"] < 0.01)
    assert np.all(scores["robot_peak_speed_m_s"] > 0.1)
