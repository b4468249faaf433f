"""The targeting task (3.3.2) run on the real-time runtime instead of the batched chain.

The same person model (:class:`teleoplab.operator.reaching.ReachingOperator`), target rule
(:class:`teleoplab.studies.targeting.targets.TargetGenerator`) and stillness rule as
:mod:`teleoplab.studies.targeting.trial`, but the hand now reaches the robot through the 1 kHz
loop of :mod:`teleoplab.runtime` — mapping, safety supervisor, elbow-out IK, the MuJoCo arm —
and the session log is the runtime's. What a simulated person does here is what a real
operator streaming over LSL does with ``tracker="lsl"``: both logs are scored by
:func:`teleoplab.studies.targeting.metrics.score_session`.

:class:`OperatorTracker` is the person as a 120 Hz hand tracker; :class:`TargetingProtocol`
is the experimenter, called every tick: it shows targets, lets the person see the robot one
visual delay late, and brings the next target once the robot hand has been still 0.1 s.

The log keeps the study's layout (:mod:`teleoplab.studies.targeting.trial`): the streams the
analysis reads (``hand``, ``robot_command``, ``robot_hand``: ``x_m, y_m`` in metres, human and
robot shoulder frames), the same events with the same data (``mapping_start``, ``set_start``,
``target_shown``, ``target_hidden``, ``trial_timeout``, ``trial_end``, ``set_end``, ``rest``,
``mapping_end``) and the metadata keys ``subject``, ``mapping_order`` and the arm lengths;
the runtime adds its own fields, streams and metadata (docs/session-log.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.runtime.devices import HandSample, HandTracker, RobotArm
from teleoplab.runtime.loop import Runtime
from teleoplab.studies.targeting.targets import TargetGenerator
from teleoplab.studies.targeting.trial import StillnessWatch, TargetingConfig


class OperatorTracker(HandTracker):
    """A simulated person's real hand, sampled at ``rate_hz`` (Vicon's 120 Hz, 3.2.2)."""

    def __init__(self, operator: Any, rate_hz: float = 120.0) -> None:
        super().__init__()
        self.op = operator
        self.rate_hz = float(rate_hz)
        self._next = 0

    def read(self, now_s: float) -> HandSample | None:
        newest = int(np.floor(now_s * self.rate_hz + 1e-9))
        if newest < self._next:
            return None
        self._next = newest + 1
        t = newest / self.rate_hz
        x, y = self.op.hand_at(np.array([t]))[0]
        return HandSample(t, float(x), float(y), True)


class TargetingProtocol:
    """Sets of targets under one mapping, driven from the runtime's ``on_tick``.

    ``operator``: a simulated person (:class:`~teleoplab.operator.reaching.ReachingOperator`),
    told what happens and asked to decide; ``None`` for a real person, whose hand reaches the
    runtime through its own tracker (the console, LSL) and who sees the target on a screen:
    the protocol then only keeps time, draws targets and applies the stillness rule, and
    ``trial_end`` carries ``corrections: None`` (nobody counts a real person's decisions).
    ``target_xy_m`` is the target while it is shown (0.25 s, 3.3.2), else ``None``;
    ``index_offset`` numbers trials on from earlier mappings of the same session.
    """

    def __init__(
        self,
        operator: Any,
        targets: TargetGenerator,
        config: TargetingConfig,
        mapping_name: str,
        *,
        index_offset: int = 0,
    ) -> None:
        self.op, self.targets, self.cfg, self.mapping = operator, targets, config, mapping_name
        self.set_number, self.in_set, self.index = 1, 0, index_offset
        self.trial: dict[str, Any] | None = None
        self.rest_until: float | None = None
        delay_s = operator.reach.visual_delay_s if operator is not None else 0.0
        self.n_block = max(1, round(delay_s * config.rate_hz))
        self.samples = 0
        self.done = False
        self.target_xy_m: tuple[float, float] | None = None

    def end_rest(self) -> None:
        """The person is ready before the rest is over ("for as long as he or she desired")."""
        self.rest_until = None

    def __call__(self, runtime: Runtime, t_s: float) -> None:
        if self.done:
            return
        log = runtime.recorder.log if runtime.recorder is not None else None
        if self.rest_until is not None:
            if t_s < self.rest_until:
                return
            self.rest_until = None
        state = runtime.devices.robot.read(t_s)
        robot = np.array([state.x_m, state.y_m])
        if self.trial is None:
            if self.in_set == 0:
                self._start_set(log, t_s)
            self._start_trial(log, t_s, robot)
        if not self._sample_due(t_s):
            return
        self._observe(log, t_s, robot)

    # -- the pieces ---------------------------------------------------------------------------
    def _sample_due(self, t_s: float) -> bool:
        """The person and the stillness rule work on the tracker's 120 Hz clock."""
        k = int(np.floor(t_s * self.cfg.rate_hz + 1e-9))
        if k < self.samples:
            return False
        self.samples = k + 1
        return True

    def _start_set(self, log: Any, t_s: float) -> None:
        if log is None:
            return
        if self.set_number == 1:
            log.event(t_s, "mapping_start", {"mapping": self.mapping})
        log.event(t_s, "set_start", {"set": self.set_number, "mapping": self.mapping})

    def _start_trial(self, log: Any, t_s: float, robot: np.ndarray) -> None:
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
            "n": 0,
        }

    def _observe(self, log: Any, t_s: float, robot: np.ndarray) -> None:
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
        end = tr["watch"].update(np.array([t_s]), robot[None, :])
        tr["n"] += 1
        if end is not None or t_s - tr["t_on"] > self.cfg.trial_timeout_s:
            self._end_trial(log, t_s, end)
        elif tr["n"] % self.n_block == 0 and self.op is not None:
            self.op.decide(t_s)

    def _end_trial(self, log: Any, t_s: float, still_since: float | None) -> None:
        tr = self.trial
        assert tr is not None
        corrections = None
        if self.op is not None:
            robot_t, robot_xy = np.array(tr["robot_t_s"]), np.array(tr["robot_xy_m"])
            corrections = self.op.end_trial(robot_t, robot_xy).corrections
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

    def _end_set(self, log: Any, t_s: float) -> None:
        if log is not None:
            log.event(t_s, "set_end", {"set": self.set_number, "mapping": self.mapping})
        if self.set_number == self.cfg.n_sets:
            self.done = True
            if log is not None:
                log.event(t_s, "mapping_end", {"mapping": self.mapping})
            return
        if log is not None:
            log.event(t_s, "rest", {"duration_s": self.cfg.rest_s})
        self.set_number, self.in_set = self.set_number + 1, 0
        if self.op is not None:
            self.op.rest(self.cfg.rest_s)
        self.rest_until = t_s + self.cfg.rest_s


def run_targeting(
    person: Any,
    mapping: Any,
    log_path: str | Path,
    *,
    mapping_name: str = "mapping",
    config: TargetingConfig | None = None,
    seed: int = 0,
    max_duration_s: float = 3600.0,
) -> Path:
    """One person, one mapping, ``config``'s sets of targets on the runtime (simulated time).

    ``person`` must carry reach traits (:func:`teleoplab.operator.reach_traits.with_reach_traits`).
    Returns the session log, ready for :func:`teleoplab.studies.targeting.metrics.score_session`.
    """
    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.operator.reaching import ReachingOperator
    from teleoplab.runtime.loop import Devices
    from teleoplab.runtime.registry import BackendContext, create_device
    from teleoplab.runtime.session import SessionConfig, run_session
    from teleoplab.studies.targeting.protocol import HOME_XY_M

    cfg = config or TargetingConfig()
    rng = np.random.default_rng(seed)
    op = ReachingOperator(person, robot_arm_length_m=PR2_RIGHT_ARM.reach_m, rng=rng)
    op.place_hand(op.comfortable_hand(np.array(HOME_XY_M), 0.0))
    start = mapping.transform_point(*op.hand_at(np.array([0.0]))[0])
    session = SessionConfig(
        duration_s=max_duration_s,
        gripper="none",
        haptic="none",
        seed=seed,
        metadata={
            "subject": person.person_id,
            "protocol": "targeting",
            "task_on": "runtime",
            "mapping_order": [mapping_name],
            "human_arm_length_m": person.body.arm_length_m,
            "robot_arm_length_m": PR2_RIGHT_ARM.reach_m,
        },
    )
    context = BackendContext(seed=seed)
    robot = create_device("robot", "sim", context, home_xy_m=tuple(start))
    assert isinstance(robot, RobotArm)
    devices = Devices(tracker=OperatorTracker(op, cfg.rate_hz), robot=robot)
    protocol = TargetingProtocol(op, TargetGenerator(PR2_RIGHT_ARM, rng), cfg, mapping_name)

    def on_tick(runtime: Runtime, t_s: float) -> None:
        protocol(runtime, t_s)
        if protocol.done:
            runtime.stop()

    run_session(session, log_path, mapping=mapping, devices=devices, on_tick=on_tick)
    return Path(log_path)


__all__ = ["OperatorTracker", "TargetingProtocol", "run_targeting"]
