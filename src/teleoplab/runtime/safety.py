"""The safety supervisor between the motion mapping and the arm controller; on by default.

Per tick it turns the mapped target of the newest hand sample (robot shoulder frame for the
planar arm, table frame for the Cartesian one; m) into the robot hand command, and decides
whether the haptic device must be in its safe state. Points have two or three coordinates
(the arm controller's ``dims``); every rule is the same in both:

- **NaN and jump rejection**: a sample flagged invalid, non-finite, or whose target jumps more
  than ``jump_reject_m`` from the last accepted one is dropped (a marker swap or glitch).
  While the robot follows or holds, the last accepted sample stays the reference however old
  it is: a glitch that lasts longer than the dropout timeout is never taken as the new hand.
  After a hold the robot resumes only on a sample within ``jump_reject_m`` (0.10 m) of where
  it stopped. That tolerance suits a real hand: a hold lasts at most ``dropout_timeout_s``
  (100 ms), and natural 10-30 cm reaches take 0.4-0.8 s (Fitts 1954), a mean speed of at most
  0.75 m/s, so a hand that kept moving through the hold is at most ~7.5 cm from where it was.
- **Workspace clamp**: targets are moved onto the arm's reachable workspace.
- **Speed and step cap**: the command moves toward the target at most ``max_speed_m_s`` and at
  most ``max_step_m`` per tick.
- **Dropout**: with no accepted sample for ``late_after_s`` the supervisor HOLDs the last safe
  target (no extrapolation); after ``dropout_timeout_s`` (100 ms) it ramps the command's speed
  to zero over ``stop_ramp_s`` and puts the haptic device in its safe state (motor torque
  zero, platforms retracted), then STOPs. It resumes when the operator clutches (re-latch).
- **Clutch**: while engaged the command is held and hand motion ignored; on release the
  mapping's origin is re-latched (offset = command − mapped hand), so the robot does not jump.
- **Device fault**: a device the chain drives reports it lost its robot (:meth:`device_fault`,
  e.g. a ROS robot's joint states gone stale): ramp to a stop as after a dropout's timeout.
- **E-stop**: the operator or a watchdog (any thread) triggers it; the command freezes, the
  device goes safe, and only :meth:`reset_estop` followed by a clutch resumes.
- **Fail-safe** (:meth:`fail_safe`): when the chain itself fails (an exception in a tick, the
  session log lost) the runtime stops the robot the way a dropout does: no new target, the
  speed ramped to zero over ``stop_ramp_s``, the device safe, STOPPED; the run then ends.

For the virtual clock (:mod:`teleoplab.runtime.blocks`) the supervisor says how long its output
stays as it is without a new sample (:meth:`horizon_s`): forever once stopped, clutched or
e-stopped; while running or holding, once the command has reached the (clamped) target, until
a dropout timer runs out; never during a ramp, a speed-capped move or a pending input.
:meth:`coast` then stands for the ticks up to the horizon.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntEnum

from teleoplab.errors import ConfigError
from teleoplab.runtime.devices import HandSample

Point = tuple[float, ...]  # (x, y) or (x, y, z) [m]
Clamp = Callable[..., Point]
#: ``(t_s, kind, data)``: what the session log records as an event (data: JSON values)
SafetyEvent = tuple[float, str, dict[str, object]]


class SafetyState(IntEnum):
    RUNNING = 0
    HOLD = 1  # samples late: keep converging on the last safe target, take no new ones
    STOPPING = 2  # dropout timeout: ramping the command's speed to zero
    STOPPED = 3  # stopped after a dropout; waiting for the operator to clutch
    CLUTCHED = 4
    ESTOP = 5


# the states as module constants: an enum member looked up on its class costs ~90 ns, and
# a tick checks the state a dozen times
_RUNNING, _HOLD, _STOPPING = SafetyState.RUNNING, SafetyState.HOLD, SafetyState.STOPPING
_STOPPED, _CLUTCHED, _ESTOP = SafetyState.STOPPED, SafetyState.CLUTCHED, SafetyState.ESTOP
_FOLLOWING = (_RUNNING, _HOLD)  # taking new targets
_STILL = (_STOPPED, _CLUTCHED)
_SAFE = (_STOPPING, _STOPPED, _ESTOP)  # the haptic device in its safe state


@dataclass(frozen=True)
class SafetyLimits:
    """Every limit of the supervisor; defaults suit the PR2 arm driven at 1 kHz."""

    max_speed_m_s: float = 1.5
    max_step_m: float = 0.005
    jump_reject_m: float = 0.10
    late_after_s: float = 0.030  # 3.6 periods of a 120 Hz tracker
    dropout_timeout_s: float = 0.100
    stop_ramp_s: float = 0.200
    retract_force_n: float = 1.0

    def __post_init__(self) -> None:
        for name in (
            "max_speed_m_s",
            "max_step_m",
            "jump_reject_m",
            "late_after_s",
            "dropout_timeout_s",
            "stop_ramp_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"SafetyLimits.{name} must be finite and > 0, got {value!r}")
        if self.late_after_s > self.dropout_timeout_s:
            raise ConfigError("late_after_s must not exceed dropout_timeout_s")


@dataclass(slots=True)
class SafetyOutput:
    x_m: float
    y_m: float
    state: SafetyState
    haptics_safe: bool
    clamped: bool = False
    rejected: str = ""  # why this tick's sample was dropped ("invalid", "nan", "jump")
    z_m: float = 0.0  # Cartesian arms only


@dataclass
class SafetySupervisor:
    """See the module docstring. ``clamp(*point) -> point`` projects onto the workspace;
    ``dims``: 2 (planar arm) or 3 (Cartesian arm)."""

    limits: SafetyLimits = field(default_factory=SafetyLimits)
    clamp: Clamp | None = None
    events: list[SafetyEvent] = field(default_factory=list)
    dims: int = 2

    def __post_init__(self) -> None:
        if self.dims not in (2, 3):
            raise ConfigError(f"the supervisor works in 2 or 3 dimensions, got {self.dims}")
        self.reset((0.0,) * self.dims, 0.0)

    def reset(self, command_m: Point, now_s: float) -> None:
        """Start from the robot's current hand position, running, with no offset."""
        if len(command_m) != self.dims:
            raise ConfigError(f"start point {command_m} must have {self.dims} coordinates")
        self.cmd: Point = tuple(float(c) for c in command_m)
        self.target = self.cmd
        self.offset: Point = self._zero()
        self.state = _RUNNING
        self.velocity: Point = self._zero()
        self._last_accept_s = now_s
        self._last_mapped: Point | None = None  # last accepted mapped hand: jumps, re-latching
        self._clutch = False
        self._estop_request: str | None = None
        self._fault_request: dict[str, object] | None = None
        self._stop_from: tuple[float, Point] = (now_s, self._zero())
        self._prev_s = now_s

    def _zero(self) -> Point:
        return (0.0,) * self.dims

    # -- operator and watchdog inputs (safe to call from another thread) --------------------
    def estop(self, reason: str = "operator") -> None:
        self._estop_request = reason

    def device_fault(self, device: str, reason: str) -> None:
        """A device the chain drives stopped answering (a robot whose state went stale: its
        link, its driver or the robot itself gone): at the next tick the supervisor ramps to
        a stop as after a tracker dropout's timeout, and resumes when the operator clutches."""
        self._fault_request = {"device": str(device), "reason": str(reason)}

    def reset_estop(self) -> None:
        """Leave the e-stop; the robot stays still until the operator clutches."""
        if self.state is _ESTOP:
            self.state = _STOPPED

    def set_clutch(self, engaged: bool) -> None:
        self._clutch = bool(engaged)

    def fail_safe(self, now_s: float, reason: str) -> None:
        """The chain failed (an exception in a tick, the log lost): take no new target and
        ramp the command's speed to zero as after a dropout timeout (``stop_ramp_s``), the
        haptic device safe; a robot already still stays so. Runtime thread only."""
        self._clutch = False  # nothing re-latches: the run ends once stopped
        if self.state in (_RUNNING, _HOLD, _CLUTCHED):
            velocity = self.velocity if self.state is not _CLUTCHED else self._zero()
            self._stop_from = (now_s, velocity)
            self._transition(now_s, _STOPPING, "fault_stop", reason=reason)
        else:
            self.events.append((now_s, "fault", {"state": self.state.name, "reason": reason}))

    @property
    def still(self) -> bool:
        """The command no longer moves (stopped or e-stopped)."""
        return self.state is _STOPPED or self.state is _ESTOP

    # -- the tick -----------------------------------------------------------------------------
    def step(self, now_s: float, sample: HandSample | None, mapped: Point | None) -> SafetyOutput:
        """One tick: ``mapped`` is the mapping of ``sample`` (None when no new sample)."""
        dt = max(now_s - self._prev_s, 0.0)
        self._prev_s = now_s
        if self._estop_request is not None:
            self._enter_estop(now_s)
        if self._fault_request is not None:
            self._enter_fault(now_s)
        rejected = self._accept(now_s, sample, mapped) if sample is not None else ""
        clamped = False
        if self.state is _ESTOP or self._clutch_transition(now_s):
            self.velocity = self._zero()
        elif self.state in _FOLLOWING:
            self._check_dropout(now_s)
            clamped = self._follow(dt) if self.state is not _STOPPING else False
        if self.state is _STOPPING:
            self._ramp(now_s, dt)
        elif self.state in _STILL:
            self.velocity = self._zero()
        haptics_safe = self.state in _SAFE
        cmd = self.cmd
        z = cmd[2] if self.dims == 3 else 0.0
        return SafetyOutput(cmd[0], cmd[1], self.state, haptics_safe, clamped, rejected, z)

    # -- the virtual clock's blocks -------------------------------------------------------------
    def horizon_s(self, now_s: float) -> float:
        """After the tick at ``now_s``: the earliest time a tick without a sample may change the
        command or the state (:class:`teleoplab.runtime.blocks.HasHorizon`)."""
        state = self.state
        if self._estop_request is not None or self._fault_request is not None:
            return now_s
        if state is _ESTOP:
            return math.inf
        if self._clutch != (state is _CLUTCHED) or state is _STOPPING:
            return now_s
        if state in _STILL:
            return math.inf
        target = self.clamp(*self.target) if self.clamp is not None else self.target
        if target != self.cmd:  # still moving toward it under the speed and step caps
            return now_s
        timeout = self.limits.late_after_s if state is _RUNNING else self.limits.dropout_timeout_s
        return self._last_accept_s + timeout

    def coast(self, last_s: float) -> SafetyOutput:
        """Stand for the ticks up to ``last_s`` before :meth:`horizon_s`: what each of them
        would do (a zero step, velocity zero) and the output each would give."""
        self._prev_s = last_s
        state = self.state
        clamped = False
        if state in _FOLLOWING:
            self.cmd = _add(self.cmd, self._zero())  # the zero step, to the bit
            target = self.clamp(*self.target) if self.clamp is not None else self.target
            clamped = target != self.target
        self.velocity = self._zero()
        cmd = self.cmd
        z = cmd[2] if self.dims == 3 else 0.0
        return SafetyOutput(cmd[0], cmd[1], state, state in _SAFE, clamped, "", z)

    # -- pieces -------------------------------------------------------------------------------
    def _accept(self, now_s: float, sample: HandSample, mapped: Point | None) -> str:
        if not sample.valid:
            return self._reject(now_s, "invalid")
        if mapped is None or not _finite(mapped):
            return self._reject(now_s, "nan")
        # Jumps are judged on the mapped hand, independent of the clutch offset, against the
        # last accepted sample. While the robot follows (RUNNING, HOLD) that reference never
        # expires: after a hold the robot resumes only on a sample within jump_reject_m of
        # where it stopped, never on a glitch that outlasted the dropout timeout. Stopped,
        # clutched or e-stopped, a sample moves nothing, so after the timeout it is taken as
        # the hand a clutch re-latches onto.
        last = self._last_mapped
        judged = self.state in _FOLLOWING or (
            now_s - self._last_accept_s <= self.limits.dropout_timeout_s
        )
        if last is not None and judged and math.dist(mapped, last) > self.limits.jump_reject_m:
            return self._reject(now_s, "jump")
        target = _add(mapped, self.offset)
        self._last_mapped = mapped
        self._last_accept_s = now_s
        if self.state in _FOLLOWING:
            self.target = target
            if self.state is _HOLD:
                self._transition(now_s, _RUNNING, "resume")
        return ""

    def _reject(self, now_s: float, reason: str) -> str:
        self.events.append((now_s, "rejected_sample", {"reason": reason}))
        return reason

    def _check_dropout(self, now_s: float) -> None:
        silent_s = now_s - self._last_accept_s
        if silent_s > self.limits.dropout_timeout_s:
            self._stop_from = (now_s, self.velocity)
            self._transition(now_s, _STOPPING, "dropout_stop")
        elif silent_s > self.limits.late_after_s and self.state is _RUNNING:
            self._transition(now_s, _HOLD, "dropout_hold")

    def _follow(self, dt: float) -> bool:
        target = self.clamp(*self.target) if self.clamp is not None else self.target
        clamped = target != self.target
        self._move_toward(target, dt)
        return clamped

    def _move_toward(self, target: Point, dt: float) -> None:
        if self.dims == 2:  # the planar arm's 1 kHz path, unrolled: half the time of the loop
            self._move_toward_2d(target, dt)
            return
        cmd = self.cmd
        d = tuple(t - c for t, c in zip(target, cmd, strict=True))
        dist = math.hypot(*d)
        reach = min(self.limits.max_speed_m_s * dt, self.limits.max_step_m)
        if dist > reach:
            d = tuple(di * reach / dist for di in d)
        self.cmd = tuple(c + di for c, di in zip(cmd, d, strict=True))
        self.velocity = tuple(di / dt for di in d) if dt > 0 else self._zero()

    def _move_toward_2d(self, target: Point, dt: float) -> None:
        (tx, ty), (cx, cy) = target, self.cmd
        dx, dy = tx - cx, ty - cy
        dist = math.hypot(dx, dy)
        reach = min(self.limits.max_speed_m_s * dt, self.limits.max_step_m)
        if dist > reach:
            dx, dy = dx * reach / dist, dy * reach / dist
        self.cmd = (cx + dx, cy + dy)
        self.velocity = (dx / dt, dy / dt) if dt > 0 else (0.0, 0.0)

    def _ramp(self, now_s: float, dt: float) -> None:
        """Speed falls linearly from its value at the timeout to zero over ``stop_ramp_s``."""
        t0, v0 = self._stop_from
        scale = max(0.0, 1.0 - (now_s - t0) / self.limits.stop_ramp_s)
        self.velocity = tuple(v * scale for v in v0)
        point = tuple(c + v * dt for c, v in zip(self.cmd, self.velocity, strict=True))
        self.cmd = self.clamp(*point) if self.clamp is not None else point
        if scale == 0.0:
            self._transition(now_s, _STOPPED, "stopped")

    def _clutch_transition(self, now_s: float) -> bool:
        """Handle clutch press/release; True while the clutch holds the command."""
        if self._clutch and self.state is not _CLUTCHED:
            self._transition(now_s, _CLUTCHED, "clutch", engaged=True)
        elif not self._clutch and self.state is _CLUTCHED:
            self._relatch(now_s)
        return self.state is _CLUTCHED

    def _relatch(self, now_s: float) -> None:
        mapped = self._last_mapped
        if mapped is None or now_s - self._last_accept_s > self.limits.late_after_s:
            return  # no fresh hand position to latch onto: stay clutched
        self.offset = tuple(c - m for c, m in zip(self.cmd, mapped, strict=True))
        self.target = self.cmd
        self._transition(now_s, _RUNNING, "clutch", engaged=False, offset_m=list(self.offset))

    def _enter_estop(self, now_s: float) -> None:
        reason, self._estop_request = self._estop_request, None
        if self.state is not _ESTOP:
            self._transition(now_s, _ESTOP, "estop", reason=reason)

    def _enter_fault(self, now_s: float) -> None:
        data, self._fault_request = self._fault_request or {}, None
        if self.state in _FOLLOWING or self.state is _CLUTCHED:
            self._stop_from = (now_s, self.velocity)
            self._transition(now_s, _STOPPING, "device_fault_stop", **data)
        else:  # already stopping, stopped or e-stopped: recorded, nothing to change
            self.events.append((now_s, "device_fault", data))

    def _transition(self, now_s: float, state: SafetyState, kind: str, **data: object) -> None:
        self.events.append((now_s, kind, {"from": self.state.name, "to": state.name, **data}))
        self.state = state


def _finite(point: Point) -> bool:
    if len(point) == 2:  # the planar arm's, once a sample: unrolled (a generator costs ~1 µs)
        return math.isfinite(point[0]) and math.isfinite(point[1])
    return all(math.isfinite(c) for c in point)


def _add(a: Point, b: Point) -> Point:
    if len(a) == 2 == len(b):
        return (a[0] + b[0], a[1] + b[1])
    return tuple(x + y for x, y in zip(a, b, strict=True))


__all__ = ["SafetyEvent", "SafetyLimits", "SafetyOutput", "SafetyState", "SafetySupervisor"]
