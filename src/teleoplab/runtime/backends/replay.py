"""``replay`` backends: a recorded session log played back as the devices' inputs.

Every input of the original run (hand samples, operator inputs, gripper sensors, device
encoder) was logged at the tick that read it; played back at the same ticks through the same
software chain, it must produce the same commands bit for bit (``teleoplab replay``). A real
recording (imported from C3D or XDF into a session log with a ``hand`` stream) drives the
simulated robot the same way.

A Cartesian (3-D) session replays on :class:`ReplayCartesianArm`: the log's measured hand
(``robot_hand``) as the arm's reading, and the servo box of its ``arm`` metadata limiting the
commands as the arm did; its hand stream's ``z_m`` reaches the tracker's samples. A hand
stream with ``qw, qx, qy, qz`` (an oriented tracker's session, a recording with a rigid body)
replays the orientation as ``quat_wxyz``; a log without them (every log before issue 17)
replays position only, as it was recorded.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from teleoplab.errors import FileFormatError, InputError
from teleoplab.io.sessionlog import Session, Stream, read_session
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.limits import clip_gripper, clip_haptic, quantised
from teleoplab.runtime.cartesian import CartesianController, clip_to_box
from teleoplab.runtime.devices import (
    CartesianCommand,
    CartesianState,
    DeviceState,
    Gripper,
    GripperCommand,
    GripperState,
    HandSample,
    HandTracker,
    HapticCommand,
    HapticDevice,
    OperatorInput,
    RobotArm,
    safe_haptic_command,
)
from teleoplab.runtime.orientation import QUAT_FIELDS, Quaternion
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.session_config import JSONObject
from teleoplab.validation import FloatArray

#: The option of every replay backend: the log to play (shared by a session's replay devices).
LOG_OPTION = Option(
    "log",
    (str, Path, Session),
    None,
    "the session log to play (a path, or a Session; one given to any replay device of the "
    "session serves them all)",
)
_SHARED_KEY = "replay_session"


def _spec(summary: str, *options: Option) -> BackendSpec:
    return BackendSpec(
        summary, options=(LOG_OPTION, *options), needs=("session_log",), deterministic=True
    )


def session_from(context: BackendContext, log: str | Path | Session | None) -> Session:
    """The session to replay: given, or shared by all replay devices of this run."""
    if isinstance(log, Session):
        context.shared[_SHARED_KEY] = log
    elif log is not None:
        context.shared[_SHARED_KEY] = read_session(log)
    session = context.shared.get(_SHARED_KEY)
    if not isinstance(session, Session):
        raise InputError("a replay backend needs log=PATH (the session log to play)")
    return session


def _stream(session: Session, name: str) -> Stream:
    try:
        return session.streams[name]
    except KeyError:
        raise InputError(
            f"the session log has no {name!r} stream to replay (streams: {sorted(session.streams)})"
        ) from None


class _Rows:
    """Cursor over a stream's rows by tick time: the newest row at or before ``now_s``."""

    def __init__(self, stream: Stream) -> None:
        self.t_s = stream.t_s
        self.values = stream.values
        self.fields = stream.fields
        self.i = -1

    def latest(self, now_s: float) -> FloatArray | None:
        n = len(self.t_s)
        while self.i + 1 < n and self.t_s[self.i + 1] <= now_s:
            self.i += 1
        return self._row(self.i) if self.i >= 0 else None

    def new(self, now_s: float) -> FloatArray | None:
        """The next row if it is due by ``now_s`` (each row is delivered once)."""
        if self.i + 1 < len(self.t_s) and self.t_s[self.i + 1] <= now_s:
            self.i += 1
            return self._row(self.i)
        return None

    def _row(self, i: int) -> FloatArray:
        row: FloatArray = self.values[i]
        return row


class ReplayHandTracker(HandTracker):
    """Plays the ``hand`` stream (x_m, y_m[, z_m, valid, source_t_s]) and the logged operator
    inputs (clutch, e-stop). A stream without ``source_t_s`` uses the row time; one without
    ``z_m`` (a planar session, a 2-D recording) gives samples at ``z_m`` 0."""

    SPEC = _spec(
        "a session log's hand stream and operator inputs (clutch, e-stop) played back at the "
        "ticks that read them; a real recording imported into a log drives the robot the same way",
        Option("stream", str, "hand", "the stream to play (fields x_m, y_m[, z_m, valid, ...])"),
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        log: str | Path | Session | None = None,
        stream: str = "hand",
    ) -> None:
        super().__init__()
        self.session = session_from(context, log)
        hand = _stream(self.session, stream)
        self._rows = _Rows(hand)
        f = hand.fields
        self._ix, self._iy = f.index("x_m"), f.index("y_m")
        self._iz = f.index("z_m") if "z_m" in f else None
        self._dims = 2 if self._iz is None else 3
        self._ivalid = f.index("valid") if "valid" in f else None
        self._isrc = f.index("source_t_s") if "source_t_s" in f else None
        self._iquat = [f.index(q) for q in QUAT_FIELDS] if set(QUAT_FIELDS) <= set(f) else None
        inputs = [e for e in self.session.events if e.kind == "input"]
        self._inputs = [(e.t_s, e.data["input"], _input_data(e.data)) for e in inputs]
        self._next_input = 0

    @property
    def dims(self) -> int:
        """3 for a stream with ``z_m`` (a Cartesian session's, a 3-D recording), else 2."""
        return self._dims

    @property
    def oriented(self) -> bool:
        """True for a hand stream with an orientation (``qw, qx, qy, qz``)."""
        return self._iquat is not None

    @property
    def end_s(self) -> float:
        return float(self._rows.t_s[-1]) if len(self._rows.t_s) else 0.0

    def horizon_s(self, now_s: float) -> float:
        """The next logged row's or operator input's tick (teleoplab.runtime.blocks)."""
        rows, i = self._rows.t_s, self._rows.i + 1
        h = float(rows[i]) if i < len(rows) else float("inf")
        if self._next_input < len(self._inputs):
            h = min(h, self._inputs[self._next_input][0])
        return h

    def read(self, now_s: float) -> HandSample | None:
        self._require_connected()
        row = self._rows.new(now_s)
        if row is None:
            return None
        row_t = float(self._rows.t_s[self._rows.i])
        t = float(row[self._isrc]) if self._isrc is not None else row_t
        valid = bool(row[self._ivalid]) if self._ivalid is not None else True
        z = float(row[self._iz]) if self._iz is not None else 0.0
        return HandSample(t, float(row[self._ix]), float(row[self._iy]), valid, z, self._quat(row))

    def _quat(self, row: FloatArray) -> Quaternion | None:
        """The logged orientation exactly as logged (a replay is bit for bit), None where the
        sample had none (NaN) or the log has no orientation."""
        if self._iquat is None:
            return None
        w, x, y, z = (float(row[i]) for i in self._iquat)
        return (w, x, y, z) if math.isfinite(w + x + y + z) else None

    def operator_inputs(self, now_s: float) -> list[OperatorInput]:
        out: list[OperatorInput] = []
        while self._next_input < len(self._inputs) and self._inputs[self._next_input][0] <= now_s:
            _, kind, data = self._inputs[self._next_input]
            out.append((kind, data))
            self._next_input += 1
        return out


def _input_data(data: JSONObject) -> dict[str, object]:
    return {k: v for k, v in data.items() if k != "input"}


class ReplayCartesianArm(RobotArm[CartesianCommand, CartesianState]):
    """A Cartesian session's arm played back: reads the logged ``robot_hand`` (x_m, y_m, z_m,
    valid) at the tick that measured it; commands are clipped to the servo box the log's
    ``arm`` metadata records (:meth:`CartesianController.to_dict`), as the arm clipped them."""

    SPEC = _spec(
        "a Cartesian session's arm played back: its logged hand, commands clipped to the servo "
        "box the log records (a planar session replays on the sim arm)"
    )
    dims = 3

    def __init__(self, context: BackendContext, *, log: str | Path | Session | None = None) -> None:
        super().__init__()
        session = session_from(context, log)
        arm = session.metadata.get("arm")
        if arm is None:
            raise FileFormatError(
                "the session log has no 'arm' metadata (the Cartesian arm's servo box); it was "
                "not written by a Cartesian runtime session, or by a teleoplab too old to say"
            )
        self.workspace = CartesianController.from_dict(arm).workspace
        hand = _stream(session, "robot_hand")
        missing = {"x_m", "y_m", "z_m", "valid"} - set(hand.fields)
        if missing:
            raise FileFormatError(
                f"the robot_hand stream lacks {sorted(missing)}: not a Cartesian session's"
            )
        self._rows = _Rows(hand)
        self._cols = [hand.fields.index(f) for f in ("x_m", "y_m", "z_m", "valid")]

    def controller(self) -> CartesianController:
        return CartesianController(self.workspace)

    def read(self, now_s: float) -> CartesianState:
        self._require_connected()
        row = self._rows.latest(now_s)
        if row is None:
            raise InputError(f"the replayed log has no robot hand at {now_s} s")
        x, y, z, valid = (float(row[i]) for i in self._cols)
        return CartesianState(now_s, x, y, z, bool(valid))

    def command(self, cmd: CartesianCommand, now_s: float) -> CartesianCommand:
        self._require_connected()
        return CartesianCommand(*clip_to_box(self.workspace, cmd.x_m, cmd.y_m, cmd.z_m))


class ReplayGripper(Gripper):
    """Plays ``gripper_state`` and ``pressure``; commands are limited like the sim gripper's."""

    SPEC = _spec(
        "a session log's gripper state and pressure frames played back; commands limited "
        "like the sim gripper's"
    )

    def __init__(self, context: BackendContext, *, log: str | Path | Session | None = None) -> None:
        super().__init__()
        session = session_from(context, log)
        self._rows = _Rows(_stream(session, "gripper_state"))
        self._pressure = _Rows(_stream(session, "pressure"))

    def read(self, now_s: float) -> GripperState:
        self._require_connected()
        row = self._rows.latest(now_s)
        frame = self._pressure.latest(now_s)
        if row is None:
            raise InputError(f"the replayed log has no gripper state at {now_s} s")
        zeros = np.zeros(22)
        left, right, stamp = (
            (frame[1:23], frame[23:45], float(frame[0]))
            if frame is not None
            else (zeros, zeros, float("nan"))
        )
        return GripperState(
            now_s,
            float(row[0]),
            float(row[1]),
            left.copy(),
            right.copy(),
            stamp,
            row[4:13].reshape(3, 3).copy(),
            float(row[2]),
            bool(row[3]),
        )

    def command(self, cmd: GripperCommand, now_s: float) -> GripperCommand:
        self._require_connected()
        self.last_command = clip_gripper(cmd)
        return self.last_command

    def _close(self) -> None:
        self.last_command = GripperCommand(self.last_command.setpoint_m, 0.0)


class ReplayHapticDevice(HapticDevice):
    """Plays ``device_state``; commands are limited like the simulated device's. A session
    recorded with the ``serial`` device replays its faults (the ``haptic_fault`` /
    ``haptic_recovered`` events, from the tick that read them) and its wire's quantisation."""

    SPEC = _spec(
        "a session log's device encoder played back; commands limited like the sim device's"
    )

    def __init__(self, context: BackendContext, *, log: str | Path | Session | None = None) -> None:
        super().__init__()
        session = session_from(context, log)
        self._rows = _Rows(_stream(session, "device_state"))
        self._faults = [
            (t, str(data.get("reason", "")) if kind == "haptic_fault" else None)
            for t, kind, data in session.events
            if kind in ("haptic_fault", "haptic_recovered")
        ]
        self._fault: str | None = None
        backend = session.metadata.get("configuration", {}).get("haptic")
        self._wire = backend == "serial"

    @property
    def fault(self) -> str | None:
        return self._fault

    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        while self._faults and self._faults[0][0] <= now_s:
            self._fault = self._faults.pop(0)[1]
        row = self._rows.latest(now_s)
        if row is None:
            raise InputError(f"the replayed log has no device state at {now_s} s")
        return DeviceState(now_s, int(row[0]), bool(row[1]))

    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        self._require_connected()
        sent = clip_haptic(cmd)
        self.last_command = quantised(sent) if self._wire else sent
        return self.last_command

    def _close(self) -> None:
        self.last_command = safe_haptic_command()


__all__ = [
    "LOG_OPTION",
    "ReplayCartesianArm",
    "ReplayGripper",
    "ReplayHandTracker",
    "ReplayHapticDevice",
    "session_from",
]
