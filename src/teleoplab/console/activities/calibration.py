"""``calibration``: the chapter 3 calibration by mimicry with a real person (3.3.1).

The robot traces the four motions of Fig. 3.3, each viewed ``viewings`` times in a row, while
the person follows it with the pointer "as closely as possible using only comfortable and
natural movements" (3.3.1). The robot is driven through the runtime by
:class:`~.calibration_motion.MotionPlayback` (why: see that module). The pass starts once the
person's pointer samples arrive, so no viewing is lost to a late start. Then, while the robot
holds, the recordings are fitted in a worker thread exactly as ``teleoplab calibrate`` fits
them (:mod:`.calibration_fit`), and the page shows the warped workspace and the report: *keep*
saves the mappings next to the session log (:func:`teleoplab.calibration.kept.load_calibration`
reads them for later activities), *redo* runs a new pass (the earlier recordings stay on disk).

Screens: ``calibration_progress`` ``{motion, description, index, count, repeat, fraction,
path_m}`` at each viewing's start and when fitting starts (``motion`` null);
``calibration_result`` ``{figure_url, report, choices, error}``, answered ``{choice: "keep" |
"redo"}``. ``state()`` adds ``phase`` (``waiting``, ``tracing``, ``fitting``, ``result``,
``done``), ``progress`` (0..1 over the pass), ``motion`` and ``viewing``.
"""

from __future__ import annotations

import dataclasses
import json
import threading
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from teleoplab.calibration.kept import KEPT_FILE
from teleoplab.calibration.preprocess import TRIM_CH2, Trim
from teleoplab.calibration.recording import RecordingMetadata
from teleoplab.calibration.trajectories import CHAPTER3_MOTIONS, Motion, get_motion
from teleoplab.console.activities._flow import (
    Answers,
    Options,
    run_isolated,
    start_when_the_person_arrives,
)
from teleoplab.console.activities.base import Activity, ActivityContext
from teleoplab.console.activities.calibration_fit import (
    CalibrationOutcome,
    fit_viewings,
    viewing_samples,
)
from teleoplab.console.activities.calibration_motion import (
    MotionPlayback,
    SampledMotion,
    SampleLog,
    TracingSchedule,
    Viewing,
)
from teleoplab.console.activities.surveys import check_choice
from teleoplab.errors import TeleoplabError
from teleoplab.mapping import save_mapping

NAME = "calibration"
DEFAULT_ARM_LENGTH_M = 0.60  # assumed adult arm, shoulder to hand; measure it (3.3.1) and pass it
INDIVIDUAL_FILE = "mapping_individual_vs.json"
CARTESIAN_FILE = "mapping_cartesian.json"
OPTIONS = (
    "motions",  # names of chapter 3 motions (default: all four, Fig. 3.3 order)
    "viewings",  # viewings of each motion in a row (3.3.1: 2)
    "loops",  # loops per viewing (default: each motion's own, 5 = about a minute)
    "loop_period_s",  # time per loop (default: each motion's own, 11.8 s)
    "move_s",  # move to each motion's start
    "pause_s",  # still before each viewing
    "trim_start_s",  # preprocessing trim (2.3: 20 s and 2 s)
    "trim_end_s",
    "max_lag_s",  # search the person's lag within +- this (teleoplab calibrate: 3 s)
    "min_data_s",  # NO-GO below this much usable data (teleoplab calibrate: 20 s)
    "arm_length_m",  # the person's arm, shoulder to hand (3.3.1)
    "subject",
)


@dataclass(frozen=True)
class CalibrationSettings:
    motions: tuple[Motion, ...]
    viewings: int
    move_s: float
    pause_s: float
    trim: Trim
    max_lag_s: float
    min_data_s: float
    arm_length_m: float
    subject: str

    @classmethod
    def from_options(cls, given: dict[str, Any] | None) -> CalibrationSettings:
        o = Options(NAME, given, (*Activity.OPTIONS, *OPTIONS))
        names = o.names("motions", tuple(CHAPTER3_MOTIONS), CHAPTER3_MOTIONS)
        loops = o.optional_integer("loops", low=1, high=20)
        period = o.optional_number("loop_period_s", low=0.5, high=60.0)
        motions = tuple(_retimed(get_motion(n), loops, period) for n in names)
        return cls(
            motions=motions,
            viewings=o.integer("viewings", 2, low=1, high=4),
            move_s=o.number("move_s", 2.0, low=0.2, high=10.0),
            pause_s=o.number("pause_s", 1.0, low=0.0, high=10.0),
            trim=Trim(
                o.number("trim_start_s", TRIM_CH2.start_s, low=0.0, high=60.0),
                o.number("trim_end_s", TRIM_CH2.end_s, low=0.0, high=10.0),
            ),
            max_lag_s=o.number("max_lag_s", 3.0, low=0.1, high=10.0),
            min_data_s=o.number("min_data_s", 20.0, low=0.0, high=600.0),
            arm_length_m=o.number("arm_length_m", DEFAULT_ARM_LENGTH_M, low=0.3, high=1.2),
            subject=o.text("subject", "console"),
        )


def _follows(runtime: Any) -> bool:
    """The supervisor passes the command on (running, or holding through a short gap)."""
    from teleoplab.runtime.safety import SafetyState

    return runtime.safety.state in (SafetyState.RUNNING, SafetyState.HOLD)


def _xy(p: Any) -> tuple[float, float]:
    return float(p[0]), float(p[1])


def _retimed(motion: Motion, loops: int | None, period_s: float | None) -> Motion:
    changes: dict[str, Any] = {}
    if loops is not None:
        changes["n_loops"] = loops
    if period_s is not None:
        changes["loop_period_s"] = period_s
        changes["ramp_s"] = min(motion.ramp_s, period_s / 4)
    return replace(motion, **changes) if changes else motion


class CalibrationActivity(Activity):
    """See the module docstring. ``options``: the ``start`` message's (:data:`OPTIONS` and the
    base's); ``context``: the console session's folder and mappings."""

    name = NAME
    OPTIONS = (*Activity.OPTIONS, *OPTIONS)

    def __init__(self, options: dict[str, Any], context: ActivityContext) -> None:
        super().__init__(options, context)
        self.settings = CalibrationSettings.from_options(options)
        # sampled once here (server thread): a pass's schedule is then built within a tick
        self.sampled = [SampledMotion(m) for m in self.settings.motions]
        self.playback = MotionPlayback(None)
        # the robot starts where the first motion starts, so the first command is no jump
        self.home_xy_m = _xy(self.settings.motions[0].position([0.0])[0])
        self.playback.hold_xy_m = self.home_xy_m
        self.pass_schedule = self._schedule(self.home_xy_m, 0.0)  # replaced by each pass
        self.robot = SampleLog(4)  # q0_rad, q1_rad, x_m, y_m of every tick during viewings
        self.answers = Answers()
        self.phase = "waiting"
        self.attempt = 0
        self.folder: Path | None = None
        self._viewing: Viewing | None = None
        self._outcome: CalibrationOutcome | Exception | None = None
        self._fit_thread: threading.Thread | None = None
        self._result: CalibrationOutcome | None = None
        self._done = False
        self._progress = 0.0
        self._choices: dict[str, list[str]] = {}  # result screen id -> its choices
        self._hands_seen = 0

    # -- the Activity contract (docs/console-protocol.md) -----------------------------------
    def session_config(self) -> Any:
        base = super().session_config()
        s = self.settings
        return dataclasses.replace(
            base,
            options={**base.options, "robot": {"home_xy_m": self.home_xy_m}},
            metadata={
                **base.metadata,
                "subject": s.subject,
                "study_protocol": "calibration-ch3",
                "human_arm_length_m": s.arm_length_m,
                "motions": [m.name for m in s.motions],
                "viewings": s.viewings,
            },
        )

    def mapping(self) -> Any:
        return self.playback

    def log_path(self, out_dir: Path) -> Path:
        path = super().log_path(out_dir)
        self.folder = path.with_suffix("")
        return path

    def on_tick(self, runtime: Any, t_s: float) -> None:
        if self._done:
            return
        if self.playback.now_s is not runtime.clock.now_s:
            self.playback.now_s = runtime.clock.now_s
            self.playback.offset_m = lambda: runtime.safety.offset
        state = runtime.devices.robot.read(t_s)
        log = runtime.recorder.log if runtime.recorder is not None else None
        if self.phase == "waiting":
            self._wait(runtime, log, t_s, (state.x_m, state.y_m))
        elif self.phase == "tracing":
            if not _follows(runtime):
                self._abort_pass(log, t_s, runtime.safety.state.name, (state.x_m, state.y_m))
            else:
                self._trace(log, t_s, state)
        elif self.phase == "fitting" and self._outcome is not None:
            self._show_result(log, t_s, redo=True)
        for _, _, data in self.answers.take():
            self._answer(runtime, log, t_s, data)

    def handle(self, msg: dict[str, Any]) -> None:
        if msg.get("type") == "answer":
            choices = self._choices.get(str(msg.get("screen")))
            if choices is not None:
                check_choice(msg.get("data") or {}, choices)
            self.answers.answer(msg)
        super().handle(msg)

    def state(self) -> dict[str, Any]:
        v = self._viewing
        return {
            "phase": self.phase,
            "progress": round(self._progress, 4),
            "motion": v.motion.name if v is not None else None,
            "viewing": v.index if v is not None else None,
        }

    def done(self) -> bool:
        return self._done

    # -- the pass ---------------------------------------------------------------------------
    def _wait(self, runtime: Any, log: Any, t_s: float, here: tuple[float, float]) -> None:
        """Start the pass once the person is there and the robot follows its command."""
        self.playback.hold_xy_m = here
        self.playback.recording = True
        n = len(self.playback.hands)
        if runtime.safety.state.name == "ESTOP":
            self._abort_pass(log, t_s, "ESTOP", here)
            return
        if self.attempt == 0:
            start_when_the_person_arrives(runtime, log, t_s, n > self._hands_seen)
        self._hands_seen = n
        if n and _follows(runtime):
            self._start_pass(log, t_s + runtime.period_s, here)

    def _schedule(self, start_xy_m: tuple[float, float], t0_s: float) -> TracingSchedule:
        s = self.settings
        return TracingSchedule(
            self.sampled, viewings=s.viewings, start_xy_m=start_xy_m, t0_s=t0_s,
            move_s=s.move_s, pause_s=s.pause_s,
        )  # fmt: skip

    def _start_pass(self, log: Any, t0_s: float, here: tuple[float, float]) -> None:
        self.attempt += 1
        self.playback.schedule = self.pass_schedule = self._schedule(here, t0_s)
        self.playback.hands.clear()
        self.playback.recording = True
        self.robot.clear()
        self.phase = "tracing"
        if log is not None:
            log.event(t0_s, "calibration_pass_start", {"attempt": self.attempt})

    def _trace(self, log: Any, t_s: float, state: Any) -> None:
        schedule = self.pass_schedule
        self._progress = schedule.fraction_done(t_s)
        viewing = schedule.viewing_at(t_s)
        if viewing is not None:
            self.robot.add(t_s, state.q0_rad, state.q1_rad, state.x_m, state.y_m)
        if viewing is not self._viewing:
            if self._viewing is not None and log is not None:
                log.event(t_s, "viewing_end", self._viewing_event(self._viewing))
            self._viewing = viewing
            if viewing is not None:
                if log is not None:
                    log.event(t_s, "viewing_start", self._viewing_event(viewing))
                self._progress_screen(viewing)
        if t_s >= schedule.end_s + 1.0:  # a second more of hand samples: the person lags
            self._start_fit(log, t_s)

    def _viewing_event(self, v: Viewing) -> dict[str, Any]:
        return {
            "attempt": self.attempt,
            "index": v.index,
            "repeat": v.repeat,
            "motion": v.motion.name,
        }

    def _progress_screen(self, v: Viewing | None) -> None:
        count = len(self.pass_schedule.viewings)
        data: dict[str, Any] = {
            "motion": None, "description": "fitting the mapping", "index": count,
            "count": count, "repeat": None, "fraction": 1.0, "path_m": None,
        }  # fmt: skip
        if v is not None:
            path = v.motion.loop_polyline(120)
            data |= {
                "motion": v.motion.name,
                "description": v.motion.description,
                "index": v.index,
                "repeat": v.repeat,
                "fraction": round(v.index / count, 4),
                "path_m": [[round(float(x), 4), round(float(y), 4)] for x, y in path],
            }
        self.show("calibration_progress", data)

    def _start_fit(self, log: Any, t_s: float) -> None:
        schedule = self.pass_schedule
        hands, self.playback.hands = self.playback.hands, SampleLog(2)  # the fit owns these now
        robot, self.robot = self.robot, SampleLog(4)
        self.playback.recording = False
        self.playback.hold_xy_m = schedule.end_xy_m
        self.playback.schedule = None
        self.phase, self._viewing, self._outcome = "fitting", None, None
        self._progress_screen(None)
        if log is not None:
            log.event(t_s, "calibration_fitting", {"attempt": self.attempt})
        assert self.folder is not None, "log_path() names the folder before the run"
        folder = self.folder / f"attempt-{self.attempt}"
        self._fit_thread = threading.Thread(
            target=self._fit,
            args=(schedule, hands, robot, folder),
            name="calibration-fit",
            daemon=True,
        )
        self._fit_thread.start()

    def _fit(
        self, schedule: TracingSchedule, hands: SampleLog, robot: SampleLog, folder: Path
    ) -> None:
        """Worker thread: recordings -> mappings in a worker process (:func:`run_isolated`); the
        result (or the error) for the next tick."""
        s = self.settings
        try:
            views = [
                (self._metadata(v), viewing_samples(v, hands, robot)) for v in schedule.viewings
            ]
            self._outcome = run_isolated(
                fit_viewings, views, folder, trim=s.trim, max_lag_s=s.max_lag_s,
                min_data_s=s.min_data_s, arm_length_m=s.arm_length_m,
            )  # fmt: skip
        except (TeleoplabError, ValueError, RuntimeError) as exc:
            self._outcome = exc

    def _metadata(self, v: Viewing) -> RecordingMetadata:
        s = self.settings
        return RecordingMetadata(
            subject=s.subject,
            protocol="calibration-ch3",
            motion=v.motion.name,
            trial=v.index,
            human_arm_length_m=s.arm_length_m,
            source="console pointer",
            extra={"attempt": self.attempt, "repeat": v.repeat, "n_loops": v.motion.n_loops,
                   "loop_period_s": v.motion.loop_period_s},
        )  # fmt: skip

    def _show_result(self, log: Any, t_s: float, *, redo: bool = True) -> None:
        """The fit (or why it failed); after an e-stop only keeping is possible."""
        outcome, self.phase = self._outcome, "result"
        data: dict[str, Any]
        if isinstance(outcome, Exception):
            self._result = None
            message = f"{type(outcome).__name__}: {outcome}"
            if log is not None:
                log.event(t_s, "calibration_failed", {"attempt": self.attempt, "error": message})
            data = {
                "figure_url": None,
                "report_url": None,
                "report": None,
                "choices": ["redo"],
                "error": message,
            }
        else:
            assert outcome is not None
            self._result = outcome
            summary = outcome.summary
            if log is not None:
                log.event(t_s, "calibration_fit", {
                    "attempt": self.attempt, **{k: v for k, v in summary.items() if k != "lines"},
                    "recordings": [p.name for p in outcome.recordings],
                })  # fmt: skip
            data = {
                "figure_url": self.context.url_of(outcome.figure),
                "report_url": self.context.url_of(outcome.report_json),
                "report": summary,
                "choices": ["keep", "redo"] if redo else ["keep"],
                "error": None,
            }
        self._show_choices(data)

    def _show_choices(self, data: dict[str, Any]) -> None:
        screen_id = self.show("calibration_result", data)
        self._choices[screen_id] = list(data["choices"])
        self.answers.expect(screen_id, "calibration_result")

    def _abort_pass(self, log: Any, t_s: float, why: str, here: tuple[float, float]) -> None:
        """The robot stopped following (e-stop, lost pointer, clutch): the pass is spoilt."""
        waiting = self.phase == "waiting"
        self.playback.schedule, self.playback.hold_xy_m = None, here
        self.playback.recording = False
        self.playback.hands.clear()
        self.robot.clear()
        self.phase, self._viewing, self._result = "result", None, None
        v = self.pass_schedule.viewing_at(t_s)
        where = f"viewing {v.index + 1} ({v.motion.name})" if v is not None else "the pass"
        if waiting:
            where = "the wait for the pass"
        estop = why == "ESTOP"
        message = f"the robot stopped during {where}: safety state {why}" + (
            " (the run is paused: press Resume the run on the console, then Redo)" if estop else ""
        )
        if log is not None:
            log.event(t_s, "calibration_aborted", {"attempt": self.attempt, "state": why})
        self._show_choices({"figure_url": None, "report_url": None, "report": None,
                            "choices": ["redo"], "error": message})  # fmt: skip

    def _answer(self, runtime: Any, log: Any, t_s: float, data: dict[str, Any]) -> None:
        choice = data.get("choice")
        if choice == "keep" and self._result is not None:
            files = self._keep(self._result)
            if log is not None:
                log.event(t_s, "calibration_kept", {"attempt": self.attempt, **files})
            self.phase, self._done = "done", True
            runtime.stop()
            return
        if log is not None:
            log.event(t_s, "calibration_redo", {"attempt": self.attempt})
        self.phase = "waiting"  # the new pass starts once the robot follows again

    def _keep(self, outcome: CalibrationOutcome) -> dict[str, str]:
        d = self.context.out_dir
        individual = save_mapping(d / INDIVIDUAL_FILE, outcome.individual)
        cartesian = save_mapping(d / CARTESIAN_FILE, outcome.cartesian)
        doc = {
            "subject": self.settings.subject,
            "arm_length_m": outcome.arm_length_m,
            "attempt": self.attempt,
            "individual_vs": individual.name,
            "cartesian": cartesian.name,
            "report": outcome.report_json.relative_to(d).as_posix(),
            "figure": outcome.figure.relative_to(d).as_posix(),
            "verdict": outcome.summary["verdict"],
        }
        (d / KEPT_FILE).write_text(json.dumps(doc, indent=2))
        self.context.add_mapping("individual_vs", outcome.individual)
        self.context.add_mapping("cartesian", outcome.cartesian)
        return {"individual_vs": individual.name, "cartesian": cartesian.name}


__all__ = [
    "OPTIONS",
    "CalibrationActivity",
    "CalibrationSettings",
]
