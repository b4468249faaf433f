"""Cut a targeting session log into trials (3.3.2, 3.4.1).

The session holds the streams and events agreed with the targeting protocol (see the
"Targeting session" contract in ``docs/DEVELOPING.md``): ``hand`` (human hand, human shoulder
frame, 120 Hz), ``robot_command`` and ``robot_hand`` (commanded and actual robot hand, robot
shoulder frame) and a ``target_shown`` event per target. As in the dissertation's rough
segmentation, a trial runs from one target's appearance to the next, or to an earlier
``trial_end`` or ``set_end`` event (so the last trial of a set does not run into the rest); it
holds the still period before the reach, the reach and the still period after it.
The robot streams are resampled onto the hand's clock by linear interpolation (2.3).

A hand stream that is not evenly sampled (a pointer in the operator console: an event when it
moves, repeats on a 120 Hz grid while it is held, now and then a late message) is first put on
an even clock at its stream's nominal rate, bridging intervals up to :data:`MAX_BRIDGE_S` by
linear interpolation as chapter 2's preprocessing does for short occlusions (2.3); a longer
gap stays a gap and the scoring refuses the trial with the reason. An evenly sampled stream
(motion capture, the simulated studies) is used as it is.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from tqdm import tqdm

from teleoplab.analysis.kinematics import MAX_GAP_FACTOR
from teleoplab.analysis.reach_score import METRIC_NAMES, score_reach
from teleoplab.errors import FileFormatError, InputError
from teleoplab.validation import FloatArray

if TYPE_CHECKING:
    from teleoplab.io.sessionlog import Session
    from teleoplab.runtime.session_config import JSONObject

HAND_STREAM = "hand"
ROBOT_COMMAND_STREAM = "robot_command"
ROBOT_HAND_STREAM = "robot_hand"
TARGET_EVENT = "target_shown"
END_EVENTS = ("trial_end", "set_end")
"""Optional events that end a trial early (e.g. before a rest between sets)."""
TARGET_KEYS = ("index", "set", "mapping", "x_m", "y_m")
MAX_BRIDGE_S = 0.05
"""Longest interval of an unevenly sampled hand stream bridged by interpolation (s)."""


@dataclass(frozen=True)
class TargetingTrial:
    """One target's samples: time (s), human hand (m), actual and commanded robot hand (m)."""

    subject: str
    mapping: str
    set: int
    index: int
    target_xy_m: FloatArray
    t_s: FloatArray
    human_xy_m: FloatArray
    robot_xy_m: FloatArray
    robot_command_xy_m: FloatArray


def _xy(session: Session, name: str) -> tuple[FloatArray, FloatArray]:
    try:
        stream = session.streams[name]
    except KeyError:
        raise FileFormatError(
            f"targeting session has no {name!r} stream (streams: {sorted(session.streams)}); "
            "was it written by the targeting protocol?"
        ) from None
    return stream.t_s, np.column_stack([stream.column("x_m"), stream.column("y_m")])


def _even_clock(
    t_s: FloatArray, xy: FloatArray, rate_hz: float | None
) -> tuple[FloatArray, FloatArray]:
    """``(t_s, xy)`` on an even clock at ``rate_hz`` if it is unevenly sampled (see the module
    docstring); grid points inside intervals longer than :data:`MAX_BRIDGE_S` are left out."""
    dt = np.diff(t_s)
    if dt.size == 0 or not rate_hz or dt.max() <= MAX_GAP_FACTOR * float(np.median(dt)):
        return t_s, xy
    step = 1.0 / float(rate_hz)
    grid = t_s[0] + step * np.arange(int(np.floor((t_s[-1] - t_s[0]) / step)) + 1)
    after = np.clip(np.searchsorted(t_s, grid, side="right"), 1, len(t_s) - 1)
    bridged = (t_s[after] - t_s[after - 1] <= MAX_BRIDGE_S) | (grid == t_s[after - 1])
    grid = grid[bridged]
    return grid, _on_clock(grid, t_s, xy)


def _on_clock(t_s: FloatArray, src_t_s: FloatArray, src_xy: FloatArray) -> FloatArray:
    return np.column_stack([np.interp(t_s, src_t_s, src_xy[:, k]) for k in range(2)])


def _boundaries(session: Session) -> list[tuple[float, JSONObject | None]]:
    """Times at which a trial starts (with its target) or ends (``None``), in order."""
    marks: list[tuple[float, JSONObject | None]] = []
    for event in session.events:
        if event.kind == TARGET_EVENT:
            missing = [k for k in TARGET_KEYS if k not in event.data]
            if missing:
                raise FileFormatError(
                    f"{TARGET_EVENT} event at {event.t_s:.3f} s lacks {', '.join(missing)}"
                )
            marks.append((float(event.t_s), dict(event.data)))
        elif event.kind in END_EVENTS:
            marks.append((float(event.t_s), None))
    marks.sort(key=lambda m: (m[0], m[1] is not None))  # an end before a start at one time
    return marks


def cut_trials(session: Session) -> list[TargetingTrial]:
    """Per-trial arrays of a targeting session (a :class:`teleoplab.io.sessionlog.Session`)."""
    t_s, human = _xy(session, HAND_STREAM)
    t_s, human = _even_clock(t_s, human, session.streams[HAND_STREAM].rate_hz)
    robot_t, robot = _xy(session, ROBOT_HAND_STREAM)
    command_t, command = _xy(session, ROBOT_COMMAND_STREAM)
    keep = (t_s >= max(robot_t[0], command_t[0])) & (t_s <= min(robot_t[-1], command_t[-1]))
    t_s, human = t_s[keep], human[keep]
    robot, command = _on_clock(t_s, robot_t, robot), _on_clock(t_s, command_t, command)
    subject = str(session.metadata.get("subject", "unknown"))
    marks = [*_boundaries(session), (float("inf"), None)]
    if not any(data is not None for _, data in marks):
        raise InputError(f"targeting session of subject {subject} has no {TARGET_EVENT} events")
    trials = []
    for (start_s, data), (end_s, _) in itertools.pairwise(marks):
        if data is None:
            continue
        s = (t_s >= start_s) & (t_s < end_s)
        trials.append(
            TargetingTrial(
                subject=subject,
                mapping=str(data["mapping"]),
                set=int(data["set"]),
                index=int(data["index"]),
                target_xy_m=np.array([data["x_m"], data["y_m"]], float),
                t_s=t_s[s],
                human_xy_m=human[s],
                robot_xy_m=robot[s],
                robot_command_xy_m=command[s],
            )
        )
    return trials


TRIAL_COLUMNS = (
    "subject",
    "mapping",
    "set",
    "index",
    "target_x_m",
    "target_y_m",
    "start_x_m",
    "start_y_m",
)
"""Each trial's identity, its target and the robot's start (both robot frame, m)."""


#: The metrics of 3.4.1 that read the robot's hand: scored again on the *commanded* hand (the
#: mapping's output before the arm's own dynamics), beside the dissertation's on the actual
#: hand (the segment is the human hand's either way, so the human metrics are the same).
ROBOT_METRICS: tuple[str, ...] = tuple(
    m for m in METRIC_NAMES if not m.startswith("human_") and m != "min_jerk_error_m"
)
_UNITS = ("_deg", "_m_s", "_m")


def command_column(metric: str) -> str:
    """The column of ``metric`` on the command: ``_command`` before the unit suffix
    (``initial_direction_error_deg`` -> ``initial_direction_error_command_deg``)."""
    for unit in _UNITS:
        if metric.endswith(unit):
            return f"{metric[: -len(unit)]}_command{unit}"
    return f"{metric}_command"


COMMAND_METRICS: tuple[str, ...] = tuple(command_column(m) for m in ROBOT_METRICS)
COMMAND_IDE = command_column("initial_direction_error_deg")


def _command_metrics(trial: TargetingTrial, end_rule: str) -> dict[str, float]:
    try:
        score = score_reach(
            trial.t_s, trial.human_xy_m, trial.robot_command_xy_m, trial.target_xy_m,
            end_rule=end_rule,
        ).as_dict()  # fmt: skip
    except InputError:
        return dict.fromkeys(COMMAND_METRICS, np.nan)
    return {command_column(m): float(score[m]) for m in ROBOT_METRICS}


def score_trials(
    trials: Iterable[TargetingTrial], *, progress: bool = False, end_rule: str = "settled"
) -> pd.DataFrame:
    """One row per trial: its identity, the metrics of 3.4.1 and the δ used, then the robot's
    metrics on the command (:data:`COMMAND_METRICS`). ``end_rule``: where a reach ends
    (:data:`~teleoplab.analysis.segmentation.END_RULES`).

    A trial that cannot be scored (the hand never moved or never stopped, too few samples) keeps
    its row with NaN metrics and the reason in ``error``, so nothing is silently lost.
    """
    rows = []
    for trial in tqdm(list(trials), desc="scoring trials", disable=not progress):
        row: dict[str, object] = dict(
            zip(
                TRIAL_COLUMNS,
                (
                    trial.subject,
                    trial.mapping,
                    trial.set,
                    trial.index,
                    *trial.target_xy_m,
                    *(trial.robot_xy_m[0] if len(trial.robot_xy_m) else (np.nan, np.nan)),
                ),
                strict=True,
            )
        )
        try:
            row |= score_reach(
                trial.t_s, trial.human_xy_m, trial.robot_xy_m, trial.target_xy_m,
                end_rule=end_rule,
            ).as_dict()  # fmt: skip
            row["error"] = ""
        except InputError as exc:
            row |= dict.fromkeys((*METRIC_NAMES, "threshold_m_s"), np.nan)
            row["error"] = str(exc)
        row |= _command_metrics(trial, end_rule)
        rows.append(row)
    columns = [*TRIAL_COLUMNS, *METRIC_NAMES, "threshold_m_s", "error", *COMMAND_METRICS]
    return pd.DataFrame(rows, columns=columns)


def score_session(
    session: Session, *, progress: bool = False, end_rule: str = "settled"
) -> pd.DataFrame:
    """Cut a targeting session into trials and score each (:func:`score_trials`)."""
    return score_trials(cut_trials(session), progress=progress, end_rule=end_rule)
