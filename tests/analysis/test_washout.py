"""The washout analysis (3.4.3): align with the calibration preprocessing, then score mappings."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.analysis.washout import washout_errors, washout_recording
from teleoplab.calibration.recording import Recording, RecordingMetadata
from teleoplab.calibration.robot import robot_stream
from teleoplab.calibration.streams import HandStream
from teleoplab.calibration.trajectories import WASHOUT_MOTION


class _Shift:
    def __init__(self, d: np.ndarray) -> None:
        self.d = d

    def transform(self, xy: np.ndarray) -> np.ndarray:
        return np.asarray(xy) + self.d


def _recording(tested_before: str, lag_s: float = 0.25) -> Recording:
    """The person follows the robot 0.25 s late, 3 cm to the left and 20 cm nearer."""
    robot = robot_stream(WASHOUT_MOTION, seed=1)
    t_h = np.arange(0.0, robot.t_s[-1], 1 / 120)
    offset = np.array([-0.03, -0.2])
    hand = (
        np.column_stack(
            [np.interp(t_h - lag_s, robot.t_s, robot.hand_xy_m[:, k]) for k in range(2)]
        )
        + offset
    )
    meta = RecordingMetadata(
        "s01", "washout-ch3", WASHOUT_MOTION.name, 1, 0.62, extra={"tested_before": tested_before}
    )
    return Recording(meta, robot, HandStream(t_h, hand))


def test_washout_after_alignment_scores_the_true_mapping_best() -> None:
    recs = [washout_recording(_recording(m)) for m in ("cartesian", "individual")]
    truth, off = _Shift(np.array([0.03, 0.2])), _Shift(np.array([0.03, 0.17]))
    errors = washout_errors(recs, {"s01": {"individual": truth, "cartesian": off}})
    by = errors.set_index(["tested_before", "transformed_by"])["mean_distance_m"]
    assert by["cartesian", "individual"] < 2e-3  # the lag was found and removed
    assert by["cartesian", "cartesian"] == pytest.approx(0.03, abs=2e-3)
    assert len(errors) == 4


def test_washout_needs_to_know_the_mapping_tested_before() -> None:
    with pytest.raises(ValueError, match="tested before"):
        washout_recording(_recording(""))
