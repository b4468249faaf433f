"""``targeting``: the targeting task of 3.3.2 with a real person, then the surveys and results.

The mappings (Cartesian scaling, the population fit of Table 3.1 and, once a calibration was
kept, the person's individual fit) come in the counterbalanced order of
:mod:`teleoplab.studies.targeting.mapping_order`, presented only as "mapping 1, 2, 3" (3.3.2: "The
motion mappings were referred to only by the order in which they were presented"). Under
each, :class:`~teleoplab.studies.targeting.trial.TargetingProtocol` runs the sets of
targets on the runtime with the person's own hand (no simulated operator): it shows each
target for 0.25 s, brings the next once the robot hand has been still 0.1 s, and rests between
sets, the person resting "for as long as he or she desired" (the ``rest`` screen's Continue).
After each mapping the NASA-TLX (3.3.3) and the mimicking washout (3.3.4, :mod:`.washout`: the
robot traces the top-right motion of Fig. 3.3 while the person mimics it, recorded as the
calibration is; option ``washout``), after the last the preference question (3.3.5), then the
results page (:mod:`..results`, with the washout distances of 3.4.3 when there are washout
recordings).

Between mappings, and from the washout's programmed motion to the next mapping, the runtime's
mapping is switched with a blend (:mod:`.mapping_switch`). The
log has the targeting session layout of docs/DEVELOPING.md (the runtime's ``hand``,
``robot_command``, ``robot_hand`` streams, ``robot_desired``, the protocol's events,
``survey_tlx``, ``survey_preference``), so
:func:`teleoplab.studies.targeting.metrics.score_session` scores it.

Without a calibration, Cartesian scaling (2.4.1: robot over human arm length) takes the offset
that makes the mean of the scaled pointer region land where the population mapping puts it
(assumed: 2.4.1 takes it from calibration data, which then do not exist).
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.calibration.kept import load_calibration
from teleoplab.console.activities._flow import (
    Answers,
    Options,
    run_isolated,
    start_when_the_person_arrives,
)
from teleoplab.console.activities.base import Activity, ActivityContext
from teleoplab.console.activities.calibration import DEFAULT_ARM_LENGTH_M, _follows
from teleoplab.console.activities.calibration_motion import SampledMotion
from teleoplab.console.activities.mapping_switch import SwitchingMapping
from teleoplab.console.activities.surveys import check_choice, check_tlx, tlx_scales
from teleoplab.console.activities.washout import OPTIONS as WASHOUT_OPTIONS
from teleoplab.console.activities.washout import PROTOCOL as WASHOUT_PROTOCOL
from teleoplab.console.activities.washout import WashoutBlock, WashoutSettings, save_washout
from teleoplab.errors import ConfigError, TeleoplabError
from teleoplab.io.sessionlog_format import StreamSpec
from teleoplab.studies.targeting.mapping_order import (
    CARTESIAN,
    INDIVIDUAL,
    MAPPINGS,
    POPULATION,
    order_for_subject,
)
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import ROBOT_DESIRED, TargetingConfig, TargetingProtocol

NAME = "targeting"
OPTIONS = (
    "n_sets",
    "targets_per_set",
    "rest_s",
    "trial_timeout_s",
    "mappings",
    "order",
    "subject_index",
    "subject",
    "arm_length_m",
    "seed",
    "blend_s",
    "tlx",
    "preference",
    *WASHOUT_OPTIONS,
)
DESIRED: StreamSpec = ROBOT_DESIRED
SETTLE_SAMPLES = 12  # 0.1 s of a 120 Hz tracker
DEFAULT_PAD_REGION_M = (-0.30, 0.40, 0.10, 0.70)  # the console's pointer pad (console.pointer)
ROBOT_PHASES = ("switching", "targeting", "rest", "washout")  # what a stop interrupts


def label_of(position: int) -> str:
    """How the person knows a mapping: by its place in their order (3.3.2)."""
    return f"mapping {position + 1}"


@dataclasses.dataclass(frozen=True)
class TargetingPlan:
    """Who, which mappings in which order, and the task's settings."""

    subject: str
    arm_length_m: float
    order: tuple[str, ...]
    subject_index: int | None
    mappings: dict[str, Any]
    config: TargetingConfig
    seed: int
    blend_s: float
    ask_tlx: bool
    ask_preference: bool
    washout: WashoutSettings


def plan_targeting(options: dict[str, Any], context: ActivityContext) -> TargetingPlan:
    """Resolve the options against the session: the kept calibration, the offered mappings."""
    o = Options(NAME, options, (*Activity.OPTIONS, *OPTIONS))
    kept = load_calibration(context.out_dir)
    arm = o.number(
        "arm_length_m", kept.arm_length_m if kept else DEFAULT_ARM_LENGTH_M, low=0.3, high=1.2
    )
    available = _mappings(context, kept, arm)
    chosen = o.names("mappings", tuple(m for m in MAPPINGS if m in available), MAPPINGS)
    absent = [m for m in chosen if m not in available]
    if absent:
        raise ConfigError(
            f"{NAME}: no {', '.join(absent)} mapping yet: run and keep a calibration first"
        )
    index: int | None = None
    if "order" in o.given:
        order = o.names("order", chosen, chosen)
        if sorted(order) != sorted(chosen):
            raise ConfigError(f"{NAME}: order must name each of {list(chosen)} once")
    else:
        index = o.integer("subject_index", 0, low=0, high=1000)
        order = tuple(m for m in order_for_subject(index) if m in chosen)
    config = TargetingConfig(
        n_sets=o.integer("n_sets", 3, low=1, high=10),
        targets_per_set=o.integer("targets_per_set", 40, low=1, high=200),
        rest_s=o.number("rest_s", 30.0, low=0.0, high=600.0),
        trial_timeout_s=o.number("trial_timeout_s", 6.0, low=1.0, high=60.0),
    )
    return TargetingPlan(
        subject=o.text("subject", kept.subject if kept else "console"),
        arm_length_m=arm,
        order=order,
        subject_index=index,
        mappings={m: available[m] for m in order},
        config=config,
        seed=o.integer("seed", 0, low=0, high=2**31 - 1),
        blend_s=o.number("blend_s", 1.0, low=0.1, high=5.0),
        ask_tlx=o.flag("tlx", True),
        ask_preference=o.flag("preference", True) and len(order) > 1,
        washout=WashoutSettings.from_options(o),
    )


def _mappings(context: ActivityContext, kept: Any, arm_length_m: float) -> dict[str, Any]:
    from teleoplab.mapping import population_mapping

    population = context.mappings.get("population") or population_mapping()
    out = {POPULATION: population}
    individual = context.mappings.get(INDIVIDUAL) or (kept.individual_vs if kept else None)
    cartesian = context.mappings.get(CARTESIAN) or (kept.cartesian if kept else None)
    if individual is not None:
        out[INDIVIDUAL] = individual
    out[CARTESIAN] = cartesian or _default_cartesian(context, population, arm_length_m)
    return out


def _default_cartesian(context: ActivityContext, population: Any, arm_length_m: float) -> Any:
    """Cartesian scaling without calibration data (see the module docstring)."""
    from teleoplab.mapping import CartesianScaling

    region = context.scene.get("pad", {}).get("region_m", DEFAULT_PAD_REGION_M)
    x0, x1, y0, y1 = (float(v) for v in region)
    gx, gy = np.meshgrid(np.linspace(x0, x1, 15), np.linspace(y0, y1, 15))
    human = np.column_stack((gx.ravel(), gy.ravel()))
    return CartesianScaling(arm_length_m, PR2_RIGHT_ARM.reach_m).fit(
        human, population.transform(human)
    )


def _washout_metadata(w: WashoutSettings) -> dict[str, Any] | None:
    if not w.enabled:
        return None
    m = w.motion
    return {"protocol": WASHOUT_PROTOCOL, "motion": m.name, "viewings": w.viewings,
            "n_loops": m.n_loops, "loop_period_s": m.loop_period_s}  # fmt: skip


def _settled(runtime: Any, t_s: float, robot_still: bool, tol_m: float = 0.01) -> bool:
    """The person has the robot: the supervisor runs on their samples and the robot hand is
    where they put it (a target is drawn around where the robot hand is, 3.3.2), or is still
    short of it (``robot_still``: the PR2's safety limits hold an arm at its soft joint limits,
    ``teleoplab.sim.pr2_safety``, so a command past them is never reached)."""
    sup = runtime.safety
    if sup.state.name != "RUNNING":
        return False
    robot = runtime.devices.robot.read(t_s)
    cmd = sup.cmd
    target = sup.clamp(*sup.target) if sup.clamp is not None else sup.target  # as it follows
    return (
        robot_still or math.hypot(robot.x_m - cmd[0], robot.y_m - cmd[1]) < tol_m
    ) and math.hypot(target[0] - cmd[0], target[1] - cmd[1]) < tol_m


class TargetingActivity(Activity):
    """See the module docstring; options: :data:`OPTIONS` and the base's."""

    name = NAME
    OPTIONS = (*Activity.OPTIONS, *OPTIONS)

    def __init__(self, options: dict[str, Any], context: ActivityContext) -> None:
        super().__init__(options, context)
        self.plan = plan_targeting(options, context)
        self.targets = TargetGenerator(PR2_RIGHT_ARM, np.random.default_rng(self.plan.seed))
        self.answers = Answers()
        self.phase = "starting"
        self.position = 0
        self.protocol: TargetingProtocol | None = None
        self.switch: SwitchingMapping | None = None
        self.folder: Path | None = None
        self.log_file: Path | None = None
        self._switch_until = 0.0
        self._rest_from: float | None = None
        self._results: Any = None
        self._results_thread: threading.Thread | None = None
        self._done = False
        self._paused_phase: str | None = None
        self._trials_done = 0
        self._samples = 0  # hand samples mapped since the last switch
        self._robot_seen: tuple[float, float, float] | None = None  # (t_s, x_m, y_m)
        washout = self.plan.washout
        # sampled once here (server thread), so a washout starts within a tick
        self.washout_motion = SampledMotion(washout.motion) if washout.enabled else None
        self.washout: WashoutBlock | None = None
        self.washout_files: list[Path] = []
        self.washout_failures: list[str] = []  # segments that could not be saved, and why
        self._washout_saves: list[threading.Thread] = []
        self._washout_events: deque[tuple[str, dict[str, Any]]] = deque()  # workers -> log

    # -- the Activity contract ------------------------------------------------------------------
    def session_config(self) -> Any:
        base = super().session_config()
        p = self.plan
        return dataclasses.replace(
            base,
            metadata={
                **base.metadata,
                "subject": p.subject,
                "study_protocol": "targeting-ch3",
                "task_on": "console",
                "mapping_order": list(p.order),
                # 3.3.2's balanced design: index i gets order i mod 6 of the six (None: given)
                "subject_index": p.subject_index,
                "human_arm_length_m": p.arm_length_m,
                "robot_arm_length_m": PR2_RIGHT_ARM.reach_m,
                "targeting_config": dataclasses.asdict(p.config),
                "washout": _washout_metadata(p.washout),
            },
        )

    def mapping(self) -> Any:
        return self.plan.mappings[self.plan.order[0]]

    def log_path(self, out_dir: Path) -> Path:
        path = self.log_file = super().log_path(out_dir)
        self.folder = path.with_suffix("")
        return path

    def handle(self, msg: dict[str, Any]) -> None:
        if msg.get("type") == "answer":
            kind = self.answers.open.get(str(msg.get("screen")))
            data = msg.get("data") or {}
            if kind == "tlx":
                check_tlx(data)
            elif kind == "preference":
                check_choice(data, self._labels())
            self.answers.answer(msg)
        super().handle(msg)

    def state(self) -> dict[str, Any]:
        protocol = self.protocol
        target = protocol.target_xy_m if protocol is not None else None
        return {
            "phase": self.phase,
            "target_m": [round(target[0], 5), round(target[1], 5)] if target else None,
            "mapping_label": label_of(self.position),
            "mapping_position": self.position + 1,
            "mappings": len(self.plan.order),
            "set": protocol.set_number if protocol is not None else None,
            "trial": protocol.in_set + 1 if protocol is not None else None,
            "targets_per_set": self.plan.config.targets_per_set,
            "progress": round(self.washout.progress, 4) if self.washout is not None else None,
        }

    def done(self) -> bool:
        return self._done

    def on_tick(self, runtime: Any, t_s: float) -> None:
        if self._done:
            return
        log = runtime.recorder.log
        if self.switch is None:
            self._bind(runtime, log, t_s)
        assert self.switch is not None
        if self.position == 0 and self.protocol is None and self.phase == "switching":
            start_when_the_person_arrives(runtime, log, t_s, len(self.switch.desired) > 0)
        self._write_desired(log)
        while self._washout_events:
            log.event(t_s, *self._washout_events.popleft())
        for _, kind, data in self.answers.take():
            self._answer(runtime, log, t_s, kind, data)
        if self.phase == "switching" and t_s >= self._switch_until and self._ready(runtime, t_s):
            self._start_block()
        elif self.phase == "resuming" and self._ready(runtime, t_s):
            self._resumed(runtime, log, t_s)
        if self.phase in ("targeting", "rest"):
            self._run_block(runtime, log, t_s)
        elif self.phase == "washout":
            self._run_washout(runtime, log, t_s)
        elif self.phase == "results" and self._results is not None:
            self._show_results(log, t_s)
            runtime.stop()

    # -- the pieces -----------------------------------------------------------------------------
    def _bind(self, runtime: Any, log: Any, t_s: float) -> None:
        """First tick: the switching mapping takes over the runtime's (same first mapping)."""
        first = self.plan.order[0]
        self.switch = SwitchingMapping(
            self.plan.mappings[first], runtime.clock.now_s, self.plan.blend_s
        )
        runtime.mapping = self.switch
        log.add_stream(DESIRED)
        self._log_switch(log, t_s, first)
        self.phase, self._switch_until = "switching", t_s  # the first target once settled

    def _log_switch(self, log: Any, t_s: float, name: str) -> None:
        from teleoplab.mapping.serialization import mapping_to_dict

        mapping = self.plan.mappings[name]
        log.event(t_s, "mapping_switch", {"mapping": name, "label": label_of(self.position),
                                          "position": self.position + 1,
                                          "saved": mapping_to_dict(mapping)})  # fmt: skip

    def _write_desired(self, log: Any) -> None:
        assert self.switch is not None
        if len(self.switch.desired):
            t, xy = self.switch.desired.drain()
            for t_s, (x, y) in zip(t.tolist(), xy.tolist(), strict=True):  # 1-2 a tick
                log.write(DESIRED.name, t_s, (x, y))
            self._samples += len(t)

    def _ready(self, runtime: Any, t_s: float) -> bool:
        """A block starts once a tenth of a second of the person's samples came through since
        the switch and the robot hand has settled where they put it."""
        return self._samples >= SETTLE_SAMPLES and _settled(
            runtime, t_s, self._robot_still(runtime, t_s)
        )

    def _robot_still(self, runtime: Any, t_s: float) -> bool:
        """The robot hand moved slower than the protocol's still speed since the last call."""
        robot = runtime.devices.robot.read(t_s)
        last, self._robot_seen = self._robot_seen, (t_s, robot.x_m, robot.y_m)
        if last is None or t_s <= last[0]:
            return False
        moved_m = math.hypot(robot.x_m - last[1], robot.y_m - last[2])
        return moved_m <= self.plan.config.still_speed_m_s * (t_s - last[0])

    def _start_block(self) -> None:
        name = self.plan.order[self.position]
        self.protocol = TargetingProtocol(None, self.targets, self.plan.config, name,
                                          index_offset=self._trials_done)  # fmt: skip
        self.phase = "targeting"

    def _run_block(self, runtime: Any, log: Any, t_s: float) -> None:
        protocol = self.protocol
        assert protocol is not None
        protocol(runtime, t_s)
        if protocol.rest_until is not None and self._rest_from is None:
            self._start_rest(protocol, t_s)
        elif protocol.rest_until is None and self._rest_from is not None:
            log.event(t_s, "rest_end", {"rested_s": t_s - self._rest_from})
            self._rest_from, self.phase = None, "targeting"
        if protocol.done:
            self._trials_done = protocol.index
            self._end_block(runtime, log, t_s)

    def _start_rest(self, protocol: TargetingProtocol, t_s: float) -> None:
        """The rest lasts until the person continues (the screen enables it after rest_s)."""
        self._rest_from, self.phase = t_s, "rest"
        protocol.rest_until = float("inf")
        cfg = self.plan.config
        data = {"until_s": t_s + cfg.rest_s, "seconds": cfg.rest_s, "set": protocol.set_number,
                "n_sets": cfg.n_sets}  # fmt: skip
        self.answers.expect(self.show("rest", data), "rest")

    def _end_block(self, runtime: Any, log: Any, t_s: float) -> None:
        self.protocol = None
        if self.plan.ask_tlx:
            self.phase = "tlx"
            data = {"mapping_label": label_of(self.position), "scales": tlx_scales()}
            self.answers.expect(self.show("tlx", data), "tlx")
        else:
            self._after_surveys(runtime, log, t_s)

    def _after_surveys(self, runtime: Any, log: Any, t_s: float) -> None:
        """3.3.4: "After filling out the TLX survey for a motion mapping, the subject did a
        mimicking task similar to the calibration"; then the next mapping."""
        if self.washout_motion is None:
            self._next_mapping(log, t_s)
            return
        assert self.switch is not None
        block = WashoutBlock(
            self.plan.washout, self.washout_motion, tested=self.plan.order[self.position],
            label=label_of(self.position), subject=self.plan.subject,
            arm_length_m=self.plan.arm_length_m, show=self.show,
        )  # fmt: skip
        block.bind(runtime)
        cmd = runtime.safety.cmd  # the programmed motion starts where the robot is commanded
        here = (float(cmd[0]), float(cmd[1]))
        block.playback.hold_xy_m = here
        self.switch.cut_to(block.playback)
        block.start(log, t_s + runtime.period_s, here)
        self.washout, self.phase = block, "washout"

    def _run_washout(self, runtime: Any, log: Any, t_s: float) -> None:
        block = self.washout
        assert block is not None
        if not block.step(runtime, log, t_s, _follows(runtime)):
            return
        self.washout = None
        self._save_washout(block)
        self.show("none", {})  # the washout's banner goes
        self._next_mapping(log, t_s)

    def _save_washout(self, block: WashoutBlock) -> None:
        """Write the segments as mimicry recordings beside the targeting log (a worker: the
        files are written while the next mapping runs; the results wait for them)."""
        assert self.log_file is not None
        stem = f"washout-{self.context.run_index}-{self.position + 1}"
        paths = [self.log_file.with_name(f"{stem}-{k + 1}.mcap")
                 for k in range(block.settings.viewings)]  # fmt: skip
        thread = threading.Thread(target=self._write_washout, args=(block, paths),
                                  name="washout-save", daemon=True)  # fmt: skip
        self._washout_saves.append(thread)
        thread.start()

    def _write_washout(self, block: WashoutBlock, paths: list[Path]) -> None:
        try:  # in a worker process: 1 kHz robot samples make a large file (see run_isolated)
            files = run_isolated(save_washout, block.views(), paths)
        except (TeleoplabError, ValueError, RuntimeError, OSError) as exc:
            error = f"{type(exc).__name__}: {exc}"
            self.washout_failures.append(f"after {block.label}: not saved: {error}")
            self._washout_events.append(("washout_failed", {"mapping": block.tested,
                                                            "error": error}))  # fmt: skip
            return
        self.washout_files += files
        saved = {"mapping": block.tested, "files": [p.name for p in files]}
        self._washout_events.append(("washout_saved", saved))

    def _answer(self, runtime: Any, log: Any, t_s: float, kind: str, data: dict[str, Any]) -> None:
        if kind == "rest" and self.protocol is not None:
            self.protocol.end_rest()
        elif kind == "tlx":
            name = self.plan.order[self.position]
            row = {"subject": self.plan.subject, "mapping": name, "set": self.position + 1,
                   "label": label_of(self.position), **check_tlx(data)}  # fmt: skip
            log.event(t_s, "survey_tlx", row)
            self._after_surveys(runtime, log, t_s)
        elif kind == "preference":
            label = check_choice(data, self._labels())
            preferred = self.plan.order[self._labels().index(label)]
            log.event(t_s, "survey_preference", {"preferred": preferred, "label": label})
            self._start_results(log, t_s)

    def _next_mapping(self, log: Any, t_s: float) -> None:
        if self.position + 1 < len(self.plan.order):
            assert self.switch is not None
            self.position += 1
            name = self.plan.order[self.position]
            self._switch_until = self.switch.switch_to(self.plan.mappings[name], t_s)
            self._samples = 0
            self._log_switch(log, t_s, name)
            self.phase = "switching"
        elif self.plan.ask_preference:
            self.phase = "preference"
            self.answers.expect(self.show("preference", {"labels": self._labels()}), "preference")
        else:
            self._start_results(log, t_s)

    def _labels(self) -> list[str]:
        return [label_of(i) for i in range(len(self.plan.order))]

    def _start_results(self, log: Any, t_s: float) -> None:
        """Score the log so far in a worker (the runtime keeps ticking); the worker reads the
        log once the writer has put this tick's ``results_start`` event on disk."""
        self.phase = "results"
        log.event(t_s, "results_start", {})
        assert self.log_file is not None and self.folder is not None
        self._results_thread = threading.Thread(
            target=self._write_results, args=(self.log_file, self.folder / "results"),
            name="targeting-results", daemon=True,
        )  # fmt: skip
        self._results_thread.start()

    def _write_results(self, log_file: Path, out: Path) -> None:
        from teleoplab.console.results import write_person_results

        for thread in self._washout_saves:  # the washout recordings are on disk first
            thread.join()
        try:  # in a worker process: the statistics and figures would stall the loop here
            self._results = run_isolated(
                write_person_results, log_file, out, mappings=self.plan.mappings,
                arm_length_m=self.plan.arm_length_m, after_event="results_start",
                washout=list(self.washout_files), washout_notes=list(self.washout_failures),
            )  # fmt: skip
        except (TeleoplabError, ValueError, RuntimeError, KeyError) as exc:
            self._results = exc

    def pause(self, log: Any, t_s: float, cause: str) -> None:
        """An e-stop or the lost page holds the robot: the trial under way ends as
        ``trial_interrupted`` (kept in the log, not repeated, nothing renumbered) and the
        block waits; surveys on screen stay answerable. A washout under way starts again."""
        if self.phase not in ROBOT_PHASES:
            return
        protocol = self.protocol
        if self.phase == "targeting" and protocol is not None and protocol.trial is not None:
            log.event(t_s, "trial_interrupted", {"index": protocol.index, "cause": cause})
            protocol._end_trial(log, t_s, None)
        if self.phase == "washout":
            log.event(t_s, "washout_interrupted", {"mapping": self.plan.order[self.position]})
            self.washout = None
        self._paused_phase, self.phase = self.phase, "paused"

    def resume(self, runtime: Any, t_s: float) -> None:
        """Go on from where the run paused once the hand has the robot again (as after a
        mapping switch: :meth:`_ready`)."""
        if self.phase == "paused":
            self.phase, self._samples = "resuming", 0

    def _resumed(self, runtime: Any, log: Any, t_s: float) -> None:
        previous, self._paused_phase = self._paused_phase, None
        log.event(t_s, "targeting_resumed", {"phase": previous, "mapping": self.position + 1})
        if previous == "washout":
            self._after_surveys(runtime, log, t_s)
        elif previous == "switching" or self.protocol is None:
            self.phase = "switching"
        else:
            self.phase = "rest" if self._rest_from is not None else "targeting"

    def _show_results(self, log: Any, t_s: float) -> None:
        res, self.phase, self._done = self._results, "done", True
        if isinstance(res, Exception):
            message = f"the results could not be made: {type(res).__name__}: {res}"
            log.event(t_s, "results_failed", {"error": message})
            self.show("message", {"text": message})
            return
        figures = [
            {"url": self.context.url_of(f.path), "sentence": f.sentence} for f in res.figures
        ]
        log.event(t_s, "results", {"index": res.index.name, "figures": len(figures)})
        self.show("results", {"url": self.context.url_of(res.index), "figures": figures})


__all__ = ["OPTIONS", "TargetingActivity", "TargetingPlan", "label_of", "plan_targeting"]
