"""Score one targeting trial: segment it, then compute the thirteen metrics of 3.4.1."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.analysis import reach_metrics as rm
from teleoplab.analysis.kinematics import (
    DEFAULT_WINDOW_S,
    Kinematics,
    end_derivatives,
    kinematics_of,
    path_length_m,
    window_samples,
)
from teleoplab.analysis.segmentation import Segment, find_segment
from teleoplab.validation import FloatArray, check_metres, check_points


@dataclass(frozen=True)
class ReachScore:
    """The metrics of one trial; field names are the keys of ``teleoplab metrics reach``."""

    final_direction_error_deg: float
    final_extent_error_m: float
    final_distance_error_m: float
    initial_direction_error_deg: float
    min_jerk_error_m: float
    human_inefficiency: float
    robot_inefficiency: float
    human_linearity_index: float
    robot_linearity_index: float
    human_mean_speed_m_s: float
    human_peak_speed_m_s: float
    robot_mean_speed_m_s: float
    robot_peak_speed_m_s: float
    direction_correction_deg: float
    threshold_m_s: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


METRIC_NAMES: tuple[str, ...] = tuple(
    name for name in ReachScore.__dataclass_fields__ if name != "threshold_m_s"
)
"""The thirteen metrics plus the direction correction (the δ used is not a metric)."""


def score_reach(
    t_s: ArrayLike,
    human_xy_m: ArrayLike,
    robot_xy_m: ArrayLike,
    target_xy_m: ArrayLike,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    end_rule: str = "settled",
) -> ReachScore:
    """Score one trial whose samples run from one target's appearance to the next.

    Positions are in metres: the human's hand in the human shoulder frame, the robot's hand and
    the target in the robot shoulder frame, all sampled at ``t_s``. The trial is segmented on
    the human's hand speed (3.4.1); the robot's start is its first sample and its final
    position is where it is when the human's hand stops (``end_rule``: see
    :func:`~teleoplab.analysis.segmentation.find_segment`).
    """
    t = np.asarray(t_s, dtype=np.float64)
    both = kinematics_of(
        t,
        {
            "human": check_metres(check_points(human_xy_m, "human"), "human"),
            "robot": check_metres(check_points(robot_xy_m, "robot"), "robot"),
        },
        window_s=window_s,
    )
    human, robot = both["human"], both["robot"]
    target = check_points(target_xy_m, "target", allow_single=True)[0]
    edge = window_samples(float(np.median(np.diff(t))), window_s) // 2
    segment = find_segment(human.speed_m_s, human.xy_m, edge=edge, end_rule=end_rule)
    return _score(human, robot, target, segment)


def _score(
    human: Kinematics, robot: Kinematics, target: FloatArray, segment: Segment
) -> ReachScore:
    s = segment.slice()
    t = human.t_s[s]
    start, final = robot.xy_m[0], robot.xy_m[segment.end]
    final_dir = rm.final_direction_error_deg(start, target, final)
    initial_dir = rm.initial_direction_error_deg(robot.xy_m, target)
    human_path_m = path_length_m(human.xy_m[s])
    speed_ends, accel_ends = end_derivatives(t, human_path_m)
    return ReachScore(
        final_direction_error_deg=final_dir,
        final_extent_error_m=rm.final_extent_error_m(start, target, final),
        final_distance_error_m=rm.final_distance_error_m(target, final),
        initial_direction_error_deg=initial_dir,
        min_jerk_error_m=rm.min_jerk_error_m(t, human_path_m, speed_ends, accel_ends),
        human_inefficiency=rm.inefficiency(human.xy_m[s]),
        robot_inefficiency=rm.inefficiency(robot.xy_m[s]),
        human_linearity_index=rm.linearity_index(human.xy_m[s]),
        robot_linearity_index=rm.linearity_index(robot.xy_m[s]),
        human_mean_speed_m_s=rm.mean_speed_m_s(t, human.xy_m[s]),
        human_peak_speed_m_s=rm.peak_speed_m_s(human.speed_m_s[s]),
        robot_mean_speed_m_s=rm.mean_speed_m_s(t, robot.xy_m[s]),
        robot_peak_speed_m_s=rm.peak_speed_m_s(robot.speed_m_s[s]),
        direction_correction_deg=rm.direction_correction_deg(initial_dir, final_dir),
        threshold_m_s=segment.threshold_m_s,
    )
