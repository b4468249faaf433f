"""The streams a runtime session writes to its session log (docs/session-log.md).

Inputs (``hand``, ``robot_state``, ``gripper_state``, ``device_state``) are logged at the tick
that read them, so a replay can deliver each at the same tick; commands (``robot_command``,
``gripper_command``, ``haptic_command``) are logged as actually sent, so a replay can compare
them bit for bit.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import replace
from itertools import chain
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec
from teleoplab.runtime.blocks import ArmStates
from teleoplab.runtime.devices import (
    ArmState,
    CartesianCommand,
    CartesianState,
    DeviceState,
    GripperCommand,
    GripperState,
    HandSample,
    HapticCommand,
    JointCommand,
)
from teleoplab.runtime.orientation import QUAT_FIELDS
from teleoplab.runtime.safety import SafetyOutput
from teleoplab.runtime.timing import STAGES

if TYPE_CHECKING:
    from teleoplab.haptics import HapticOutput
    from teleoplab.runtime.log_process import ProcessLog


ArmCommand = JointCommand | CartesianCommand
_Sink = Callable[[float, Sequence[float]], None]  # where one stream's row of a tick goes
ArmReading = ArmState | CartesianState


def _command_row(out: SafetyOutput, sent: ArmCommand) -> tuple[float, ...]:
    """A ``robot_command`` row, as :meth:`RuntimeRecorder.robot` writes it."""
    if isinstance(sent, JointCommand):
        return (out.x_m, out.y_m, sent.q0_rad, sent.q1_rad, float(out.state), float(out.clamped))
    return (sent.x_m, sent.y_m, sent.z_m, float(out.state), float(out.clamped))


def state_row(state: ArmReading) -> tuple[float, ...]:
    """A ``robot_hand`` row, as :meth:`RuntimeRecorder.robot` writes it."""
    if isinstance(state, ArmState):
        return (state.x_m, state.y_m, state.q0_rad, state.q1_rad, float(state.valid))
    return (state.x_m, state.y_m, state.z_m, float(state.valid))


_NO_QUAT = (float("nan"),) * 4


def runtime_streams(
    rate_hz: float, tracker_rate_hz: float, dims: int = 2, *, oriented: bool = False
) -> list[StreamSpec]:
    """The streams of a session whose arm is planar (``dims`` 2) or Cartesian (3); with
    ``oriented`` (the tracker gives the hand's orientation) the ``hand`` stream ends in
    :data:`QUAT_FIELDS`, the orientation in the hand's frame (NaN for a sample without one)."""
    arm_streams = _planar_streams if dims == 2 else _cartesian_streams
    streams = [*arm_streams(rate_hz, tracker_rate_hz), *_haptic_streams(rate_hz)]
    if oriented:
        hand = streams[0]
        streams[0] = replace(
            hand,
            fields=(*hand.fields, *QUAT_FIELDS),
            units=(*hand.units, *("1",) * len(QUAT_FIELDS)),
            description=hand.description + "; qw, qx, qy, qz: the hand's orientation in its "
            "frame, a unit quaternion scalar first (w, x, y, z), NaN when the sample had none",
        )
    return streams


def _hand_row2(s: HandSample, mapped: tuple[float, ...] | None) -> tuple[float, ...]:
    mx, my = mapped if mapped is not None else (float("nan"), float("nan"))
    return (s.x_m, s.y_m, float(s.valid), s.t_s, mx, my)


def _hand_row3(s: HandSample, mapped: tuple[float, ...] | None) -> tuple[float, ...]:
    mx, my, mz = mapped if mapped is not None else (float("nan"),) * 3
    return (s.x_m, s.y_m, s.z_m, float(s.valid), s.t_s, mx, my, mz)


def _oriented(
    row: Callable[[HandSample, tuple[float, ...] | None], tuple[float, ...]],
) -> Callable[[HandSample, tuple[float, ...] | None], tuple[float, ...]]:
    def with_quat(s: HandSample, mapped: tuple[float, ...] | None) -> tuple[float, ...]:
        return (*row(s, mapped), *(s.quat_wxyz or _NO_QUAT))

    return with_quat


def _planar_streams(rate_hz: float, tracker_rate_hz: float) -> list[StreamSpec]:
    sh, robot_sh = "shoulder", "robot_shoulder"
    return [
        StreamSpec(
            "hand",
            ("x_m", "y_m", "valid", "source_t_s", "mapped_x_m", "mapped_y_m"),
            ("m", "m", "1", "s", "m", "m"),
            sh,
            tracker_rate_hz,
            "hand samples as read (human frame), their measurement time, and the "
            "mapping's output (robot frame); logged at the tick that read them",
        ),
        StreamSpec(
            "robot_command",
            ("x_m", "y_m", "q0_rad", "q1_rad", "state", "clamped"),
            ("m", "m", "rad", "rad", "1", "1"),
            robot_sh,
            rate_hz,
            "safety-filtered hand command, the joint targets sent, supervisor state "
            "(0 running, 1 hold, 2 stopping, 3 stopped, 4 clutched, 5 e-stop)",
        ),
        StreamSpec(
            "robot_hand",
            ("x_m", "y_m", "q0_rad", "q1_rad", "valid"),
            ("m", "m", "rad", "rad", "1"),
            robot_sh,
            rate_hz,
            "measured arm",
        ),
    ]


def _cartesian_streams(rate_hz: float, tracker_rate_hz: float) -> list[StreamSpec]:
    return [
        StreamSpec(
            "hand",
            ("x_m", "y_m", "z_m", "valid", "source_t_s", "mapped_x_m", "mapped_y_m", "mapped_z_m"),
            ("m", "m", "m", "1", "s", "m", "m", "m"),
            "table",
            tracker_rate_hz,
            "hand samples as read, their measurement time, and the mapping's output; logged "
            "at the tick that read them",
        ),
        StreamSpec(
            "robot_command",
            ("x_m", "y_m", "z_m", "state", "clamped"),
            ("m", "m", "m", "1", "1"),
            "table",
            rate_hz,
            "safety-filtered hand command sent to the Cartesian servos, supervisor state "
            "(0 running, 1 hold, 2 stopping, 3 stopped, 4 clutched, 5 e-stop)",
        ),
        StreamSpec(
            "robot_hand",
            ("x_m", "y_m", "z_m", "valid"),
            ("m", "m", "m", "1"),
            "table",
            rate_hz,
            "measured hand",
        ),
    ]


def _haptic_streams(rate_hz: float) -> list[StreamSpec]:
    return [
        StreamSpec(
            "gripper_state",
            ("aperture_m", "velocity_m_s", "effort_n", "valid", *_ACCEL_FIELDS),
            ("m", "m/s", "N", "1", *("m/s^2",) * 9),
            "",
            rate_hz,
            "robot gripper aperture, rate, jaw effort and the wrist accelerometer's "
            "three 3 kHz samples of the tick (a0 oldest)",
        ),
        StreamSpec(
            "pressure",
            ("stamp_s", *(f"{side}{i:02d}_n" for side in "lr" for i in range(22))),
            ("s", *("N",) * 44),
            "",
            24.4,
            "fingertip pressure frames (22 cells per finger) when a new one came",
        ),
        StreamSpec(
            "gripper_command",
            ("setpoint_m", "effort_n"),
            ("m", "N"),
            "",
            rate_hz,
            "aperture set point and effort sent to the robot gripper",
        ),
        StreamSpec(
            "device_state",
            ("encoder_counts", "valid"),
            ("1", "1"),
            "",
            rate_hz,
            "haptic device encoder (4400 counts per revolution)",
        ),
        StreamSpec(
            "haptic_command",
            ("torque_nm", "thumb_n", "index_n", "safe"),
            ("N m", "N", "N", "1"),
            "",
            rate_hz,
            "motor torque and coil forces sent (negative force retracts the platform)",
        ),
        StreamSpec(
            "renderer",
            tuple(_renderer_fields()),
            tuple(unit_of(f) for f in _renderer_fields()),
            "",
            rate_hz,
            "HapticRenderer output: sent, rendered (even when off) and internal state",
        ),
        StreamSpec(
            "timing",
            ("lateness_s", "tick_s", *(f"{s}_s" for s in STAGES)),
            "s",
            "",
            rate_hz,
            "per tick: start lateness after the deadline, work time, stages",
        ),
    ]


_BUFFER_ROWS = 4096  # rows of a stream gathered before a block write, in the virtual clock's runs

_ACCEL_FIELDS = tuple(f"a{k}_{axis}_m_s2" for k in range(3) for axis in "xyz")


#: unit suffixes of field names (docs/DEVELOPING.md), longest first
_SUFFIX_UNITS = (
    ("_n_per_m", "N/m"),
    ("_m_s2", "m/s^2"),
    ("_m_s", "m/s"),
    ("_nm", "N m"),
    ("_rad", "rad"),
    ("_m", "m"),
    ("_n", "N"),
    ("_s", "s"),
    ("_j", "J"),
)


def unit_of(field: str) -> str:
    """A field's unit from its name's suffix; flags, counts and ratios are ``"1"``."""
    for suffix, unit in _SUFFIX_UNITS:
        if field.endswith(suffix):
            return unit
    return "1"


def _renderer_fields() -> list[str]:
    from teleoplab.haptics import HapticOutput

    return [name for name in HapticOutput.scalar_fields() if name != "t_s"]


class RuntimeRecorder:
    """Writes one tick's data; stream names are fixed by :func:`runtime_streams`."""

    def __init__(
        self,
        log: SessionLogWriter | ProcessLog,
        rate_hz: float,
        tracker_rate_hz: float,
        dims: int = 2,
        *,
        oriented: bool = False,
    ) -> None:
        self.log = log
        for spec in runtime_streams(rate_hz, tracker_rate_hz, dims, oriented=oriented):
            log.add_stream(spec)
        self._last_stamp = float("nan")
        self._buffering = False  # the virtual clock's runs: rows gathered in arrays
        self._dims = dims
        width = {s.name: len(s.fields) for s in runtime_streams(1.0, 1.0, dims, oriented=oriented)}
        self._hand, self._command, self._state, self._timing = (
            _Rows(log, name, width[name])
            for name in ("hand", "robot_command", "robot_hand", "timing")
        )
        haptic_streams = (  # the haptic chain's every-tick streams
            "gripper_state",
            "gripper_command",
            "device_state",
            "haptic_command",
            "renderer",
        )
        self._haptic_rows = tuple(_Rows(log, name, width[name]) for name in haptic_streams)
        self._haptic_direct: tuple[_Sink, ...] = tuple(
            functools.partial(log.write, name) for name in haptic_streams
        )
        self._haptic_sinks = self._haptic_direct
        # bound once: the tick writes without asking which arm or tracker it has
        row = _hand_row2 if dims == 2 else _hand_row3
        self._hand_row = _oriented(row) if oriented else row
        if dims == 3:
            self.robot = self._robot3  # type: ignore[method-assign,assignment]

    def hand(self, t_s: float, s: HandSample, mapped: tuple[float, ...] | None) -> None:
        self.log.write("hand", t_s, self._hand_row(s, mapped))

    def _robot3(
        self, t_s: float, out: SafetyOutput, sent: CartesianCommand, state: CartesianState
    ) -> None:
        """Cartesian arm (the table frame)."""
        w = self.log.write
        w(
            "robot_command",
            t_s,
            (sent.x_m, sent.y_m, sent.z_m, float(out.state), float(out.clamped)),
        )
        w("robot_hand", t_s, (state.x_m, state.y_m, state.z_m, float(state.valid)))

    def robot(self, t_s: float, out: SafetyOutput, sent: JointCommand, state: ArmState) -> None:
        """Planar arm: the joint targets sent and the measured arm."""
        w = self.log.write
        w(
            "robot_command",
            t_s,
            (out.x_m, out.y_m, sent.q0_rad, sent.q1_rad, float(out.state), float(out.clamped)),
        )
        w(
            "robot_hand",
            t_s,
            (state.x_m, state.y_m, state.q0_rad, state.q1_rad, float(state.valid)),
        )

    # -- the virtual clock's blocks (teleoplab.runtime.blocks) ------------------------------
    def buffer_rows(self, on: bool) -> None:
        """While on, the ``hand``, robot, haptic-chain and ``timing`` rows of every tick, full
        or coasted, are gathered in arrays and written a few thousand at a time: the same rows,
        in fewer, larger writes (the virtual clock's runs; the 24.4 Hz ``pressure`` frames
        are written as they come)."""
        if on and not self._buffering:
            self._direct = (self.hand, self.robot, self.timing)
            self.hand = self._hand_to_buffer  # type: ignore[method-assign]
            self.robot = self._robot_to_buffer  # type: ignore[method-assign]
            self.timing = self._timing_to_buffer  # type: ignore[method-assign]
            self._haptic_sinks = tuple(rows.add for rows in self._haptic_rows)
        elif not on and self._buffering:
            self.flush_rows()
            self.hand, self.robot, self.timing = self._direct  # type: ignore[method-assign]
            self._haptic_sinks = self._haptic_direct
        self._buffering = on

    def robot_block(
        self, t_s: Sequence[float], out: SafetyOutput, sent: JointCommand, states: ArmStates
    ) -> None:
        """:meth:`robot` for ticks that all sent the same command (the coasted ticks) of a
        planar arm, as blocks of rows."""
        command, hand = self._command, self._state
        command.t_s.extend(t_s)
        command.values.extend(_command_row(out, sent) * len(t_s))
        hand.t_s.extend(t_s)
        hand.values.extend(chain.from_iterable(states.rows))  # robot_hand's fields, in order
        if not self._buffering or len(hand.t_s) >= _BUFFER_ROWS:
            command.flush()
            hand.flush()

    def _hand_to_buffer(self, t_s: float, s: HandSample, mapped: tuple[float, ...] | None) -> None:
        self._hand.add(t_s, self._hand_row(s, mapped))

    def _robot_to_buffer(
        self, t_s: float, out: SafetyOutput, sent: ArmCommand, state: ArmReading
    ) -> None:
        self._command.add(t_s, _command_row(out, sent))
        self._state.add(t_s, state_row(state))

    def _timing_to_buffer(self, t_s: float, row: Sequence[float] | np.ndarray) -> None:
        self._timing.add(t_s, row.tolist() if isinstance(row, np.ndarray) else row)

    def flush_rows(self) -> None:
        """Write the gathered rows."""
        for rows in (self._hand, self._command, self._state, self._timing, *self._haptic_rows):
            rows.flush()

    def haptics(
        self,
        t_s: float,
        grip: GripperState,
        grip_sent: GripperCommand,
        dev: DeviceState,
        sent: HapticCommand,
        safe: bool,
        rendered: HapticOutput | None,
    ) -> None:
        # each every-tick stream's row goes to its sink: the log's write, or its gathered rows
        # while buffering (buffer_rows); the 24.4 Hz pressure frames always go to the log
        state, command, device, haptic, renderer = self._haptic_sinks
        state(
            t_s,
            (
                grip.aperture_m,
                grip.velocity_m_s,
                grip.effort_n,
                float(grip.valid),
                *grip.accel_m_s2.reshape(-1).tolist(),
            ),
        )
        if grip.pressure_stamp_s != self._last_stamp:
            self._last_stamp = grip.pressure_stamp_s
            self.log.write(
                "pressure",
                t_s,
                (
                    grip.pressure_stamp_s,
                    *grip.pressure_left_n.tolist(),
                    *grip.pressure_right_n.tolist(),
                ),
            )
        command(t_s, (grip_sent.setpoint_m, grip_sent.effort_n))
        device(t_s, (float(dev.encoder_counts), float(dev.valid)))
        haptic(t_s, (sent.torque_nm, sent.thumb_n, sent.index_n, float(safe)))
        if rendered is not None:
            renderer(t_s, rendered.log_row())

    def timing(self, t_s: float, row: Sequence[float] | np.ndarray) -> None:
        self.log.write("timing", t_s, row)


class _Rows:
    """One stream's rows gathered as Python floats and written a few thousand at a time (a
    list's ``extend`` and one ``np.fromiter`` cost a fifth of a numpy row assignment)."""

    def __init__(self, log: SessionLogWriter | ProcessLog, name: str, width: int) -> None:
        self.log, self.name, self.width = log, name, width
        self.t_s: list[float] = []
        self.values: list[float] = []  # the rows, flat

    def add(self, t_s: float, row: Sequence[float]) -> None:
        self.t_s.append(t_s)
        self.values.extend(row)
        if len(self.t_s) >= _BUFFER_ROWS:
            self.flush()

    def flush(self) -> None:
        n = len(self.t_s)
        if n:
            t = np.fromiter(self.t_s, np.float64, n)
            values = np.fromiter(self.values, np.float64, n * self.width)
            self.log.write_block(self.name, t, values.reshape(n, self.width))
            self.t_s, self.values = [], []


__all__ = ["QUAT_FIELDS", "RuntimeRecorder", "runtime_streams", "state_row"]
