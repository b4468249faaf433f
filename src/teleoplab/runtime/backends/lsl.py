"""``lsl`` backends: a Lab Streaming Layer hand tracker and outlets for the robot and device.

Vicon, OptiTrack and Qualisys publish LSL streams; so can any lab tool. The tracker resolves
a stream by name, reads the newest sample each tick without blocking, and converts its
timestamp (corrected for the sender's clock offset by liblsl) to the session clock. The
outlets publish what the runtime commanded so LabRecorder can record it with the
operator's own streams. Traffic stays on loopback (:mod:`teleoplab.runtime.lsl_config`).

Channel layouts (double64; labels in each stream's ``desc/channels``, its frame in
``desc/frame``):

* hand (read): ``x_channel``, ``y_channel`` (default 0, 1), optionally ``z_channel`` (a 3-D
  mocap stream driving a Cartesian session, table frame) and ``valid_channel`` (default 2,
  0 = invalid), metres; and the hand's orientation when the stream has one: four channels
  labelled ``qw, qx, qy, qz`` in its ``desc/channels`` (found by label), or from
  ``quat_channel`` on (qw, then qx, qy, qz): a unit quaternion, scalar first, in the
  position's frame (a 6-DOF rigid body: ``x_m, y_m, z_m, qw, qx, qy, qz``);
* ``teleoplab_robot``, planar session (robot shoulder frame):
  ``cmd_x_m, cmd_y_m, q0_rad, q1_rad, x_m, y_m, safety_state`` (the safety-filtered hand
  command, the joint targets sent, the measured hand, the supervisor state);
* ``teleoplab_robot``, Cartesian session (table frame):
  ``cmd_x_m, cmd_y_m, cmd_z_m, x_m, y_m, z_m, safety_state`` (the servo target sent, the
  measured hand, the supervisor state) — the ``robot_command``/``robot_hand`` of the log;
* ``teleoplab_haptic``: ``torque_nm, thumb_n, index_n``.
"""

from __future__ import annotations

from types import ModuleType
from typing import TYPE_CHECKING, Any, ClassVar, cast

from teleoplab.errors import ConfigError, DeviceError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.devices import (
    ArmState,
    CartesianCommand,
    CartesianState,
    HandSample,
    HandTracker,
    HapticCommand,
    JointCommand,
)
from teleoplab.runtime.lsl_config import ensure_lsl_config
from teleoplab.runtime.orientation import QUAT_FIELDS, unit_quaternion
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.safety import SafetyOutput
from teleoplab.validation import FloatArray

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock


def _pylsl() -> ModuleType:
    """pylsl, configured for the loopback; it is untyped (no py.typed), so what it makes (an
    inlet, a StreamInfo) is Any here."""
    ensure_lsl_config()
    import pylsl

    module: ModuleType = pylsl
    return module


class LslHandTracker(HandTracker):
    """Hand samples from the LSL stream ``name``: channels ``x_channel``, ``y_channel`` in
    metres in the human shoulder frame (or, with ``z_channel``, x, y, z in the table frame for
    a Cartesian session), and optionally a validity channel (0 = invalid). Needs the wall
    clock (LSL timestamps are on the machine's monotonic clock)."""

    SPEC = BackendSpec(
        "a Lab Streaming Layer hand stream (Vicon, OptiTrack, Qualisys...): x, y and "
        "optionally z and validity channels, metres (needs pylsl)",
        options=(
            Option("name", str, "teleoplab_hand", "the LSL stream's name"),
            Option("resolve_timeout_s", float, 5.0, "how long to look for it", "s", gt=0.0),
            Option("x_channel", int, 0, "the channel of x", ge=0),
            Option("y_channel", int, 1, "the channel of y", ge=0),
            Option(
                "valid_channel",
                int,
                2,
                "the validity channel (0 = invalid; none: all valid)",
                ge=0,
                nullable=True,
            ),
            Option(
                "z_channel",
                int,
                None,
                "the channel of z: a 3-D hand in the table frame (none: a 2-D hand)",
                ge=0,
            ),
            Option(
                "quat_channel",
                int,
                None,
                "the channel of qw, with qx, qy, qz after it: the hand's orientation, a unit "
                "quaternion scalar first (none: the channels labelled qw, qx, qy, qz if the "
                "stream declares them, else position only)",
                ge=0,
            ),
        ),
        clock="wall",
        needs=("lsl_stream",),
    )

    def __init__(
        self,
        context: BackendContext,
        *,
        name: str = "teleoplab_hand",
        resolve_timeout_s: float = 5.0,
        x_channel: int = 0,
        y_channel: int = 1,
        valid_channel: int | None = 2,
        z_channel: int | None = None,
        quat_channel: int | None = None,
    ) -> None:
        super().__init__()
        self.name = name
        self.resolve_timeout_s = float(resolve_timeout_s)
        self.channels = (int(x_channel), int(y_channel))
        self.valid_channel = valid_channel
        self.z_channel = None if z_channel is None else int(z_channel)
        self.quat_channel = None if quat_channel is None else int(quat_channel)
        quat = (
            range(self.quat_channel, self.quat_channel + 4) if self.quat_channel is not None else ()
        )
        used = [*self.channels, *(c for c in (valid_channel, self.z_channel) if c is not None)]
        used += list(quat)
        if len(set(used)) != len(used) or min(used) < 0:
            raise ConfigError(f"LSL hand channels must be distinct and >= 0, got {used}")
        self._needed = max(used) + 1
        self._quat: tuple[int, int, int, int] | None = None  # qw, qx, qy, qz once open
        self._inlet: Any = None  # a pylsl.StreamInlet once open (pylsl is untyped)
        self._room = 0  # samples one pull may return: all the inlet holds
        self._origin = 0.0
        self._received = 0

    @property
    def dims(self) -> int:
        """3 with a z channel (a table-frame hand), else 2."""
        return 2 if self.z_channel is None else 3

    @property
    def received(self) -> int:
        return self._received

    @property
    def oriented(self) -> bool:
        """True once connected to a stream with an orientation (qw, qx, qy, qz)."""
        return self._quat is not None

    def _open(self) -> None:
        pylsl = _pylsl()
        found = pylsl.resolve_byprop("name", self.name, 1, self.resolve_timeout_s)
        if not found:
            raise DeviceError(
                f"no LSL stream named {self.name!r} within {self.resolve_timeout_s} s; is the "
                "tracker streaming (try: python -m teleoplab.runtime.lsl_source)?"
            )
        self._inlet = pylsl.StreamInlet(
            found[0], max_buflen=1, processing_flags=pylsl.proc_clocksync
        )
        self._inlet.open_stream(timeout=self.resolve_timeout_s)
        self.rate_hz = float(found[0].nominal_srate())
        count = int(found[0].channel_count())
        if count < self._needed:
            raise DeviceError(
                f"LSL stream {self.name!r} has {count} channels; the tracker reads channel "
                f"{self._needed - 1} (x {self.channels[0]}, y {self.channels[1]}, z "
                f"{self.z_channel}, valid {self.valid_channel})"
            )
        if self._inlet.np_dtype is None:
            raise DeviceError(f"LSL stream {self.name!r} carries strings, not coordinates")
        full = self._inlet.info(timeout=self.resolve_timeout_s)  # with its desc (labels)
        self._quat = self._orientation_channels(_labels(full), count)
        # One pull's room: all the inlet buffers (max_buflen 1: a second of samples, or 100 of
        # an irregular stream), so the newest sample is always in it.
        self._room = (int(self.rate_hz) if self.rate_hz > 0 else 100) + 16
        # Wait for data to flow, so the loop does not start into a dropout.
        _, stamp = self._inlet.pull_sample(timeout=self.resolve_timeout_s)
        if stamp is None:
            raise DeviceError(f"LSL stream {self.name!r} resolved but sent nothing")
        self._pull()  # the first pull is the dearest (ms): here, not in the loop's first tick

    def _orientation_channels(
        self, labels: list[str], count: int
    ) -> tuple[int, int, int, int] | None:
        """qw, qx, qy, qz's channels: ``quat_channel`` on (checked against the labels the
        stream declares), else those labelled so, else None (position only)."""
        names = QUAT_FIELDS
        if self.quat_channel is None:
            if not all(n in labels for n in names):
                return None
            iw, ix, iy, iz = (labels.index(n) for n in names)
            return iw, ix, iy, iz
        c = self.quat_channel
        declared = labels[c : c + 4]
        if len(labels) == count and declared != list(names):
            raise DeviceError(
                f"LSL stream {self.name!r}: quat_channel {c} points at channels labelled "
                f"{declared}, not qw, qx, qy, qz (its labels: {labels})"
            )
        return c, c + 1, c + 2, c + 3

    def _pull(self) -> tuple[FloatArray, FloatArray]:
        """What the inlet holds now, oldest first: ``(samples, channels)`` and timestamps.
        As numpy arrays sized to the inlet (pylsl's default pulls into 1024 rows and converts
        them to lists; pulling into a caller's array via ``dest_obj`` costs more still)."""
        chunk = self._inlet.pull_chunk(timeout=0.0, max_samples=self._room, as_numpy=True)
        return cast("tuple[FloatArray, FloatArray]", chunk)  # pylsl is untyped

    def _close(self) -> None:
        if self._inlet is not None:
            self._inlet.close_stream()
            self._inlet = None

    def on_start(self, clock: Clock) -> None:
        if not clock.realtime or clock.origin is None:
            raise DeviceError("the lsl tracker needs the wall clock (clock='wall')")
        self._origin = clock.origin

    def read(self, now_s: float) -> HandSample | None:
        self._require_connected()
        # a hand stream fills ~1 tick in 8: the count is one C call, an empty pull_chunk more
        if not self._inlet.samples_available():
            return None
        samples, stamps = self._pull()
        if not len(stamps):
            return None
        self._received += len(stamps)
        row = samples[-1]  # the newest; older ones in the same tick are superseded
        valid = self.valid_channel is None or bool(row[self.valid_channel])
        ix, iy = self.channels
        z = float(row[self.z_channel]) if self.z_channel is not None else 0.0
        t = float(stamps[-1]) - self._origin
        if self._quat is None:
            return HandSample(t, float(row[ix]), float(row[iy]), valid, z)
        quat = unit_quaternion(row[list(self._quat)])
        return HandSample(t, float(row[ix]), float(row[iy]), valid and quat is not None, z, quat)


def _labels(info: Any) -> list[str]:  # a pylsl.StreamInfo
    """The channel labels a stream declares in its ``desc/channels`` (empty if none)."""
    labels: list[str] = []
    channel = info.desc().child("channels").child("channel")
    while not channel.empty():
        labels.append(str(channel.child_value("label")).strip())
        channel = channel.next_sibling()
    return labels


class LslOutlets:
    """Publishes, every tick, the robot command and state (``teleoplab_robot``) and the haptic
    command (``teleoplab_haptic``), timestamped on the LSL clock. ``dims`` 2: the planar
    arm's layout (:attr:`ROBOT`); 3: a Cartesian arm's (:attr:`ROBOT_CARTESIAN`)."""

    ROBOT = ("cmd_x_m", "cmd_y_m", "q0_rad", "q1_rad", "x_m", "y_m", "safety_state")
    ROBOT_CARTESIAN = ("cmd_x_m", "cmd_y_m", "cmd_z_m", "x_m", "y_m", "z_m", "safety_state")
    HAPTIC = ("torque_nm", "thumb_n", "index_n")
    FRAMES: ClassVar[dict[int, str]] = {2: "robot_shoulder", 3: "table"}

    def __init__(self, rate_hz: float, prefix: str = "teleoplab", *, dims: int = 2) -> None:
        if dims not in self.FRAMES:
            raise ConfigError(
                f"the LSL outlets publish a planar (2) or Cartesian (3) arm, not {dims}"
            )
        pylsl = _pylsl()
        robot = self.ROBOT if dims == 2 else self.ROBOT_CARTESIAN
        frame = self.FRAMES[dims]
        self._robot = pylsl.StreamOutlet(
            self._info(pylsl, f"{prefix}_robot", robot, rate_hz, frame)
        )
        self._haptic = pylsl.StreamOutlet(
            self._info(pylsl, f"{prefix}_haptic", self.HAPTIC, rate_hz, "")
        )
        self._origin = pylsl.local_clock()
        self._dims = dims

    @staticmethod
    def _info(
        pylsl: ModuleType, name: str, channels: tuple[str, ...], rate_hz: float, frame: str
    ) -> Any:  # a pylsl.StreamInfo
        info = pylsl.StreamInfo(name, "teleoplab", len(channels), rate_hz, "double64", name)
        chans = info.desc().append_child("channels")
        for label in channels:
            chans.append_child("channel").append_child_value("label", label)
        if frame:
            info.desc().append_child_value("frame", frame)
        return info

    def on_start(self, clock: Clock) -> None:
        if clock.origin is not None:  # a simulated clock keeps the outlets' creation time
            self._origin = clock.origin

    def publish(
        self,
        t_s: float,
        out: SafetyOutput,
        sent: JointCommand | CartesianCommand,
        state: ArmState | CartesianState,
        haptic: HapticCommand | None,
    ) -> None:
        stamp = self._origin + t_s
        self._robot.push_sample(self._robot_row(out, sent, state), stamp)
        if haptic is not None:
            self._haptic.push_sample([haptic.torque_nm, haptic.thumb_n, haptic.index_n], stamp)

    def _robot_row(
        self,
        out: SafetyOutput,
        sent: JointCommand | CartesianCommand,
        state: ArmState | CartesianState,
    ) -> list[float]:
        if self._dims == 2 and isinstance(sent, JointCommand) and isinstance(state, ArmState):
            q0, q1 = sent.q0_rad, sent.q1_rad
            return [out.x_m, out.y_m, q0, q1, state.x_m, state.y_m, float(out.state)]
        if (
            self._dims == 3
            and isinstance(sent, CartesianCommand)
            and isinstance(state, CartesianState)
        ):
            cmd = [sent.x_m, sent.y_m, sent.z_m]
            return [*cmd, state.x_m, state.y_m, state.z_m, float(out.state)]
        raise DeviceError(
            f"the {self._dims}-D robot outlet cannot publish a {type(sent).__name__} and a "
            f"{type(state).__name__}"
        )


__all__ = ["LslHandTracker", "LslOutlets"]
