"""Driving console activities without a browser: synthetic people and a session runner.

The runner is the activity contract of docs/console-protocol.md played by hand: the
activity's session config on a simulated clock (as fast as the machine goes), its mapping and
``on_tick``, its screens drained after each tick and answered by a scripted person.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.console.activities.base import ActivityContext
from teleoplab.runtime.devices import HandSample, HandTracker
from teleoplab.runtime.loop import Devices
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.session import run_session

Answer = Callable[[dict[str, Any]], dict[str, Any] | None]


@dataclasses.dataclass(frozen=True)
class Similarity:
    """robot = s R(theta) hand + offset; the person's own mapping, known to the test."""

    scale: float
    theta_rad: float
    offset_m: tuple[float, float]

    def robot_of(self, hand: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.theta_rad), math.sin(self.theta_rad)
        rot = np.array([[c, -s], [s, c]])
        return self.scale * np.asarray(hand) @ rot.T + np.asarray(self.offset_m)

    def hand_of(self, robot: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.theta_rad), math.sin(self.theta_rad)
        rot = np.array([[c, -s], [s, c]])
        return ((np.asarray(robot) - np.asarray(self.offset_m)) / self.scale) @ rot


class GridPointer(HandTracker):
    """A pointer measured on a ``rate_hz`` grid, as the console's tracker samples it: each grid
    time at most once, the newest one due when the loop reads."""

    def __init__(self, rate_hz: float) -> None:
        super().__init__()
        self.rate_hz = rate_hz
        self._next = 0

    def _due(self, now_s: float) -> float | None:
        """The grid time to sample now, or None if it was sampled already."""
        k = math.floor(now_s * self.rate_hz + 1e-9)
        if k < self._next:
            return None
        self._next = k + 1
        return k / self.rate_hz


class RobotSeen:
    """What a mimicking person has seen of the robot hand over the last second."""

    def __init__(self, robot: Any, lag_s: float) -> None:
        self.robot, self.lag_s = robot, lag_s
        self.seen: deque[tuple[float, float, float]] = deque()  # (t, x, y)

    def watch(self, now_s: float) -> None:
        state = self.robot.read(now_s)
        self.seen.append((now_s, state.x_m, state.y_m))
        while self.seen[0][0] < now_s - self.lag_s - 0.5:
            self.seen.popleft()

    def lagged(self, t_s: float) -> np.ndarray:
        """The robot hand as seen ``lag_s`` before ``t_s``."""
        seen = np.array(self.seen)
        return np.array([np.interp(t_s - self.lag_s, seen[:, 0], seen[:, i]) for i in (1, 2)])


class MimickingPointer(GridPointer):
    """A person who moves the pointer so that their hand, through ``similarity``, lands where
    they saw the robot hand ``lag_s`` ago; sampled at ``rate_hz`` like the console's tracker.
    ``silent_s``: a ``(from, to)`` window without samples (the page went away)."""

    def __init__(
        self,
        robot: Any,
        similarity: Similarity,
        *,
        lag_s: float = 0.25,
        rate_hz: float = 120.0,
        silent_s: tuple[float, float] = (math.inf, math.inf),
    ) -> None:
        super().__init__(rate_hz)
        self.sim, self.silent_s = similarity, silent_s
        self.eyes = RobotSeen(robot, lag_s)

    def read(self, now_s: float) -> HandSample | None:
        self.eyes.watch(now_s)
        t = self._due(now_s)
        if t is None or self.silent_s[0] <= t < self.silent_s[1]:
            return None
        x, y = self.sim.hand_of(self.eyes.lagged(t))
        return HandSample(t, float(x), float(y), True)


def context(out_dir: Path) -> ActivityContext:
    """A console session's context as the hub makes it (the population preset offered)."""
    from teleoplab.mapping import population_mapping

    return ActivityContext(
        out_dir=out_dir,
        files_url=f"/files/{out_dir.name}/",
        mappings={"population": population_mapping()},
    )


def run_activity(
    activity: Any,
    out_dir: Path,
    make_tracker: Callable[[Any], HandTracker],
    *,
    answer: Answer,
    max_s: float = 600.0,
    each_tick: Callable[[Any, Any, float], None] | None = None,
    messages: list[dict[str, Any]] | None = None,
    log_process: bool | None = None,
) -> tuple[Path, list[dict[str, Any]]]:
    """Run ``activity`` to its end on a simulated clock; returns the log and every screen.

    ``answer(screen)`` returns the data of the answer to a screen (or ``None``);
    ``each_tick(activity, runtime, t_s)`` is called each tick and may block (e.g. join a
    worker thread: in simulated time a person simply waits for it); other messages
    (``activity.messages()``) go to ``messages``; ``log_process``: write the log from a child
    process as wall-clock runs do (``SessionConfig.log_process``)."""
    config = dataclasses.replace(
        activity.session_config(), clock="sim", duration_s=max_s, log_process=log_process
    )
    context = BackendContext(period_s=config.period_s, seed=config.seed)
    robot = create_device("robot", "sim", context, **config.options.get("robot", {}))

    def make(kind: str, name: str) -> Any:
        return (
            None
            if name == "none"
            else create_device(kind, name, context, **config.options.get(kind, {}))
        )

    devices = Devices(
        tracker=make_tracker(robot),
        robot=robot,  # type: ignore[arg-type]
        gripper=make("gripper", config.gripper),
        haptic=make("haptic", config.haptic),
    )
    log_path = activity.log_path(out_dir)
    shown: list[dict[str, Any]] = []
    sent = [] if messages is None else messages

    def on_tick(runtime: Any, t_s: float) -> None:
        log = runtime.recorder.log
        for kind, data in activity.drain_events():  # as the console's runner does
            log.event(t_s, kind, data)
        activity.on_tick(runtime, t_s)
        for screen in activity.screens():
            log.event(t_s, "screen_shown", {"id": screen["id"], "kind": screen["kind"]})
            shown.append(screen)
            data = answer(screen)
            if data is not None:
                activity.handle({"type": "answer", "screen": screen["id"], "data": data})
        sent.extend(getattr(activity, "messages", list)())
        if each_tick is not None:
            each_tick(activity, runtime, t_s)
        if activity.done():
            runtime.stop()

    run_session(config, log_path, mapping=activity.mapping(), devices=devices, on_tick=on_tick)
    return log_path, shown


def individual_similarity(sim: Similarity) -> Any:
    """A person's individually fitted variable similarity that happens to be ``sim`` (its
    planes flat): the mapping a kept calibration of a ``Similarity`` person gives."""
    from teleoplab.mapping import VariableSimilarity
    from teleoplab.mapping.params import VariableSimilarityParams

    params = VariableSimilarityParams(
        0.0, 0.0, sim.scale, 0.0, 0.0, sim.theta_rad, 0.0, 0.0, sim.offset_m[0], 0.0, 0.0,
        sim.offset_m[1],
    )  # fmt: skip
    return VariableSimilarity.from_params(params)


class ReachingPointer(GridPointer):
    """A person who has learnt the mapping: when a target appears they wait ``reaction_s``,
    then move the hand in ``reach_s`` (minimum jerk) to where the current mapping sends the
    robot onto the target, and hold still; sampled at ``rate_hz`` (none before
    ``silent_until_s``: a page that starts late)."""

    def __init__(
        self,
        activity: Any,
        start_m: tuple[float, float],
        *,
        reaction_s: float = 0.2,
        reach_s: float = 0.5,
        rate_hz: float = 120.0,
        silent_until_s: float = 0.0,
    ) -> None:
        super().__init__(rate_hz)
        self.activity, self.silent_until_s = activity, silent_until_s
        self.reaction_s, self.reach_s = reaction_s, reach_s
        self.hand = np.array(start_m, dtype=float)
        self._reach: tuple[float, np.ndarray, np.ndarray] | None = None
        self._last_target: Any = None

    def _mapping(self) -> Any:
        switch = self.activity.switch
        return switch.current if switch is not None else self.activity.mapping()

    def _aim(self, target: np.ndarray) -> np.ndarray:
        """Newton's method on the mapping (its Jacobian) from the current hand."""
        mapping, h = self._mapping(), self.hand.copy()
        for _ in range(20):
            step = np.linalg.solve(mapping.jacobian(h), target - mapping.transform(h))
            h += step
            if np.hypot(*step) < 1e-7:
                break
        return h

    def read(self, now_s: float) -> HandSample | None:
        from teleoplab.runtime.backends.sim import minimum_jerk

        protocol = self.activity.protocol
        target = protocol.target_xy_m if protocol is not None else None
        if target is not None and target != self._last_target:
            self._last_target = target
            self._reach = (now_s + self.reaction_s, self.hand.copy(), self._aim(np.array(target)))
        t = self._due(now_s)
        if t is None or t < self.silent_until_s:
            return None
        if self._reach is not None and t >= self._reach[0]:
            t0, a, b = self._reach
            self.hand = a + (b - a) * minimum_jerk((t - t0) / self.reach_s)
        return HandSample(t, float(self.hand[0]), float(self.hand[1]), True)


class StillPointer(GridPointer):
    """A pointer resting at ``xy_m`` (still a measurement at ``rate_hz``); ``each_sample(t)``
    is called with every sample's time (a test's script of other inputs)."""

    def __init__(
        self,
        xy_m: tuple[float, float],
        each_sample: Callable[[float], None],
        rate_hz: float = 120.0,
    ) -> None:
        super().__init__(rate_hz)
        self.xy_m, self.each_sample = xy_m, each_sample

    def read(self, now_s: float) -> HandSample | None:
        t = self._due(now_s)
        if t is None:
            return None
        self.each_sample(t)
        return HandSample(t, self.xy_m[0], self.xy_m[1], True)


class TargetingPerson(ReachingPointer):
    """A :class:`ReachingPointer` who, while the targeting run's washout traces its motion
    (3.3.4), mimics the robot hand instead: the hand goes where ``similarity`` puts the robot
    hand seen ``lag_s`` ago (as :class:`MimickingPointer`), and reaching resumes from there."""

    def __init__(
        self,
        activity: Any,
        robot: Any,
        start_m: tuple[float, float],
        similarity: Similarity,
        *,
        lag_s: float = 0.25,
        **reaching: Any,
    ) -> None:
        super().__init__(activity, start_m, **reaching)
        self.sim, self.eyes = similarity, RobotSeen(robot, lag_s)
        self.silent_s = (math.inf, math.inf)  # no samples in this window (the page went away)

    def _tracing(self, now_s: float) -> bool:
        block = getattr(self.activity, "washout", None)
        return block is not None and block.schedule is not None and now_s >= block.schedule.t0_s

    def read(self, now_s: float) -> HandSample | None:
        if not self._tracing(now_s):
            self.eyes.seen.clear()
            return super().read(now_s)
        self.eyes.watch(now_s)
        t = self._due(now_s)
        if t is None or self.silent_s[0] <= t < self.silent_s[1]:
            return None
        self.hand, self._reach = self.sim.hand_of(self.eyes.lagged(t)), None  # reach anew from here
        return HandSample(t, float(self.hand[0]), float(self.hand[1]), True)
