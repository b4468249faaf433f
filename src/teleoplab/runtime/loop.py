"""The one teleoperation chain and its fixed-rate loop: one tick runs the efferent and the
afferent chain.

Efferent: hand tracker -> motion mapping -> safety supervisor -> arm controller -> robot.
Afferent: gripper sensors + device encoder -> haptic chain -> haptic device (and the gripper's
aperture set point). Ticks are at ``k * period_s`` on the session clock, whichever clock runs
them, and every stage sees only the tick time, so a simulated run, a wall-clock run and a
replay of either compute the same commands from the same inputs.

The same objects run a live session (:class:`~.clock.WallClock`: one tick at a time) and a
simulated study or replay (:class:`~.clock.SimClock`, virtual time in blocks: a full tick at
the tracker's and the protocol's event horizon; between, the supervisor alone, the robot
coasted where it holds its command, :mod:`.blocks`).
"""

from __future__ import annotations

import contextlib
import logging
import math
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from teleoplab.errors import ConfigError, SafeStopError
from teleoplab.runtime.blocks import (
    Coasting,
    HasHorizon,
    TickGrid,
    TickList,
    end_tick,
    horizon_stages,
)
from teleoplab.runtime.chain_counts import ChainCounts
from teleoplab.runtime.clock import Clock, SimClock
from teleoplab.runtime.devices import (
    CartesianCommand,
    CartesianState,
    DeviceProtocol,
    DeviceState,
    GripperCommand,
    GripperProtocol,
    GripperState,
    HandSample,
    HandTrackerProtocol,
    HapticCommand,
    HapticDeviceProtocol,
    OperatorInput,
    Robot,
)
from teleoplab.runtime.haptic_chain import HapticChain
from teleoplab.runtime.log_process import LogLostError
from teleoplab.runtime.realtime import pinned, realtime_process
from teleoplab.runtime.recorder import ArmCommand, ArmReading, RuntimeRecorder
from teleoplab.runtime.safety import SafetyEvent, SafetyOutput, SafetyState, SafetySupervisor
from teleoplab.runtime.seams import ArmControl, EfferentPath, PointMapping, efferent_path
from teleoplab.runtime.timing import LoopTiming
from teleoplab.runtime.watchdog import Watchdog
from teleoplab.validation import FloatArray

_log = logging.getLogger(__name__)


@dataclass
class Devices:
    """The chain's devices, typed by what the loop relies on (:mod:`.devices`' protocols); the
    robot is a planar or a Cartesian arm, as its ``dims`` declare."""

    tracker: HandTrackerProtocol
    robot: Robot
    gripper: GripperProtocol | None = None
    haptic: HapticDeviceProtocol | None = None

    def all(self) -> list[DeviceProtocol]:
        return [d for d in (self.tracker, self.robot, self.gripper, self.haptic) if d is not None]


class Sink(Protocol):
    """An output the loop publishes every tick to (:class:`~.backends.lsl.LslOutlets`)."""

    def on_start(self, clock: Clock) -> None: ...

    def publish(
        self,
        t_s: float,
        out: SafetyOutput,
        sent: ArmCommand,
        state: ArmReading,
        haptic: HapticCommand | None,
    ) -> None: ...


@dataclass
class RunResult:
    ticks: int
    timing: dict[str, float]
    e2e_latency_s: FloatArray = field(default_factory=lambda: np.empty(0))
    events: list[SafetyEvent] = field(default_factory=list)
    timing_rows: FloatArray = field(default_factory=lambda: np.empty((0, 8)))  # FIGURES [s]
    fault: str = ""  # why the run was stopped safely before its end ("" if it was not)
    log_lost: str = ""  # why the log stopped taking the run, which went on ("continue")


class Runtime:
    """Run ``devices`` under ``mapping`` (:class:`~.seams.PlanarMapping`, or a
    :class:`~.seams.SpatialMapping` for a Cartesian arm) with the arm controller ``arm``
    (:class:`~.seams.PlanarArmControl` or :class:`~.seams.CartesianArmControl`); the three
    and the robot must declare the same ``dims``. ``mapping`` may be replaced between ticks
    (a protocol's blended switch, checked the same way).

    ``clock``: :class:`SimClock` (default; deterministic, as fast as possible, in blocks) or
    :class:`WallClock`. ``watchdog_s``: in real time, a loop that stalls this long e-stops.
    ``on_tick(runtime, t_s)`` is called after each tick (operator inputs, progress).
    ``rt_priority`` / ``rt_cpu``: in real time, run the loop thread under ``SCHED_FIFO`` and
    pinned to that core, the process's other threads on the others (:mod:`.realtime`).
    """

    # the newest readings and commands, set by the tick's stages
    _robot_state: ArmReading
    _joint_sent: ArmCommand
    _grip_state: GripperState
    _grip_sent: GripperCommand
    _dev_state: DeviceState
    _haptic_sent: HapticCommand

    def __init__(
        self,
        devices: Devices,
        mapping: PointMapping,
        arm: ArmControl,
        *,
        period_s: float = 1e-3,
        clock: Clock | None = None,
        safety: SafetySupervisor | None = None,
        haptics: HapticChain | None = None,
        recorder: RuntimeRecorder | None = None,
        watchdog_s: float = 0.05,
        sinks: Sequence[Sink] | None = None,
        rt_priority: int | None = None,
        rt_cpu: int | None = None,
        on_tick: Callable[[Runtime, float], None] | None = None,
        on_log_loss: str = "stop",
    ) -> None:
        if not 1e-4 <= period_s <= 0.1:
            raise ConfigError(f"period_s must be in [0.1, 100] ms, got {period_s * 1e3} ms")
        if haptics is not None and (devices.gripper is None or devices.haptic is None):
            raise ConfigError("the haptic chain needs both a gripper and a haptic device")
        self.devices = devices
        self.period_s = float(period_s)
        self.clock: Clock = clock or SimClock()
        self.dims = arm.dims  # 2: planar arm (IK); 3: Cartesian arm
        self.safety = safety or SafetySupervisor(clamp=arm.clamp, dims=self.dims)
        self._path: EfferentPath = efferent_path(mapping, arm, devices.robot)
        if self.safety.dims != self.dims:
            raise ConfigError(
                f"the supervisor has {self.safety.dims} dimensions, the arm {self.dims}"
            )
        self.haptics = haptics
        self.recorder = recorder
        self.watchdog_s = float(watchdog_s)
        self.on_tick = on_tick
        if on_log_loss not in ("stop", "continue"):
            raise ConfigError(f"on_log_loss must be 'stop' or 'continue', got {on_log_loss!r}")
        self.on_log_loss = on_log_loss  # the log lost mid-run: stop safely, or go on unlogged
        self.log_lost = ""
        self.rt_priority = rt_priority  # SCHED_FIFO priority for wall-clock runs (Linux)
        self.rt_cpu = rt_cpu  # the core the loop thread gets to itself in wall-clock runs
        self.sinks = list(sinks or [])  # e.g. LslOutlets: publish(t, out, sent, state, haptic)
        self.timing = LoopTiming(self.period_s, deadlines=self.clock.realtime)
        self._e2e: list[float] = []
        self._events_logged = 0
        self._haptic_fault: str | None = None
        self._haptic_safe = False  # the device held safe this tick (supervisor or its fault)
        self._inputs: list[OperatorInput] = []  # appended from any thread
        self._robot_valid = True  # the robot's last reading was valid (a change is an input)
        # the newest orientation of a hand sample the supervisor followed (a pose-controlled
        # 3-D arm takes it with each command; None: the tracker gives none, or none yet)
        self._quat_wxyz: tuple[float, float, float, float] | None = None
        self._wd: Watchdog | None = None
        self._stop_requested = False
        self._terminate: str | None = None
        self.ticks = 0  # ticks run, full and coasted (the timing rows count the full ones)
        self.last_tick_s = float("nan")  # the session time of the last tick run
        self.counts = ChainCounts()  # samples read, clamped, rejected as gaps
        self._bind_clock(mapping)

    @property
    def mapping(self) -> PointMapping:
        return self._path.mapping

    @mapping.setter
    def mapping(self, mapping: PointMapping) -> None:
        self._path = efferent_path(mapping, self._path.arm, self.devices.robot)
        self._bind_clock(mapping)

    def _bind_clock(self, mapping: PointMapping) -> None:
        """A mapping that changes over the session (a blended assistance level,
        :mod:`teleoplab.mapping.blend`) reads the time of the tick being run."""
        bind = getattr(mapping, "bind_clock", None)
        if callable(bind):
            bind(lambda: self.last_tick_s)

    @property
    def arm(self) -> ArmControl:
        return self._path.arm

    @property
    def gripper_reading(self) -> GripperState:
        """The robot gripper's reading of the last tick (a protocol's ``on_tick`` logs it)."""
        return self._grip_state

    # -- operator inputs ---------------------------------------------------------------------
    def clutch(self, engaged: bool) -> None:
        """Press (True) or release the clutch; applied at the next tick."""
        self._inputs.append(("clutch", {"engaged": bool(engaged)}))

    def estop(self, reason: str = "operator") -> None:
        """Trigger the e-stop from any thread (operator button, watchdog)."""
        self._inputs.append(("estop", {"reason": str(reason)}))

    def reset_estop(self) -> None:
        self._inputs.append(("reset_estop", {}))

    def stop(self) -> None:
        """End the run after the current tick (a protocol that has finished its task)."""
        self._stop_requested = True

    def terminate(self, reason: str = "terminated") -> None:
        """End the run with the safe stop (the robot ramped to a stop, logged), from any
        thread or a signal handler (SIGTERM); :meth:`run` then raises
        :class:`~teleoplab.errors.SafeStopError` with ``reason``."""
        self._terminate = str(reason)

    # -- running -----------------------------------------------------------------------------
    def run(
        self,
        duration_s: float | None = None,
        *,
        tick_times_s: Iterable[float] | None = None,
        start_xy_m: tuple[float, ...] | None = None,
        start_s: float = 0.0,
    ) -> RunResult:
        """Run for ``duration_s`` (ticks at ``k * period_s`` from ``start_s`` on the session
        clock, which must be a whole number of periods), or exactly at ``tick_times_s`` (a
        replay runs the ticks its log recorded). The supervisor starts from ``start_xy_m`` or
        else from the robot's measured hand. Devices must be connected."""
        if (duration_s is None) == (tick_times_s is None):
            raise ConfigError("give either duration_s or tick_times_s")
        realtime = self.clock.realtime
        if realtime and duration_s is not None:  # room for every tick: no growth mid-run
            self.timing.reserve(int(duration_s / self.period_s) + 2)
        poll = True if self.rt_cpu is None else self.rt_cpu  # the loop's core polls (or every CPU)
        with realtime_process(self.rt_priority, poll_idle=poll) if realtime else nullcontext():
            # the watchdog first: a thread takes ms to start (its stack is locked in memory),
            # and started before the loop takes its core it runs on the others
            watchdog = self._wd = self._watchdog()
            fault = ""
            with pinned(self.rt_cpu) if realtime else nullcontext():
                try:
                    self._run(duration_s, tick_times_s, start_xy_m, float(start_s), watchdog)
                except _TickFailedError as failed:
                    fault = failed.reason
        result = RunResult(
            self.ticks,
            self.timing.summary(),
            np.asarray(self._e2e),
            list(self.safety.events),
            self.timing.rows.copy(),
            fault,
            self.log_lost,
        )
        if fault:
            raise SafeStopError(
                f"the session stopped safely at {self.last_tick_s:.3f} s (robot ramped to a "
                f"stop, haptic device safe) because {fault}",
                reason=fault,
                result=result,
            )
        return result

    def _run(
        self,
        duration_s: float | None,
        tick_times_s: Iterable[float] | None,
        start_xy_m: tuple[float, ...] | None,
        start_s: float,
        watchdog: Watchdog | None,
    ) -> None:
        self._start(start_xy_m, start_s)
        stages = self._horizon_stages() if self.clock.blocks else None
        try:
            self._run_chain(duration_s, tick_times_s, start_s, stages)
        except Exception as exc:  # any failure inside a tick ends in the safe stop
            terminated = isinstance(exc, _TerminatedError)
            reason = str(exc) if terminated else f"{type(exc).__name__}: {exc}"
            self._safe_stop(reason, "terminated" if terminated else "tick_failed")
            with contextlib.suppress(Exception):  # a lost log: the fault is raised anyway
                self._flush_events()
            raise _TickFailedError(reason) from exc
        finally:
            if watchdog is not None:
                watchdog.stop()
        self._flush_events()

    def _run_chain(
        self,
        duration_s: float | None,
        tick_times_s: Iterable[float] | None,
        start_s: float,
        stages: list[HasHorizon] | None,
    ) -> None:
        period = self.period_s
        if tick_times_s is not None and stages is not None:
            self._run_blocks(TickList(list(tick_times_s), period), stages)
        elif tick_times_s is not None:
            for t in tick_times_s:
                self._tick(float(t), self.clock.wait_until(float(t)))
                if self._stop_requested:
                    break
        else:
            assert duration_s is not None  # run() was given one of the two
            k0 = round(start_s / period)
            k_end = end_tick(start_s + float(duration_s), period)
            if stages is not None:
                self._run_blocks(TickGrid(k0, k_end, period), stages)
            else:
                self._run_ticks(k0, k_end)

    def _safe_stop(self, reason: str, kind: str) -> None:
        """After a failed tick: the supervisor's fail-safe ramp (:meth:`SafetySupervisor.
        fail_safe`), ticked on the same clock until the robot is still, with only the stages
        the stop needs (supervisor, arm, robot; the haptic device in its safe state); each is
        tried, so a failing one cannot keep the others from stopping. Logged where the log
        still takes it."""
        safety, period = self.safety, self.period_s
        t = self.last_tick_s if math.isfinite(self.last_tick_s) else 0.0
        safety.fail_safe(t, reason)
        safety.events.append((t, kind, {"reason": reason}))
        k0 = round(t / period) + 1
        for k in range(k0, k0 + math.ceil(safety.limits.stop_ramp_s / period) + 2):
            t = k * period
            if safety.still:
                break
            self.clock.wait_until(t)
            if self._wd is not None:
                self._wd.kick()
            out = safety.step(t, None, None)
            try:
                self._efferent(t, out)
            except Exception:
                break  # the robot itself fails: nothing left to command
            with contextlib.suppress(Exception):
                self._afferent(t, out)
            self.ticks += 1
            self.last_tick_s = t
            if self.recorder is not None:
                try:  # (the recorder binds its arm's writer: see _record)
                    self.recorder.robot(t, out, self._joint_sent, self._robot_state)  # type: ignore[arg-type]
                    self._flush_events()
                except Exception:
                    self.recorder = None  # the log is what failed: the robot still stops

    def _start(self, start_xy_m: tuple[float, ...] | None, start_s: float) -> None:
        self.clock.start(start_s)
        starting: list[DeviceProtocol | Sink] = [*self.devices.all(), *self.sinks]
        for device in starting:
            device.on_start(self.clock)
        if start_xy_m is None:
            state = self.devices.robot.read(start_s)
            if isinstance(state, CartesianState):
                start_xy_m = (state.x_m, state.y_m, state.z_m)
            else:
                start_xy_m = (state.x_m, state.y_m)
        self.safety.reset(start_xy_m, start_s)
        self.safety.events.append((start_s, "start", {"robot_xy_m": list(start_xy_m)}))

    def _watchdog(self) -> Watchdog | None:
        if not self.clock.realtime:
            return None
        return Watchdog(self.watchdog_s, lambda: self.estop("watchdog")).start()

    def _run_ticks(self, k: int, k_end: int) -> None:
        """The per-tick path (the wall clock's): every tick runs every stage. On the virtual
        clock the rows are gathered and written in blocks (``buffer_rows``: the same rows)."""
        rec = None if self.clock.realtime else self.recorder
        if rec is not None:
            rec.buffer_rows(True)
        try:
            self._tick_by_tick(k, k_end)
        finally:
            if rec is not None and self.recorder is rec:  # (not if the log was lost meanwhile)
                rec.buffer_rows(False)

    def _tick_by_tick(self, k: int, k_end: int) -> None:
        period = self.period_s
        while k < k_end and not self._stop_requested:
            lateness = self.clock.wait_until(k * period)
            if lateness >= period:  # fell behind: skip whole ticks to keep the schedule
                skip = int(lateness // period)
                k += skip
                self.timing.stall(lateness, skip)
                lateness -= skip * period
            self._tick(k * period, lateness)
            k += 1

    def _run_blocks(self, ticks: TickGrid | TickList, stages: list[HasHorizon]) -> None:
        """The virtual clock's path: a full tick at each event horizon of the tracker and the
        protocol; between them the supervisor alone may act, on the ticks it says
        (:meth:`_between`) (:mod:`.blocks`)."""
        rec = self.recorder
        robot = self.devices.robot  # (a Protocol check costs ~10 µs: once a run)
        coasting = robot if isinstance(robot, Coasting) else None
        others = [stage for stage in stages if stage is not self.safety]
        if rec is not None:
            rec.buffer_rows(True)
        try:
            i, n = 0, len(ticks)
            while i < n and not self._stop_requested:
                t = ticks.time(i)
                self.clock.wait_until(t)
                self._tick(t, 0.0)
                i += 1
                if self._stop_requested or self._inputs:
                    continue
                horizon = min([stage.horizon_s(t) for stage in others], default=math.inf)
                i = self._between(ticks, i, ticks.first_at(i, horizon), coasting)
        finally:
            if rec is not None:
                rec.buffer_rows(False)

    def _between(
        self, ticks: TickGrid | TickList, i: int, end: int, coasting: Coasting | None
    ) -> int:
        """The ticks from ``i`` to ``end`` (the next full tick), at which no stage but the
        supervisor acts: those it acts on (a speed-capped move, a timer) run the efferent
        chain alone (:meth:`_drive`); the others are coasted (:meth:`_coast`). Returns ``end``."""
        safety = self.safety
        t = ticks.time(i - 1)
        while i < end:
            j = min(ticks.first_at(i, safety.horizon_s(t)), end)
            if j > i:
                nxt = ticks.time(j) if j < len(ticks) else None
                self._coast(ticks.times(i, j), coasting, nxt)
                i = j
                t = ticks.time(i - 1)
            else:
                t = ticks.time(i)
                self._drive(t)
                i += 1
        return end

    def _horizon_stages(self) -> list[HasHorizon] | None:
        """The stages that bound a block, or None when the chain must tick one by one (a
        stage that cannot say when it acts next, the haptic chain, output sinks)."""
        if self.haptics is not None or self.sinks:
            return None
        return horizon_stages(self.devices.tracker, self.on_tick, self.safety)

    def _coast(
        self, times: list[float], coasting: Coasting | None, next_s: float | None = None
    ) -> None:
        """The ticks at ``times``, at which no stage acts: the supervisor holds its command,
        the robot advances under it (and on to ``next_s``, the tick after), the rows are
        logged as a block."""
        out = self.safety.coast(times[-1])
        rec = self.recorder
        if coasting is not None:
            states = coasting.coast(times, next_s)
            self._robot_state = states.last()
            if rec is not None:  # (a coasting robot is the planar arm: a JointCommand sent)
                rec.robot_block(times, out, self._joint_sent, states)  # type: ignore[arg-type]
        else:  # a robot that cannot coast is ticked (what the per-tick path does to it)
            for t in times:
                self._efferent(t, out)
                if rec is not None:  # (the recorder binds its arm's writer: see _record)
                    rec.robot(t, out, self._joint_sent, self._robot_state)  # type: ignore[arg-type]
        self.ticks += len(times)
        self.last_tick_s = times[-1]

    def _drive(self, t: float) -> None:
        """A tick at which only the supervisor acts (no sample, no protocol event): what a
        full tick does then, without the stages that have nothing to do and its timing row."""
        out = self.safety.step(t, None, None)
        self._efferent(t, out)
        if self.recorder is not None:  # (the recorder binds its arm's writer: see _record)
            self.recorder.robot(t, out, self._joint_sent, self._robot_state)  # type: ignore[arg-type]
        self._flush_events()
        self.ticks += 1
        self.last_tick_s = t

    def _tick(self, t: float, lateness: float) -> None:
        if self._terminate is not None:
            raise _TerminatedError(self._terminate)
        self.ticks += 1
        self.last_tick_s = t
        if self.clock.realtime and lateness > self.watchdog_s:
            self.estop("loop stalled")
        if self._wd is not None:
            self._wd.kick()
        pc = time.perf_counter
        s0 = pc()
        tracker = self.devices.tracker
        tracker.advance(t)
        sample = tracker.read(t)
        self._apply_operator_inputs(tracker, t)
        s1 = pc()
        mapped = self._map(sample)
        s2 = pc()
        out = self.safety.step(t, sample, mapped)
        quat = sample.quat_wxyz if sample is not None else None
        if quat is not None and out.state is _RUNNING and not out.rejected:
            self._quat_wxyz = quat  # the orientation of a sample the supervisor took
        s3 = pc()
        self._efferent(t, out)
        s4 = pc()
        if sample is not None:
            self._e2e.append(self.clock.now_s() - sample.t_s)
            self.counts.count(out)
        rendered = self._afferent(t, out)
        s5 = pc()
        if self.recorder is not None:
            try:
                self._record(t, sample, mapped, out, rendered)
            except LogLostError as lost:
                self._lose_log(t, lost)
        for sink in self.sinks:
            sink.publish(
                t, out, self._joint_sent, self._robot_state, self._haptic_sent if rendered else None
            )
        s6 = pc()
        row = self.timing.record(lateness, (s1 - s0, s2 - s1, s3 - s2, s4 - s3, s5 - s4, s6 - s5))
        if self.recorder is not None:
            self.recorder.timing(t, row)  # the log copies the row (no tuple of 8 floats)
            f0 = pc()
            try:
                if self.recorder.log.flush_if_due():  # after the commands: in the tick's slack
                    self.timing.flush_s += pc() - f0
            except LogLostError as lost:
                self._lose_log(t, lost)
        if self.on_tick is not None:
            self.on_tick(self, t)

    def _lose_log(self, t: float, lost: LogLostError) -> None:
        """The log process failed or died: by default the tick fails (the safe stop follows);
        with ``on_log_loss="continue"`` the run goes on unlogged, said loudly on stderr."""
        if self.on_log_loss == "stop":
            raise lost
        self.recorder = None
        self.log_lost = str(lost)
        self.safety.events.append((t, "log_lost", {"reason": self.log_lost}))
        print(
            f"WARNING: at {t:.3f} s {lost}. The session CONTINUES UNLOGGED "
            "(on_log_loss='continue').",
            file=sys.stderr,
            flush=True,
        )

    def _map(self, sample: HandSample | None) -> tuple[float, ...] | None:
        if sample is None or not sample.valid:
            return None
        if not (math.isfinite(sample.x_m) and math.isfinite(sample.y_m)):
            return None
        path = self._path
        if path.dims == 3:
            return path.mapping.transform_point(sample.x_m, sample.y_m, sample.z_m)
        return path.mapping.transform_point(sample.x_m, sample.y_m)

    def _efferent(self, t: float, out: SafetyOutput) -> None:
        robot = self.devices.robot
        robot.advance(t)
        state = self._robot_state = robot.read(t)
        if state.valid is not self._robot_valid:
            self._robot_valid = state.valid
            if not state.valid:  # an input, so that a replay re-delivers it at this tick
                why = robot.fault or ROBOT_LOST
                self._inputs.append(("device_fault", {"device": "robot", "reason": why}))
        path = self._path
        if path.dims == 3:
            cmd = path.arm.step(out.x_m, out.y_m, out.z_m)
            if self._quat_wxyz is not None:  # the hand's orientation, for a pose-controlled arm
                cmd = CartesianCommand(cmd.x_m, cmd.y_m, cmd.z_m, self._quat_wxyz)
            self._joint_sent = path.robot.command(cmd, t)
        else:
            self._joint_sent = path.robot.command(path.arm.step(out.x_m, out.y_m), t)

    def _afferent(self, t: float, out: SafetyOutput) -> bool:
        gripper, haptic = self.devices.gripper, self.devices.haptic
        if self.haptics is None or gripper is None or haptic is None:
            return False
        gripper.advance(t)
        haptic.advance(t)
        self._grip_state, self._dev_state = gripper.read(t), haptic.read(t)
        fault = haptic.fault
        if fault is not self._haptic_fault:
            self._haptic_fault_changed(t, fault)
        safe = self._haptic_safe = out.haptics_safe or fault is not None
        cmd, grip_cmd = self.haptics.step(t, self._dev_state, self._grip_state, safe)
        self._haptic_sent = haptic.command(cmd, t)
        self._grip_sent = gripper.command(grip_cmd, t)
        return True

    def _haptic_fault_changed(self, t: float, fault: str | None) -> None:
        """A haptic device that starts (or stops) holding itself safe: an event in the log,
        a warning for the operator; the chain sends the safe command meanwhile."""
        if fault != self._haptic_fault:
            kind = "haptic_fault" if fault is not None else "haptic_recovered"
            self.safety.events.append((t, kind, {"reason": fault or ""}))
            _log.warning("t=%.3f s: %s", t, fault or "the haptic device is healthy again")
        self._haptic_fault = fault

    def _record(
        self,
        t: float,
        sample: HandSample | None,
        mapped: tuple[float, ...] | None,
        out: SafetyOutput,
        rendered: bool,
    ) -> None:
        rec = self.recorder
        assert rec is not None
        if sample is not None:
            rec.hand(t, sample, mapped)
        # RuntimeRecorder.robot is typed for the planar arm; a recorder made for a Cartesian
        # session (dims 3, like this chain's) binds the Cartesian writer in its place
        rec.robot(t, out, self._joint_sent, self._robot_state)  # type: ignore[arg-type]
        if rendered and self.haptics is not None:
            rec.haptics(
                t,
                self._grip_state,
                self._grip_sent,
                self._dev_state,
                self._haptic_sent,
                self._haptic_safe,
                self.haptics.last_output,
            )
        self._flush_events()

    def _apply_operator_inputs(self, tracker: HandTrackerProtocol, t: float) -> None:
        """Inputs pressed since the last tick, and those a tracker delivers (a replay
        re-delivers the logged ones at their ticks); each is logged as an ``input`` event."""
        pending = tracker.operator_inputs(t)
        if self._inputs:
            n = len(self._inputs)
            pending = [*pending, *self._inputs[:n]]
            del self._inputs[:n]
        for kind, data in pending:
            OPERATOR_INPUTS[kind](self.safety, data)
            self.safety.events.append((t, "input", {"input": kind, **data}))

    def _flush_events(self) -> None:
        events = self.safety.events
        if len(events) == self._events_logged:  # the usual tick: nothing new
            return
        if self.recorder is not None:
            for t, kind, data in events[self._events_logged :]:
                self.recorder.log.event(t, kind, data)
        self._events_logged = len(events)


class _TickFailedError(Exception):
    """A tick raised; the robot has been stopped safely (``reason``)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class _TerminatedError(Exception):
    """:meth:`Runtime.terminate` was called: stop safely."""


_RUNNING = SafetyState.RUNNING

ROBOT_LOST = "the robot's state is invalid (stale: its link, driver or the robot stopped)"


OPERATOR_INPUTS: dict[str, Callable[[SafetySupervisor, dict[str, object]], None]] = {
    "clutch": lambda sup, d: sup.set_clutch(bool(d["engaged"])),
    "estop": lambda sup, d: sup.estop(str(d.get("reason", "operator"))),
    "reset_estop": lambda sup, d: sup.reset_estop(),
    "device_fault": lambda sup, d: sup.device_fault(str(d["device"]), str(d["reason"])),
}
"""Operator inputs a tracker can deliver (a replay re-delivers the logged ones)."""

__all__ = ["OPERATOR_INPUTS", "Devices", "RunResult", "Runtime", "Sink"]
