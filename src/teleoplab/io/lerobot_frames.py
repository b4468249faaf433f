"""Session logs as LeRobot frames: episodes, features, and the resampling between them.

A LeRobot dataset is frames at one rate (``fps``) grouped in episodes, each frame a set of
named features. An :class:`Episode` is a stretch ``[t0_s, t1_s)`` of a session with its task
string and metadata (a pick-and-place trial with its feedback condition; a whole ``teleoplab
run`` session). Frame ``k`` of an episode is the session at ``t0_s + k / fps``: each feature
takes, per stream, the latest sample at or before that time (a zero-order hold, what a policy
would have seen), as float32.

Features (:func:`features_for`; names are ``stream.field``):

======================== ==================================================================
``observation.state``    tracked hand, robot hand (and the planar arm's joints), gripper
                         aperture
``action``               the commanded robot hand (planar: and joint targets), aperture set
                         point
``observation.pressure`` 44 fingertip pressure cells (N), the newest frame
``observation.wrist_accel`` the wrist accelerometer's three samples of the tick (m/s^2)
``observation.grip``     grip force, the pads' pressure and the device aperture the renderer
                         used
``action.haptics``       motor torque and coil forces sent, vibration rendered per finger
======================== ==================================================================
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from teleoplab.errors import InputError
from teleoplab.io.sessionlog import Session

Columns = tuple[tuple[str, str], ...]  # (stream, field) per element of a feature's vector


def _cols(stream: str, *fields: str) -> Columns:
    return tuple((stream, f) for f in fields)


_ACCEL = tuple(f"a{k}_{axis}_m_s2" for k in range(3) for axis in "xyz")
_PRESSURE = tuple(f"{side}{i:02d}_n" for side in "lr" for i in range(22))
_HAPTIC_FEATURES: dict[str, Columns] = {
    "observation.pressure": _cols("pressure", *_PRESSURE),
    "observation.wrist_accel": _cols("gripper_state", *_ACCEL),
    "observation.grip": _cols(
        "renderer", "grip_force_n", "pressure_index_n", "pressure_thumb_n", "device_aperture_m"
    ),
    "action.haptics": (
        *_cols("haptic_command", "torque_nm", "thumb_n", "index_n"),
        *_cols("renderer", "vibration_index_rendered_n", "vibration_thumb_rendered_n"),
    ),
}
_ARM_FEATURES: dict[int, dict[str, Columns]] = {
    2: {
        "observation.state": (
            *_cols("hand", "x_m", "y_m"),
            *_cols("robot_hand", "x_m", "y_m", "q0_rad", "q1_rad"),
            *_cols("gripper_state", "aperture_m"),
        ),
        "action": (
            *_cols("robot_command", "x_m", "y_m", "q0_rad", "q1_rad"),
            *_cols("gripper_command", "setpoint_m"),
        ),
    },
    3: {
        "observation.state": (
            *_cols("hand", "x_m", "y_m", "z_m"),
            *_cols("robot_hand", "x_m", "y_m", "z_m"),
            *_cols("gripper_state", "aperture_m"),
        ),
        "action": (
            *_cols("robot_command", "x_m", "y_m", "z_m"),
            *_cols("gripper_command", "setpoint_m"),
        ),
    },
}


@dataclass(frozen=True)
class Episode:
    """``[t0_s, t1_s)`` of a session (session clock), its task and its metadata (JSON-able
    scalars: subject, block, trial, the feedback condition)."""

    t0_s: float
    t1_s: float
    task: str
    metadata: dict[str, Any] = field(default_factory=dict)

    def times_s(self, fps: int) -> np.ndarray:
        """The frames' session times."""
        n = max(1, int(np.floor((self.t1_s - self.t0_s) * fps + 1e-9)))
        return self.t0_s + np.arange(n) / fps


def session_dims(session: Session) -> int:
    """2 for a planar-arm session, 3 for a Cartesian one (its ``robot_hand`` has ``z_m``)."""
    robot = session.streams.get("robot_hand")
    if robot is None:
        raise InputError("not a teleoperation session log: it has no robot_hand stream")
    return 3 if "z_m" in robot.fields else 2


def features_for(session: Session) -> dict[str, Columns]:
    """The features this session can give: the arm's, and the haptic ones whose streams it
    has (a session without the haptic chain has none of them)."""
    features = dict(_ARM_FEATURES[session_dims(session)])
    for name, cols in _HAPTIC_FEATURES.items():
        if all(s in session.streams and f in session.streams[s].fields for s, f in cols):
            features[name] = cols
    for name, cols in features.items():
        for s, f in cols:
            if s not in session.streams or f not in session.streams[s].fields:
                raise InputError(f"feature {name} needs {s}.{f}, which this log does not have")
    return features


def frames(
    session: Session, episode: Episode, features: dict[str, Columns], fps: int
) -> dict[str, np.ndarray]:
    """Each feature's ``(n_frames, width)`` float32 values over the episode."""
    t = episode.times_s(fps)
    out: dict[str, np.ndarray] = {}
    rows: dict[str, np.ndarray] = {}
    for name, cols in features.items():
        columns = []
        for stream_name, field_name in cols:
            stream = session.streams[stream_name]
            if stream_name not in rows:
                if len(stream) == 0:
                    raise InputError(f"stream {stream_name} is empty: cannot make frames")
                rows[stream_name] = np.maximum(np.searchsorted(stream.t_s, t, "right") - 1, 0)
            columns.append(stream.column(field_name)[rows[stream_name]])
        out[name] = np.column_stack(columns).astype(np.float32)
    return out


def feature_names(cols: Columns) -> list[str]:
    return [f"{s}.{f}" for s, f in cols]


__all__ = ["Episode", "feature_names", "features_for", "frames", "session_dims"]
