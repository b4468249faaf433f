"""The teleoperation targeting task under one motion mapping (§3.3.2), on the one chain.

"The green target was displayed on the screen for 0.25 seconds [...] the subject moved the
center of the robot's hand to the location the target had occupied as quickly and accurately as
possible [...] After the robot's hand remained still for more than 0.1 seconds [...] the next
target appeared [...] This process was repeated until the subject had reached to 40 targets. The
subject then rested [...] The subject completed three sets of 40 targets for each motion
mapping."

The task is two stages of the runtime's chain (:class:`teleoplab.runtime.loop.Runtime`:
mapping, safety supervisor, elbow-out IK at 1 kHz, the robot): :class:`TargetingProtocol`, the
experimenter, called every tick (it shows targets, lets a simulated person see the robot one
visual delay late, brings the next target once the robot hand has been still 0.1 s, rests
between sets), and, for a simulated person, :class:`OperatorTracker`, their hand sampled at
120 Hz. The same objects run a live session on the wall clock (the console, a person over LSL)
and a simulated block on the virtual clock (:func:`run_block`), where both stages say when they
act next so the clock can step the ticks between in one call (:mod:`teleoplab.runtime.blocks`);
``tests/studies/targeting/test_one_chain.py`` checks that both clocks give the same samples.

The log is the runtime's (``hand``, ``robot_command``, ``robot_hand``, ...; docs/session-log.md)
with the protocol's events: ``mapping_start``, ``set_start``, ``target_shown`` (index, set,
mapping, x_m, y_m in the robot frame), ``target_hidden``, ``trial_timeout``, ``trial_end``,
``set_end``, ``rest``, ``mapping_end`` (with the chain's counts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypedDict

import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import ConfigError, SimulationError
from teleoplab.io.sessionlog_format import StreamSpec
from teleoplab.operator.reaching import ReachingOperator, TrialExperience
from teleoplab.runtime.arm_control import ArmController
from teleoplab.runtime.devices import HandSample, HandTracker
from teleoplab.runtime.loop import Devices, Runtime
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.safety import SafetyLimits, SafetySupervisor
from teleoplab.studies.targeting.targets import TargetGenerator

if TYPE_CHECKING:
    from teleoplab.runtime.backends.sim import SimRobotArm
    from teleoplab.runtime.log_process import SessionLog
    from teleoplab.runtime.seams import PlanarMapping

FloatArray = NDArray[np.float64]

RATE_HZ = 120.0

ROBOT_DESIRED = StreamSpec(
    "robot_desired",
    ("x_m", "y_m"),
    "m",
    frame="robot_shoulder",
    rate_hz=RATE_HZ,
    description="mapping output before the workspace clamp",
)
"""A stream a protocol that switches mappings writes (the console's); on the chain the ``hand``
stream's ``mapped_x_m``, ``mapped_y_m`` hold the mapping's output of every sample."""


@dataclass(frozen=True)
class TargetingConfig:
    """Settings of the task; defaults are §3.3.2's unless marked.

    still_speed_m_s: below this robot-hand speed the hand counts as still (not stated in the
    dissertation; assumed: above the hold noise, far below reaching speeds). moved_m: the
    stillness clock starts once the robot hand has left a circle this big around its start
    (assumed; otherwise the still hand before the reach would end the trial). trial_timeout_s:
    a trial that never comes to rest ends anyway, with a ``trial_timeout`` event (assumed).
    rest_s: rest between sets ("for as long as he or she desired"; assumed 30 s).
    """

    n_sets: int = 3
    targets_per_set: int = 40
    shown_s: float = 0.25
    still_s: float = 0.1
    still_speed_m_s: float = 0.01
    moved_m: float = 0.01
    trial_timeout_s: float = 6.0
    rest_s: float = 30.0
    rate_hz: float = RATE_HZ

    def __post_init__(self) -> None:
        if self.n_sets < 1 or self.targets_per_set < 1:
            raise ConfigError("a targeting block needs at least one set of one target")
        for name in ("shown_s", "still_s", "still_speed_m_s", "trial_timeout_s", "rate_hz"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"{name} must be > 0, got {getattr(self, name)}")


@dataclass
class BlockSummary:
    """What happened under one mapping: per-trial experience, the chain's counts, and the
    block's span on the session clock (``start_s`` to ``end_s``, its last tick)."""

    mapping: str
    trials: list[TrialExperience] = field(default_factory=list)
    timeouts: int = 0
    duration_s: float = 0.0
    hand_path_m: float = 0.0
    counts: dict[str, int] = field(default_factory=dict)
    start_s: float = 0.0
    end_s: float = 0.0


class OperatorTracker(HandTracker):
    """A simulated person's real hand, sampled at ``rate_hz`` (Vicon's 120 Hz, 3.2.2).

    Within one visual delay the hand follows the plan the person already has (they cannot
    react faster): the samples of a visual delay are computed in one call, and the protocol
    lets the person look and correct once the last of them was read (:attr:`plan_ended`), so
    the next plan holds the correction. Keeps the samples it gave (``t_s``, ``xy_m``) for the
    block's summary.
    """

    def __init__(self, operator: ReachingOperator, rate_hz: float = RATE_HZ) -> None:
        super().__init__()
        self.op = operator
        self.rate_hz = float(rate_hz)
        self.plan_samples = max(1, round(operator.reach.visual_delay_s * self.rate_hz))
        self.plan_ended = False  # the sample just read was the last of the person's plan
        self._next = 0
        self._plan_start = 0
        self._plan: list[list[float]] = []
        self.t_s: list[float] = []
        self.xy_m: list[tuple[float, float]] = []

    def horizon_s(self, now_s: float) -> float:
        """When the next sample is due (:class:`teleoplab.runtime.blocks.HasHorizon`)."""
        return self._next / self.rate_hz

    def read(self, now_s: float) -> HandSample | None:
        newest = math.floor(now_s * self.rate_hz + 1e-9)
        if newest < self._next:
            return None
        self._next = newest + 1
        i = newest - self._plan_start
        if not 0 <= i < len(self._plan):  # the plan is used up: the next visual delay's
            self._plan_start, i = newest, 0
            times = (newest + np.arange(self.plan_samples)) / self.rate_hz
            self._plan = self.op.hand_at(times).tolist()
        x, y = self._plan[i]
        self.plan_ended = i == len(self._plan) - 1
        t = newest / self.rate_hz
        self.t_s.append(t)
        self.xy_m.append((x, y))
        return HandSample(t, x, y, True)


class _Trial(TypedDict):
    """The trial under way: when its target was shown, the stillness rule, the robot hand
    seen at each 120 Hz sample, whether the target is hidden yet."""

    t_on: float
    watch: StillnessWatch
    robot_t_s: list[float]
    robot_xy_m: list[FloatArray]
    hidden: bool


class TargetingProtocol:
    """Sets of targets under one mapping, driven from the runtime's ``on_tick``.

    ``person``: a simulated person's hand tracker (:class:`OperatorTracker`: the person,
    a :class:`~teleoplab.operator.reaching.ReachingOperator`, is told what happens and looks
    and corrects when their plan ends); ``None`` for a real person, whose hand reaches the
    runtime through its own tracker (the console, LSL) and who sees the target on a screen:
    the protocol then only keeps time, draws targets and applies the stillness rule, and
    ``trial_end`` carries ``corrections: None`` (nobody counts a real person's decisions).
    ``target_xy_m`` is the target while it is shown (0.25 s, 3.3.2), else ``None``;
    ``index_offset`` numbers trials on from earlier mappings of the same session;
    ``stop_when_done``: stop the runtime after the last set. A simulated person sees their
    hands at the start of each set (a rest), which resets their felt position's drift.
    ``experiences``, ``timeouts`` and ``trial_spans_s`` (first and last tick of each trial)
    are what the block's summary is made of.
    """

    def __init__(
        self,
        person: OperatorTracker | None,
        targets: TargetGenerator,
        config: TargetingConfig,
        mapping_name: str,
        *,
        index_offset: int = 0,
        stop_when_done: bool = False,
    ) -> None:
        self.person = person
        self.op = person.op if person is not None else None
        self.targets, self.cfg, self.mapping = targets, config, mapping_name
        self.set_number, self.in_set, self.index = 1, 0, index_offset
        self.trial: _Trial | None = None
        self.rest_until: float | None = None
        self.samples = 0
        self.done = False
        self.stop_when_done = stop_when_done
        self.target_xy_m: tuple[float, float] | None = None
        self.experiences: list[TrialExperience] = []
        self.timeouts = 0
        self.trial_spans_s: list[tuple[float, float]] = []

    def end_rest(self) -> None:
        """The person is ready before the rest is over ("for as long as he or she desired")."""
        self.rest_until = None

    def horizon_s(self, now_s: float) -> float:
        """When the protocol acts next (:class:`teleoplab.runtime.blocks.HasHorizon`): at the
        end of a rest, at the next tick when a trial is to start, else at the tracker's next
        sample time (the person and the stillness rule work on its 120 Hz clock)."""
        if self.done:
            return math.inf
        if self.rest_until is not None:
            return self.rest_until
        if self.trial is None:
            return now_s
        return self.samples / self.cfg.rate_hz

    def __call__(self, runtime: Runtime, t_s: float) -> None:
        if self.done:
            return
        log = runtime.recorder.log if runtime.recorder is not None else None
        if self.rest_until is not None:
            if t_s < self.rest_until:
                return
            self.rest_until = None
        if self.trial is not None and not self._sample_due(t_s):
            return
        state = runtime.devices.robot.read(t_s)
        robot = np.array([state.x_m, state.y_m])
        if self.trial is None:
            if self.in_set == 0:
                self._start_set(log, t_s)
            self._start_trial(log, t_s, robot)
            if not self._sample_due(t_s):
                return
        self._observe(log, t_s, robot)
        if self.done:
            if log is not None:
                log.event(t_s, "mapping_end", {"mapping": self.mapping, **runtime.counts.as_dict()})
            if self.stop_when_done:
                runtime.stop()

    # -- the pieces ---------------------------------------------------------------------------
    def _sample_due(self, t_s: float) -> bool:
        """The person and the stillness rule work on the tracker's 120 Hz clock."""
        k = math.floor(t_s * self.cfg.rate_hz + 1e-9)
        if k < self.samples:
            return False
        self.samples = k + 1
        return True

    def _start_set(self, log: SessionLog | None, t_s: float) -> None:
        if self.op is not None:
            self.op.see_hand(t_s)  # hands seen while resting: the felt position resets
        if log is None:
            return
        if self.set_number == 1:
            log.event(t_s, "mapping_start", {"mapping": self.mapping})
        log.event(t_s, "set_start", {"set": self.set_number, "mapping": self.mapping})

    def _start_trial(self, log: SessionLog | None, t_s: float, robot: FloatArray) -> None:
        target = self.targets.next(robot)
        if log is not None:
            log.event(
                t_s,
                "target_shown",
                target.shown_event(
                    index=self.index, set_number=self.set_number, mapping=self.mapping
                ),
            )
        if self.op is not None:
            self.op.start_trial(t_s, self.cfg.shown_s, target.xy_m, robot)
        self.target_xy_m = (float(target.xy_m[0]), float(target.xy_m[1]))
        self.trial = {
            "t_on": t_s,
            "watch": StillnessWatch(self.cfg, robot, t_s),
            "robot_t_s": [],
            "robot_xy_m": [],
            "hidden": False,
        }

    def _observe(self, log: SessionLog | None, t_s: float, robot: FloatArray) -> None:
        tr = self.trial
        assert tr is not None
        tr["robot_t_s"].append(t_s)
        tr["robot_xy_m"].append(robot)
        if self.op is not None:
            self.op.see_robot(np.array([t_s]), robot[None, :])
        if not tr["hidden"] and t_s >= tr["t_on"] + self.cfg.shown_s:
            tr["hidden"] = True
            self.target_xy_m = None
            if log is not None:
                log.event(t_s, "target_hidden", {"index": self.index})
        end = tr["watch"].update(t_s, float(robot[0]), float(robot[1]))
        if end is not None or t_s - tr["t_on"] > self.cfg.trial_timeout_s:
            self._end_trial(log, t_s, end)
        elif self.person is not None and self.person.plan_ended:
            self.person.op.decide(t_s)

    def _end_trial(self, log: SessionLog | None, t_s: float, still_since: float | None) -> None:
        tr = self.trial
        assert tr is not None
        corrections = None
        if self.op is not None:
            robot_t, robot_xy = np.array(tr["robot_t_s"]), np.array(tr["robot_xy_m"])
            experience = self.op.end_trial(robot_t, robot_xy)
            self.experiences.append(experience)
            corrections = experience.corrections
        self.timeouts += still_since is None
        self.trial_spans_s.append((tr["t_on"], t_s))
        self.target_xy_m = None
        if log is not None:
            if still_since is None:
                log.event(t_s, "trial_timeout", {"index": self.index})
            log.event(
                t_s,
                "trial_end",
                {
                    "index": self.index,
                    "still_since_s": still_since,
                    "corrections": corrections,
                },
            )
        self.trial, self.index, self.in_set = None, self.index + 1, self.in_set + 1
        if self.in_set == self.cfg.targets_per_set:
            self._end_set(log, t_s)

    def _end_set(self, log: SessionLog | None, t_s: float) -> None:
        if log is not None:
            log.event(t_s, "set_end", {"set": self.set_number, "mapping": self.mapping})
        if self.set_number == self.cfg.n_sets:
            self.done = True
            return
        if log is not None:
            log.event(t_s, "rest", {"duration_s": self.cfg.rest_s})
        self.set_number, self.in_set = self.set_number + 1, 0
        if self.op is not None:
            self.op.rest(self.cfg.rest_s)
        self.rest_until = t_s + self.cfg.rest_s


def run_block(
    recorder: RuntimeRecorder,
    operator: ReachingOperator,
    mapping: PlanarMapping,
    mapping_name: str,
    targets: TargetGenerator,
    config: TargetingConfig,
    *,
    robot: SimRobotArm,
    start_s: float = 0.0,
    index_offset: int = 0,
    limits: SafetyLimits | None = None,
) -> BlockSummary:
    """One simulated person's sets of targets under ``mapping`` on the chain, virtual clock.

    ``robot``: the session's simulated arm (a ``sim`` robot backend, connected or not), put at
    rest under the mapped hand at ``start_s`` (a whole number of 1 ms ticks on the session
    clock); ``recorder``: the session log's runtime streams, shared by the blocks of a session.
    The run ends with the last set (``stop_when_done``); it cannot outlast every trial timing
    out (:func:`_longest_s`).
    """
    arm = ArmController(robot.arm)
    hand0 = operator.hand_at(np.array([start_s]))[0]
    robot.reset(arm.clamp(*mapping.transform_point(float(hand0[0]), float(hand0[1]))), start_s)
    tracker = OperatorTracker(operator, config.rate_hz)
    protocol = TargetingProtocol(
        tracker, targets, config, mapping_name, index_offset=index_offset, stop_when_done=True
    )
    runtime = Runtime(
        Devices(tracker=tracker, robot=robot),
        mapping,
        arm,
        safety=SafetySupervisor(limits or SafetyLimits(), clamp=arm.clamp),
        recorder=recorder,
        on_tick=protocol,
    )
    with tracker, robot:
        runtime.run(_longest_s(config), start_s=start_s)
    if not protocol.done:
        raise SimulationError(f"the {mapping_name} block did not end within {_longest_s(config)} s")
    end_s = runtime.last_tick_s
    return BlockSummary(
        mapping_name,
        trials=protocol.experiences,
        timeouts=protocol.timeouts,
        duration_s=end_s - start_s,
        hand_path_m=_hand_path_m(tracker, protocol.trial_spans_s),
        counts=runtime.counts.as_dict(),
        start_s=start_s,
        end_s=end_s,
    )


def _longest_s(config: TargetingConfig) -> float:
    """Every trial timing out, and every rest, with a second to spare."""
    trials = config.n_sets * config.targets_per_set
    return trials * (config.trial_timeout_s + 0.01) + (config.n_sets - 1) * config.rest_s + 1.0


def _hand_path_m(tracker: OperatorTracker, spans_s: list[tuple[float, float]]) -> float:
    """The hand's path over the samples of the trials (rests left out) [m]."""
    t, xy = np.array(tracker.t_s), np.array(tracker.xy_m)
    total = 0.0
    for a, b in spans_s:
        inside = xy[(t >= a) & (t <= b)]
        steps = np.diff(inside, axis=0)
        total += float(np.hypot(steps[:, 0], steps[:, 1]).sum())
    return total


class StillnessWatch:
    """The rule that brings the next target: the robot hand still for ``still_s`` (§3.3.2),
    fed one robot sample per tracker sample (Python floats: a sample at a time, on the chain)."""

    def __init__(self, cfg: TargetingConfig, start_xy_m: FloatArray, t_on_s: float) -> None:
        self.cfg = cfg
        self.start = (float(start_xy_m[0]), float(start_xy_m[1]))
        self.earliest = t_on_s + cfg.shown_s
        self.moved = False
        self.still_since: float | None = None
        self.last = self.start
        self._limit_m = cfg.still_speed_m_s / cfg.rate_hz  # largest still step [m]

    def update(self, t_s: float, x_m: float, y_m: float) -> float | None:
        """Feed one robot sample; returns the time the stillness rule was met, else ``None``."""
        cfg = self.cfg
        px, py = self.last
        step = math.hypot(x_m - px, y_m - py)
        self.last = (x_m, y_m)
        if not self.moved:
            self.moved = math.hypot(x_m - self.start[0], y_m - self.start[1]) >= cfg.moved_m
        if not self.moved or t_s < self.earliest or step >= self._limit_m:
            self.still_since = None
            return None
        if self.still_since is None:
            self.still_since = t_s
        if t_s - self.still_since >= cfg.still_s - 1e-9:
            return t_s
        return None


__all__ = [
    "ROBOT_DESIRED",
    "BlockSummary",
    "OperatorTracker",
    "StillnessWatch",
    "TargetingConfig",
    "TargetingProtocol",
    "run_block",
]
