"""The robot's side of the calibration (3.3.1): what it traces when, and the source of its command.

:class:`TracingSchedule` lays the chapter 3 motions out on the session clock: a smooth move to
each motion's start, a pause, then the motion ``viewings`` times in a row ("each set of
trajectories twice consecutively", 3.3.1) with a pause between viewings, holding the end point
after the last one.

:class:`MotionPlayback` puts that schedule where the runtime expects the motion mapping.

Why a command source in the mapping's seat: the robot must really be driven through the
runtime -- the safety supervisor (speed cap, workspace clamp, dropout, e-stop), the elbow-out
IK, the simulated arm's joint PD and the session log -- exactly as in teleoperation, so the
person watches the arm the loop moves, and the recorded robot stream is the measured arm, as in
2.3 ("all seven joint angles of the PR2's right arm"). The loop already calls
``runtime.mapping.transform_point(x, y)`` for every hand sample; returning the schedule's
position at the current session time instead of a function of the hand needs no new runtime
hook. Two consequences, both wanted: the hand sample reaches the playback on its way, so it is
recorded on the same clock as the robot; and a person who leaves (no samples) stops the robot
through the runtime's own dropout path, since a calibration without the person is worthless.
The command updates at the tracker's rate (120 Hz) and the arm's 1 kHz PD smooths it, as when
the Vicon stream drove the PR2 in 3.2.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from teleoplab.calibration.trajectories import Motion
from teleoplab.errors import ConfigError
from teleoplab.mapping._base import MotionMapping
from teleoplab.runtime.backends.sim import minimum_jerk
from teleoplab.validation import FloatArray


class SampledMotion:
    """A motion's hand path sampled every ``dt_s`` once, looked up by linear interpolation.

    :meth:`Motion.position` rebuilds the curve's arc-length table on every call (about 2 ms):
    fine for a recording, far too slow for a 1 kHz tick. Sampled at 1 ms, the interpolation
    error at the motions' speeds and curvatures is below a micrometre.
    """

    def __init__(self, motion: Motion, dt_s: float = 1e-3) -> None:
        self.motion = motion
        self.dt_s = float(dt_s)
        n = int(np.ceil(motion.duration_s / dt_s)) + 2
        xy = motion.position(np.arange(n) * dt_s)
        self._x, self._y = xy[:, 0].tolist(), xy[:, 1].tolist()  # floats: no numpy per tick

    def position(self, t_s: float) -> tuple[float, float]:
        """The hand at ``t_s`` after the motion's start (held at both ends)."""
        u = min(max(t_s, 0.0), self.motion.duration_s) / self.dt_s
        k = min(int(u), len(self._x) - 2)
        w = u - k
        x, y = self._x, self._y
        return x[k] + w * (x[k + 1] - x[k]), y[k] + w * (y[k + 1] - y[k])


@dataclass(frozen=True)
class Viewing:
    """One viewing of one motion: the robot traces ``motion`` from ``start_s`` (session
    time) for ``motion.duration_s``. ``index`` counts viewings over the pass, ``repeat``
    counts the viewings of this motion (0 = first)."""

    sampled: SampledMotion
    index: int
    repeat: int
    start_s: float

    @property
    def motion(self) -> Motion:
        return self.sampled.motion

    @property
    def end_s(self) -> float:
        return self.start_s + self.motion.duration_s


@dataclass(frozen=True)
class _Move:
    """A minimum-jerk move (Flash & Hogan 1985) between two points, or a hold if equal."""

    start_s: float
    end_s: float
    from_xy_m: tuple[float, float]
    to_xy_m: tuple[float, float]

    def position(self, t_s: float) -> tuple[float, float]:
        span = self.end_s - self.start_s
        s = minimum_jerk((t_s - self.start_s) / span) if span > 0 else 1.0
        (ax, ay), (bx, by) = self.from_xy_m, self.to_xy_m
        return ax + (bx - ax) * s, ay + (by - ay) * s


class TracingSchedule:
    """Where the robot hand should be at every session time of one calibration pass.

    ``start_xy_m``: where the hand is when the pass begins; ``t0_s``: when it begins;
    ``move_s``: time to move to a motion's start; ``pause_s``: still time before each viewing.
    """

    def __init__(
        self,
        motions: Sequence[SampledMotion],
        *,
        viewings: int,
        start_xy_m: tuple[float, float],
        t0_s: float = 0.0,
        move_s: float = 2.0,
        pause_s: float = 1.0,
    ) -> None:
        if not motions or viewings < 1:
            raise ConfigError("a calibration pass needs at least one motion and one viewing")
        if move_s < 0 or pause_s < 0:
            raise ConfigError("move_s and pause_s must be >= 0")
        self.t0_s = float(t0_s)
        self.viewings: list[Viewing] = []
        self._moves: list[_Move] = []
        t, here = self.t0_s, (float(start_xy_m[0]), float(start_xy_m[1]))
        for sampled in motions:
            motion = sampled.motion
            first = sampled.position(0.0)
            self._moves.append(_Move(t, t + move_s, here, first))
            t += move_s
            for repeat in range(viewings):
                self._moves.append(_Move(t, t + pause_s, first, first))
                t += pause_s
                self.viewings.append(Viewing(sampled, len(self.viewings), repeat, t))
                t += motion.duration_s
            here = sampled.position(motion.duration_s)
        self.end_s = t
        self.end_xy_m = here

    @property
    def duration_s(self) -> float:
        return self.end_s - self.t0_s

    def viewing_at(self, t_s: float) -> Viewing | None:
        for v in self.viewings:
            if v.start_s <= t_s < v.end_s:
                return v
        return None

    def position(self, t_s: float) -> tuple[float, float]:
        """The commanded hand [m] at session time ``t_s`` (held at the ends)."""
        v = self.viewing_at(t_s)
        if v is not None:
            return v.sampled.position(t_s - v.start_s)
        for move in self._moves:
            if move.start_s <= t_s < move.end_s:
                return move.position(t_s)
        return self._moves[0].from_xy_m if t_s < self.t0_s else self.end_xy_m

    def fraction_done(self, t_s: float) -> float:
        if self.duration_s <= 0:
            return 1.0
        return min(max((t_s - self.t0_s) / self.duration_s, 0.0), 1.0)


@dataclass(frozen=True)
class PlaybackParams:
    """What the log's ``mapping`` metadata says about the playback (robot shoulder frame)."""

    duration_s: float
    viewings: int
    frame: str = "robot_shoulder"

    @classmethod
    def units(cls) -> dict[str, str]:
        return {"duration_s": "s", "viewings": "1"}

    def numbers(self) -> dict[str, float | bool]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "frame"}


class SampleLog:
    """Samples on the session clock, ``width`` numbers each, kept as compact columns (a pass
    of 1 kHz robot samples is millions of numbers: no per-sample Python objects)."""

    def __init__(self, width: int) -> None:
        self.width = width
        self._t = array("d")
        self._v = array("d")

    def add(self, t_s: float, *values: float) -> None:
        self._t.append(t_s)
        self._v.extend(values)

    def between(self, t0_s: float, t1_s: float) -> tuple[FloatArray, FloatArray]:
        """Times ``(n,)`` and values ``(n, width)`` with ``t0_s <= t <= t1_s`` (copies)."""
        t = np.frombuffer(self._t, dtype=np.float64)
        v = np.frombuffer(self._v, dtype=np.float64).reshape(-1, self.width)
        sel = (t >= t0_s) & (t <= t1_s)
        return t[sel].copy(), v[sel].copy()

    def clear(self) -> None:
        self._t, self._v = array("d"), array("d")

    def drain(self) -> tuple[FloatArray, FloatArray]:
        """Everything so far (times, values) and start afresh."""
        t, v = self._t, self._v
        self.clear()
        return np.asarray(t, dtype=np.float64), np.asarray(v, dtype=np.float64).reshape(
            -1, self.width
        )

    def __len__(self) -> int:
        return len(self._t)


class MotionPlayback(MotionMapping[PlaybackParams]):
    """The runtime's command source during calibration (see the module docstring).

    ``transform_point(x, y)`` returns where :attr:`schedule` puts the robot hand at
    ``now_s()`` (:attr:`hold_xy_m` while there is no schedule), less the supervisor's clutch
    offset ``offset_m()`` (a re-latch shifts teleoperation, not a programmed motion), and,
    while :attr:`recording`,
    logs the hand sample in :attr:`hands` (``x_m, y_m``) at that time. ``now_s`` is the
    session clock (the runtime's, bound by the activity; a test may pass its own). The
    schedule is swapped between passes (a redo).
    """

    name = "calibration_playback"
    params_type = PlaybackParams

    def __init__(
        self, schedule: TracingSchedule | None, now_s: Callable[[], float] | None = None
    ) -> None:
        self.schedule = schedule
        self.now_s: Callable[[], float] = now_s or (lambda: 0.0)
        self.hands = SampleLog(2)
        self.recording = True
        self.offset_m: Callable[[], tuple[float, float]] = lambda: (0.0, 0.0)
        self.hold_xy_m = (0.0, 0.0) if schedule is None else schedule.position(schedule.t0_s)
        self.params_ = PlaybackParams(
            0.0 if schedule is None else schedule.duration_s,
            0 if schedule is None else len(schedule.viewings),
        )

    def get_settings(self) -> dict[str, Any]:
        views = [] if self.schedule is None else self.schedule.viewings
        return {"motions": list(dict.fromkeys(v.motion.name for v in views))}

    def _fit_params(self, human: FloatArray, robot: FloatArray, **kwargs: Any) -> PlaybackParams:
        raise ConfigError("a calibration playback is scheduled, not fitted")

    def _point(self, params: PlaybackParams, x: float, y: float) -> tuple[float, float]:
        t = self.now_s()
        if self.recording:
            self.hands.add(t, x, y)
        x, y = self._at(t)
        ox, oy = self.offset_m()  # the supervisor adds its clutch offset: take it back out
        return x - ox, y - oy

    def _at(self, t_s: float) -> tuple[float, float]:
        schedule = self.schedule
        return self.hold_xy_m if schedule is None else schedule.position(t_s)

    def _transform_array(self, params: PlaybackParams, xy: FloatArray) -> FloatArray:
        return np.tile(np.array(self._here()), (len(xy), 1))

    def _here(self) -> tuple[float, float]:
        return self._at(self.now_s())

    def _jacobian_array(self, params: PlaybackParams, xy: FloatArray) -> FloatArray:
        return np.zeros((len(xy), 2, 2))  # the command does not depend on the hand


__all__ = [
    "MotionPlayback",
    "PlaybackParams",
    "SampleLog",
    "SampledMotion",
    "TracingSchedule",
    "Viewing",
]
