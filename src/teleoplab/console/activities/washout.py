"""The mimicking washout task of 3.3.4 inside the console's targeting run.

"After filling out the TLX survey for a motion mapping, the subject did a mimicking task
similar to the calibration [...] The subject mimicked the robot completing the trajectory
shown in the top right plot of Fig. 3.3 for two one-minute segments [...] The data for this
task was recorded in the same manner as the calibration data" (3.3.4). So the robot is driven
exactly as in the console's calibration: :class:`~.calibration_motion.MotionPlayback` takes
the mapping's seat (inside the targeting run's :class:`~.mapping_switch.SwitchingMapping`: at
once, holding where the robot is commanded, so a person who starts mimicking as soon as the
banner shows cannot pull the robot; out of it into the next mapping with the usual blend), a
:class:`~.calibration_motion.TracingSchedule` lays out the viewings of
:data:`~teleoplab.calibration.trajectories.WASHOUT_MOTION`, and each viewing becomes a mimicry
recording (:func:`~.calibration_fit.viewing_recording`, the format ``teleoplab calibrate``
reads) with protocol ``washout-ch3`` and ``extra["tested_before"]`` = the mapping just
tested, which is what :func:`teleoplab.analysis.washout.washout_recording` aligns (3.4.3) and
``teleoplab study targeting --logs`` reads.

If the robot stops following during the washout (a dropout, the clutch; an e-stop ends the
whole run), the washout's samples so far are dropped and it starts again from where the robot
is once the robot follows again: a spoilt segment would not be the person's natural motion.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from teleoplab.calibration.preprocess import MIN_KEPT_S, TRIM_WASHOUT, preprocess
from teleoplab.calibration.recording import RecordingMetadata, write_recording
from teleoplab.calibration.trajectories import WASHOUT_MOTION, Motion
from teleoplab.console.activities._flow import Options
from teleoplab.console.activities.calibration_fit import (
    CAPTURE_RATE_HZ,
    LAG_TAIL_S,
    viewing_recording,
    viewing_samples,
)
from teleoplab.console.activities.calibration_motion import (
    MotionPlayback,
    SampledMotion,
    SampleLog,
    TracingSchedule,
    Viewing,
)
from teleoplab.errors import ConfigError
from teleoplab.studies.targeting.protocol import WASHOUT_PROTOCOL, WASHOUT_VIEWINGS

PROTOCOL = WASHOUT_PROTOCOL  # the simulated study's washout recordings are the same protocol
VIEWINGS = WASHOUT_VIEWINGS  # 3.3.4: "two one-minute segments"
OPTIONS = (
    "washout",  # run the washout after each mapping's TLX (3.3.4); false turns it off
    "washout_viewings",  # segments per washout (3.3.4: 2)
    "washout_loops",  # loops per segment (default: the motion's own 5, about a minute)
    "washout_loop_period_s",  # time per loop (default: the motion's own)
    "washout_move_s",  # move to the motion's start
    "washout_pause_s",  # still before each segment
)
# the lag search 3.4.3's alignment uses (the preprocessing's default, as washout_recording calls it)
_LAG_SEARCH_S = float(inspect.signature(preprocess).parameters["max_lag_s"].default)
_MIN_LAG_FRAMES = 200  # calibration.align: hand frames that must overlap every searched lag
# The shortest segment 3.4.3's alignment can use: the trim (2 s + 0.5 s) plus the 5 s it keeps,
# and the lag search (+-3 s) with 200 overlapping hand frames at 120 Hz (the person's own lag
# is covered by the hand samples kept LAG_TAIL_S after a segment).
MIN_VIEWING_S = math.ceil(
    max(
        TRIM_WASHOUT.start_s + TRIM_WASHOUT.end_s + MIN_KEPT_S,
        2 * _LAG_SEARCH_S + _MIN_LAG_FRAMES / CAPTURE_RATE_HZ,
    )
)


@dataclass(frozen=True)
class WashoutSettings:
    """What each washout traces; ``enabled`` False: no washout (a lab turned it off)."""

    enabled: bool
    motion: Motion
    viewings: int
    move_s: float
    pause_s: float

    @classmethod
    def from_options(cls, o: Options) -> WashoutSettings:
        loops = o.optional_integer("washout_loops", low=1, high=20)
        period = o.optional_number("washout_loop_period_s", low=0.5, high=60.0)
        motion = WASHOUT_MOTION
        if loops is not None:
            motion = replace(motion, n_loops=loops)
        if period is not None:
            motion = replace(motion, loop_period_s=period, ramp_s=min(motion.ramp_s, period / 4))
        settings = cls(
            enabled=o.flag("washout", True),
            motion=motion,
            viewings=o.integer("washout_viewings", VIEWINGS, low=1, high=4),
            move_s=o.number("washout_move_s", 2.0, low=0.2, high=10.0),
            pause_s=o.number("washout_pause_s", 1.0, low=0.0, high=10.0),
        )
        if settings.enabled and motion.duration_s < MIN_VIEWING_S:
            raise ConfigError(
                f"{o.activity}: a washout segment must last at least {MIN_VIEWING_S} s (3.4.3's "
                f"alignment trims {TRIM_WASHOUT.start_s:g} s + {TRIM_WASHOUT.end_s:g} s, keeps "
                f"{MIN_KEPT_S:g} s and searches lags of +-{_LAG_SEARCH_S:g} s); washout_loops x "
                f"washout_loop_period_s gives {motion.duration_s:.1f} s"
            )
        return settings


def save_washout(
    views: list[tuple[RecordingMetadata, tuple[Any, ...]]], paths: list[Path]
) -> list[Path]:
    """Write each ``(metadata, viewing_samples(...))`` as a mimicry recording (in a worker
    process: everything here pickles)."""
    return [write_recording(path, viewing_recording(meta, samples))
            for (meta, samples), path in zip(views, paths, strict=True)]  # fmt: skip


class WashoutBlock:
    """One washout (after the mapping ``tested``): the robot's schedule and the samples.

    The targeting activity puts :attr:`playback` in the runtime's mapping seat, then calls
    :meth:`step` every tick until it returns True; :meth:`views` are then the segments to
    save. ``show(kind, data)`` queues a screen (the activity's).
    """

    def __init__(
        self,
        settings: WashoutSettings,
        sampled: SampledMotion,
        *,
        tested: str,
        label: str,
        subject: str,
        arm_length_m: float,
        show: Callable[[str, dict[str, Any]], str],
    ) -> None:
        self.settings, self.sampled = settings, sampled
        self.tested, self.label, self.subject = tested, label, subject
        self.arm_length_m = arm_length_m
        self.show = show
        self.playback = MotionPlayback(None)
        self.robot = SampleLog(4)  # q0_rad, q1_rad, x_m, y_m of every tick during segments
        self.schedule: TracingSchedule | None = None
        self.viewing: Viewing | None = None
        self.attempt = 0
        self.progress = 0.0
        self.paused: str | None = None  # why the robot stopped following, while it has not

    def bind(self, runtime: Any) -> None:
        self.playback.now_s = runtime.clock.now_s
        self.playback.offset_m = lambda: runtime.safety.offset

    def start(self, log: Any, t0_s: float, here: tuple[float, float]) -> None:
        """A pass from ``here`` at ``t0_s`` (the first, or again after the robot stopped)."""
        s = self.settings
        self.attempt += 1
        self.schedule = TracingSchedule([self.sampled], viewings=s.viewings, start_xy_m=here,
                                        t0_s=t0_s, move_s=s.move_s, pause_s=s.pause_s)  # fmt: skip
        self.playback.schedule, self.playback.hold_xy_m = self.schedule, here
        self.playback.hands.clear()
        self.playback.recording = True
        self.robot.clear()
        self.viewing, self.paused, self.progress = None, None, 0.0
        log.event(t0_s, "washout_start", {"mapping": self.tested, "label": self.label,
                                          "attempt": self.attempt,
                                          "viewings": s.viewings,
                                          "motion": s.motion.name})  # fmt: skip
        self._screen(None)

    def step(self, runtime: Any, log: Any, t_s: float, follows: bool) -> bool:
        """One tick; True once the last segment (and the person's lag after it) is recorded."""
        state = runtime.devices.robot.read(t_s)
        here = (state.x_m, state.y_m)
        if self.paused is not None:
            self.playback.hold_xy_m = here
            if follows:
                self.start(log, t_s + runtime.period_s, here)
            return False
        if not follows:
            self._spoil(log, t_s, runtime.safety.state.name, here)
            return False
        schedule = self.schedule
        assert schedule is not None, "start() before step()"
        self.progress = schedule.fraction_done(t_s)
        viewing = schedule.viewing_at(t_s)
        if viewing is not None:
            self.robot.add(t_s, state.q0_rad, state.q1_rad, state.x_m, state.y_m)
        if viewing is not self.viewing:
            if self.viewing is not None:
                log.event(t_s, "washout_viewing_end", self._event(self.viewing))
            self.viewing = viewing
            if viewing is not None:
                log.event(t_s, "washout_viewing_start", self._event(viewing))
                if viewing.index > 0:
                    self._screen(viewing)
        if t_s < schedule.end_s + LAG_TAIL_S:
            return False
        self.playback.recording = False
        self.playback.schedule, self.playback.hold_xy_m = None, schedule.end_xy_m
        log.event(t_s, "washout_end", {"mapping": self.tested, "attempt": self.attempt})
        return True

    def views(self) -> list[tuple[RecordingMetadata, tuple[Any, ...]]]:
        """Each segment's metadata and samples (after :meth:`step` returned True)."""
        assert self.schedule is not None
        hands, robot = self.playback.hands, self.robot
        return [(self._metadata(v), viewing_samples(v, hands, robot))
                for v in self.schedule.viewings]  # fmt: skip

    def _metadata(self, v: Viewing) -> RecordingMetadata:
        m = v.motion
        return RecordingMetadata(
            subject=self.subject, protocol=PROTOCOL, motion=m.name, trial=v.index,
            human_arm_length_m=self.arm_length_m, source="console pointer",
            extra={"tested_before": self.tested, "label": self.label, "attempt": self.attempt,
                   "repeat": v.repeat, "n_loops": m.n_loops, "loop_period_s": m.loop_period_s},
        )  # fmt: skip

    def _spoil(self, log: Any, t_s: float, why: str, here: tuple[float, float]) -> None:
        v = self.viewing
        self.paused, self.viewing = why, None
        self.playback.schedule, self.playback.hold_xy_m = None, here
        self.playback.recording = False
        log.event(t_s, "washout_spoilt", {"mapping": self.tested, "attempt": self.attempt,
                                          "state": why,
                                          "viewing": None if v is None else v.index})  # fmt: skip
        self._screen(None, note=f"The robot stopped ({why}), so this washout starts again "
                                "once the robot follows you.")  # fmt: skip

    def _event(self, v: Viewing) -> dict[str, Any]:
        return {"mapping": self.tested, "attempt": self.attempt, "index": v.index}

    def _screen(self, v: Viewing | None, note: str | None = None) -> None:
        count = self.settings.viewings
        index = 0 if v is None else v.index
        self.show("washout_progress", {
            "mapping_label": self.label, "index": index, "count": count,
            "description": self.settings.motion.description,
            "fraction": round(index / count, 4), "note": note,
        })  # fmt: skip


__all__ = [
    "MIN_VIEWING_S",
    "OPTIONS",
    "PROTOCOL",
    "WashoutBlock",
    "WashoutSettings",
    "save_washout",
]
