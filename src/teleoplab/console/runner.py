"""Runs one console :class:`~teleoplab.console.activities.base.Activity` on the runtime.

The activity's session runs in a worker thread on :func:`teleoplab.runtime.session.run_session`
with the wall clock (the same runtime, mapping, safety supervisor and session log as
``teleoplab run``); the hand tracker is the ``console`` backend bound to the server's
:class:`~teleoplab.console.pointer.PointerFeed`, or ``lsl``. Each tick (runtime thread) the
runner writes queued console events to the log, runs the activity, forwards its screens, and
publishes the ``state`` message at most at ``state_rate_hz`` and right after a tick that
consumed a new sample of the driver (``ack_seq``). ``send`` must be thread-safe (the hub's
``post``, which hands over to the asyncio loop with ``call_soon_threadsafe``).

A driver that disconnects (a reload, a closed tab): the feed goes silent, so the supervisor's
dropout path holds the command and after 100 ms ramps the robot to a stop; once it has stopped
(or after ``lost_grace_s``) the runner logs ``client_lost`` and *pauses* the run: the log stays
open, the activity holds where it is (:meth:`Activity.pause`), and the run waits for the
experimenter's ``resume`` (or ``stop``). An e-stop (the button, the watchdog, a stalled loop)
pauses it the same way, with its cause in plain words (:data:`ESTOP_CAUSES`). ``resume``
clears the e-stop, and the robot picks up when the hand arrives (:func:`pick_up`), as at the
start of every run: no clutch is needed for that.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import threading
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from teleoplab.console.activities._flow import start_when_the_person_arrives
from teleoplab.console.activities.base import Activity
from teleoplab.console.pointer import PointerFeed, PointerTracker
from teleoplab.errors import SafeStopError
from teleoplab.runtime.devices import HandSample, HandTracker, HandTrackerProtocol
from teleoplab.runtime.safety import SafetyState
from teleoplab.runtime.session import build_devices, run_session

Send = Callable[[dict[str, Any]], None]

# The asyncio thread must hand the GIL back within a fraction of a 1 ms tick, and the loop
# thread must not hold it long while the server answers: CPython's default switch interval
# is 5 ms, five ticks.
SWITCH_INTERVAL_S = 2e-4
SAFE_STATES = (SafetyState.STOPPED, SafetyState.ESTOP, SafetyState.CLUTCHED)
# The hand's arrival is over once the robot has followed it this long without a stop: a
# pointer entering the view can jump at first (the supervisor rejects a jump, then stops).
PICKUP_SETTLE_S = 0.5
# What each e-stop reason of the runtime means, for the person running the study.
ESTOP_CAUSES = {
    "operator": "The E-STOP button (or Esc) was pressed.",
    "watchdog": (
        "The computer fell behind: the robot's 1 kHz control loop went 50 ms without a tick "
        "(a busy machine), so it stopped the robot itself. Nothing is wrong with the "
        "participant. Close other programs if you can, then press Resume."
    ),
    "loop stalled": (
        "The computer fell behind: a control tick came more than 50 ms late (a busy machine), "
        "so the robot was stopped. Close other programs if you can, then press Resume."
    ),
}
CLIENT_LOST_CAUSE = (
    "The participant's page was closed or reloaded, so the robot stopped. Open the page "
    "again, then press Resume: the run goes on from the current trial."
)


def estop_cause(reason: str) -> str:
    """The plain-words cause of an e-stop with the runtime's ``reason``."""
    return ESTOP_CAUSES.get(reason, f"The robot was e-stopped ({reason}).")


class ObservedTracker(HandTracker):
    """Any hand tracker, remembering its newest sample (the ``hand_m`` of ``state``)."""

    def __init__(self, inner: HandTrackerProtocol) -> None:
        super().__init__()
        self.inner = inner
        self.last: HandSample | None = None
        self.samples_read = 0  # every tracker's, LSL's too (its ``received`` may be None)

    def __getattr__(self, name: str) -> Any:  # received, consumed_seq, operator_inputs...
        return getattr(self.inner, name)

    def connect(self) -> None:
        self.inner.connect()

    def close(self) -> None:
        self.inner.close()

    @property
    def connected(self) -> bool:
        return self.inner.connected

    @property
    def received(self) -> int | None:  # declared by HandTracker: not reached by __getattr__
        return self.inner.received

    @property
    def dims(self) -> int | None:
        return self.inner.dims

    def on_start(self, clock: Any) -> None:
        self.inner.on_start(clock)

    def advance(self, now_s: float) -> None:
        self.inner.advance(now_s)

    def read(self, now_s: float) -> HandSample | None:
        sample = self.inner.read(now_s)
        if sample is not None:
            self.last = sample
            self.samples_read += 1
        return sample


class ActivityRunner:
    """One activity at a time; see the module docstring."""

    def __init__(
        self,
        feed: PointerFeed,
        send: Send,
        *,
        state_rate_hz: float = 60.0,
        lost_grace_s: float = 1.0,
        spin_s: float = 0.0,
        rt_priority: int | None = None,
        foxglove_port: int | None = None,
    ) -> None:
        self.foxglove_port = foxglove_port  # each activity served live there (docs/foxglove.md)
        self.feed = feed
        self.send = send
        self.state_period_s = 1.0 / state_rate_hz
        self.lost_grace_s = float(lost_grace_s)
        # Sleep to each deadline (50-100 us late) instead of spinning: spinning holds the GIL
        # the server thread needs, and pointer samples come only every ~8 ms anyway. Measured
        # (bench/console.py, FIFO, 04:23 UTC): the runtime's 0.6 ms spin doubled the round
        # trip's median (1.8 vs 0.9 ms, p99 2.5 vs 1.8 ms) for the same deadline misses.
        self.spin_s = float(spin_s)
        self.rt_priority = rt_priority  # SCHED_FIFO for the loop thread (Linux, root)
        self.activity: Activity | None = None
        self.last_error: str | None = None
        self._thread: threading.Thread | None = None
        self._active = False
        self._lock = threading.Lock()
        self._reset_run()

    def _reset_run(self) -> None:
        self._stop_reason: str | None = None
        self._terminate: str | None = None
        self._lost_at_s: float | None = None
        self._lost_flag = False
        self._events: list[tuple[str, dict[str, Any]]] = []
        self._inputs: list[tuple[str, Any]] = []
        self._last_pub_s = -math.inf
        self._ack = -1
        self._ack_sources: list[Any] = []
        self._tracker: ObservedTracker | None = None
        self._pickup = True  # until the hand has arrived: see pick_up
        self._hands_seen = 0
        self._running_since_s: float | None = None
        self._paused: dict[str, Any] | None = None  # {"cause": .., "reason": ..} while paused
        self._resume = False
        self._driver_back = False

    # -- server thread --------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        """From ``start`` until ``activity_ended`` was delivered (:meth:`mark_ended`), so a
        client that reacts to ``activity_ended`` can always start the next one."""
        return self._active

    def mark_ended(self) -> None:
        """Called by whoever delivers ``activity_ended`` (the hub, in the server thread)."""
        self._active = False

    def start(self, activity: Activity, out_dir: Path) -> Path:
        """Start ``activity`` (its log in ``out_dir``); returns the log's path."""
        if self.running:
            raise RuntimeError("an activity is running")
        self._reset_run()
        self._active = True
        self.activity = activity
        self.last_error = None
        log_path = activity.log_path(out_dir)
        log_path.parent.mkdir(parents=True, exist_ok=True)
        self._thread = threading.Thread(
            target=self._run, args=(activity, log_path), name=f"console-{activity.name}"
        )
        self._thread.start()
        return log_path

    def stop(self, reason: str = "operator") -> None:
        """End the run after the current tick (log closed, robot left where it is held)."""
        self._stop_reason = reason

    def terminate(self, reason: str) -> None:
        """End the run with the runtime's safe stop (the robot ramped to a stop, logged): the
        server shuts down (SIGTERM)."""
        self._terminate = reason

    def driver_lost(self) -> None:
        """The driver disconnected: with the pointer, the feed goes silent and the dropout
        path stops the robot; with another tracker (LSL) the hand keeps streaming, so the
        clutch holds the robot where it is. Then the run ends."""
        self.feed.forget()
        tracker = self._tracker
        if tracker is None or not isinstance(tracker.inner, PointerTracker):
            self.runtime_input("clutch", True)
        self._lost_flag = True

    def resume(self) -> bool:
        """The experimenter clears the stop: the e-stop is reset and the run goes on from where
        it paused once the hand arrives. False if the run is not paused."""
        if self._paused is None:
            return False
        self._resume = True
        return True

    def driver_back(self) -> None:
        """A driver said hello while the run is paused after ``client_lost``."""
        self._driver_back = True

    @property
    def paused(self) -> dict[str, Any] | None:
        return self._paused

    def event(self, kind: str, data: dict[str, Any]) -> None:
        """A console event for the running session's log (written at the next tick)."""
        with self._lock:
            self._events.append((kind, data))

    def runtime_input(self, kind: str, value: Any = None) -> None:
        """``clutch`` (value: engaged) or ``estop`` (value: the reason, default ``operator``)
        for the running session."""
        with self._lock:
            self._inputs.append((kind, value))

    def join(self, timeout_s: float | None = None) -> None:
        if self._thread is not None:
            self._thread.join(timeout_s)

    # -- runtime thread -----------------------------------------------------------------------
    def _run(self, activity: Activity, log_path: Path) -> None:
        result: Any = None
        try:
            config = self._config(activity)
            devices = build_devices(config)
            self._tracker = ObservedTracker(devices.tracker)
            devices.tracker = self._tracker
            self._ack_sources = [d for d in devices.all() if hasattr(d, "consumed_seq")]
            with _switch_interval(SWITCH_INTERVAL_S):
                result = run_session(
                    config,
                    log_path,
                    mapping=activity.mapping(),
                    devices=devices,
                    on_tick=self._on_tick,
                )
        except SafeStopError as fault:  # the robot was stopped safely; the log says why
            result = fault.result
            print(f"console: {fault}", file=sys.stderr)
            if self._terminate is None:  # not the server's own shutdown: a failure
                self.last_error = str(fault)
                self.send({"type": "error", "code": "activity_failed", "message": str(fault)})
        except Exception as exc:
            self.last_error = f"{type(exc).__name__}: {exc}"
            traceback.print_exc(file=sys.stderr)
            self.send({"type": "error", "code": "activity_failed", "message": self.last_error})
        finally:
            ended = {
                "type": "activity_ended",
                "activity": activity.name,
                "log": str(log_path),
                "reason": self._end_reason(result),
                "ticks": getattr(result, "ticks", 0),
            }
            self.activity = None
            self.send(ended)

    def _end_reason(self, result: Any) -> str:
        if self._terminate is not None:
            return self._terminate
        if self.last_error is not None:
            return "failed"
        return self._stop_reason or "done"

    def _config(self, activity: Activity) -> Any:
        config = activity.session_config()
        options = {k: dict(v) for k, v in config.options.items()}
        if config.tracker == "console":
            options["tracker"] = {**options.get("tracker", {}), "feed": self.feed}
        return dataclasses.replace(
            config,
            clock="wall",
            spin_s=self.spin_s,
            options=options,
            rt_priority=self.rt_priority if self.rt_priority else config.rt_priority,
            foxglove_port=self.foxglove_port,
        )

    def _on_tick(self, runtime: Any, t_s: float) -> None:
        activity = self.activity
        assert activity is not None
        if self._terminate is not None:
            runtime.recorder.log.event(t_s, "stop", {"reason": self._terminate})
            runtime.terminate(self._terminate)  # the next tick starts the safe stop
        self._apply_inputs(runtime)
        self._write_events(runtime, t_s, activity)
        self._pause_or_resume(runtime, t_s, activity)
        self._pick_up(runtime, t_s)
        activity.on_tick(runtime, t_s)
        for screen in activity.screens():
            shown = {"id": screen["id"], "kind": screen["kind"]}
            runtime.recorder.log.event(t_s, "screen_shown", shown)
            self.send(screen)
        for msg in activity.messages():
            self.send(msg)
        ack = max((d.consumed_seq for d in self._ack_sources), default=-1)
        if ack != self._ack or t_s - self._last_pub_s >= self.state_period_s:
            self._ack = ack
            self._last_pub_s = t_s
            self.send(self.state_message(runtime, t_s, activity))
        self._check_end(runtime, t_s, activity)

    def _apply_inputs(self, runtime: Any) -> None:
        if not self._inputs:
            return
        with self._lock:
            inputs, self._inputs = self._inputs, []
        for kind, value in inputs:
            if kind == "clutch":
                runtime.clutch(bool(value))
            elif kind == "estop":  # value: the reason (the page's button: operator)
                runtime.estop(str(value or "operator"))

    def _pick_up(self, runtime: Any, t_s: float) -> None:
        """Before the hand has arrived (the run's start, after a resume): the robot starts
        following when the first samples come, with no clutch (case 1 of issue 23), and again
        if the arrival itself stopped it; it has arrived once the robot has followed it for
        :data:`PICKUP_SETTLE_S`. Later stops are the runtime's (a dropout needs the clutch)."""
        tracker = self._tracker
        if not self._pickup or tracker is None or self._paused is not None:
            return
        n = tracker.samples_read
        log = runtime.recorder.log
        start_when_the_person_arrives(runtime, log, t_s, n > self._hands_seen)
        self._hands_seen = n
        if not n or runtime.safety.state is not SafetyState.RUNNING:
            self._running_since_s = None
        elif self._running_since_s is None:
            self._running_since_s = t_s
        elif t_s - self._running_since_s >= PICKUP_SETTLE_S:
            self._pickup = False

    def _pause_or_resume(self, runtime: Any, t_s: float, activity: Activity) -> None:
        log = runtime.recorder.log
        state = runtime.safety.state
        if self._paused is None and state is SafetyState.ESTOP:
            reason = _estop_reason(runtime.safety.events)
            self._pause(log, t_s, activity, {"reason": reason, "cause": estop_cause(reason)})
        if self._paused is not None and self._driver_back:
            self._driver_back = False
            log.event(t_s, "client_returned", {})
        if self._paused is None or not self._resume:
            return
        self._resume = False
        runtime.reset_estop()
        runtime.clutch(False)  # driver_lost clutches a tracker that keeps streaming (LSL)
        log.event(t_s, "run_resumed", {"after": self._paused["reason"]})
        self._paused = None
        tracker = self._tracker
        self._pickup, self._hands_seen = True, tracker.samples_read if tracker is not None else 0
        self._running_since_s = None
        activity.resume(runtime, t_s)

    def _pause(self, log: Any, t_s: float, activity: Activity, why: dict[str, Any]) -> None:
        self._paused = why
        log.event(t_s, "paused", why)
        activity.pause(log, t_s, why["cause"])

    def _write_events(self, runtime: Any, t_s: float, activity: Activity) -> None:
        events = activity.drain_events()
        if self._events:
            with self._lock:
                events, self._events = [*events, *self._events], []
        log = runtime.recorder.log
        # the log process encodes them on its sender thread: no console logging in the tick
        write = getattr(log, "event_deferred", log.event)
        for kind, data in events:
            write(t_s, kind, data)

    def _check_end(self, runtime: Any, t_s: float, activity: Activity) -> None:
        if self._lost_flag and self._lost_at_s is None:
            self._lost_at_s = t_s
        log = runtime.recorder.log
        if self._lost_at_s is not None:
            state = runtime.safety.state
            if not (state in SAFE_STATES or t_s - self._lost_at_s >= self.lost_grace_s):
                return
            log.event(
                t_s, "client_lost", {"lost_at_s": self._lost_at_s, "safety_state": state.name}
            )
            self._lost_at_s, self._lost_flag = None, False  # the robot stays still: stopped
            if self._paused is None:  # (pointer) or clutched (a tracker that streams on)
                self._pause(log, t_s, activity, {"reason": "client_lost",
                                                 "cause": CLIENT_LOST_CAUSE})  # fmt: skip
            return
        if self._stop_reason is not None:
            log.event(t_s, "stop", {"reason": self._stop_reason})
        elif not activity.done():
            return
        self.send(self.state_message(runtime, t_s, activity))  # the state it ended in
        runtime.stop()

    def state_message(self, runtime: Any, t_s: float, activity: Activity) -> dict[str, Any]:
        arm = runtime.arm.arm
        robot = runtime.devices.robot.read(t_s)
        elbow = (
            arm.upper_arm_m * math.cos(robot.q0_rad),
            arm.upper_arm_m * math.sin(robot.q0_rad),
        )
        safety = runtime.safety
        hand = self._tracker.last if self._tracker is not None else None
        return {
            "type": "state",
            "t_s": t_s,
            "ack_seq": self._ack,
            "hand_m": [hand.x_m, hand.y_m] if hand is not None else None,
            "hand_quat_wxyz": list(hand.quat_wxyz) if hand and hand.quat_wxyz else None,
            "robot": {
                "joints_m": [[0.0, 0.0], list(elbow), [robot.x_m, robot.y_m]],
                "command_m": list(safety.cmd),
            },
            "safety": {
                "state": safety.state.name,
                "estop": safety.state is SafetyState.ESTOP,
                "clutch": safety.state is SafetyState.CLUTCHED,
                "dropout": safety.state
                in (SafetyState.HOLD, SafetyState.STOPPING, SafetyState.STOPPED),
            },
            "activity": activity.name,
            "paused": self._paused,
            "waiting_for_hand": self._pickup,  # the robot starts when the hand arrives
            **activity.state(),
        }


def _estop_reason(events: list[Any]) -> str:
    """The reason of the newest transition into ESTOP in the supervisor's events."""
    for _, kind, data in reversed(events):
        if kind == "estop" and data.get("to") == "ESTOP":
            return str(data.get("reason", "operator"))
    return "operator"


@contextmanager
def _switch_interval(interval_s: float) -> Iterator[None]:
    previous = sys.getswitchinterval()
    sys.setswitchinterval(min(previous, interval_s))
    try:
        yield
    finally:
        sys.setswitchinterval(previous)


__all__ = ["ESTOP_CAUSES", "ActivityRunner", "ObservedTracker", "estop_cause"]
