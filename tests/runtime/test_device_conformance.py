"""One conformance suite for every device backend (issue 14, item 6; docs/backends.md).

Parametrised over every backend the registry declares (built in, or an installed package's
``teleoplab.backends`` entry point): a new backend (ROS, serial) is checked as soon as it is
registered. Each is built from its spec's defaults plus what it says it ``needs`` from its
surroundings, which this suite provides: ``session_log`` (the runtime pick-and-place log of
``conftest.py``, a Cartesian session with gripper and device streams), ``lsl_stream`` (a
live stream on the loopback; skipped without pylsl or the loopback config),
``serial_device`` (the device emulator on a pseudo-terminal, MuJoCo device model behind it),
``ros1`` (a roscore, the PR2 twin and a mocap hand: ``ros1_world.py``; skipped without ROS,
a failure under CI=true), ``ros1_cartesian`` (a second twin, ``--robot pr2-arm``) and
``ros2`` (a robot, its gripper and a hand over DDS in another process: ``ros2_world.py``),
``ros2_cartesian`` (that robot's JT Cartesian topics and its box). A
backend that needs something this suite cannot provide is skipped, saying so. The last tests
break the contract on purpose, one way at a time, and show that the checks catch each breach.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from teleoplab.errors import DeviceError
from teleoplab.io.sessionlog import Session, read_session
from teleoplab.runtime.backend_spec import BackendSpec
from teleoplab.runtime.backends.limits import clip_haptic
from teleoplab.runtime.clock import Clock, SimClock, WallClock
from teleoplab.runtime.devices import (
    DEVICE_KINDS,
    Device,
    DeviceState,
    HandSample,
    HandTracker,
    HapticCommand,
    HapticDevice,
)
from teleoplab.runtime.lsl_config import LSL_API_CFG
from teleoplab.runtime.registry import BackendContext, backend_names, backend_spec, create_device
from teleoplab.runtime.serial_link.emulator import DeviceEmulator

from .conformance import Rig, check_commands, check_determinism, check_lifecycle, check_readings

CHECKS = [check_lifecycle, check_readings, check_commands, check_determinism]


def declared_backends() -> Iterator[object]:
    """``(kind, name)`` of every declared backend, marked ``lsl`` when it needs a stream."""
    for kind in DEVICE_KINDS:
        for name in backend_names(kind, declared_only=True):
            try:
                needs = backend_spec(kind, name).needs
            except Exception:  # the test itself reports the import error
                needs = ()
            marks = [pytest.mark.lsl] if "lsl_stream" in needs else []
            if "ros1" in needs:
                marks = [pytest.mark.ros, pytest.mark.slow]
            yield pytest.param(kind, name, id=f"{kind}.{name}", marks=marks)


@pytest.fixture(scope="module")
def replay_session(pick_and_place_log: Path) -> Session:
    return read_session(pick_and_place_log)


@pytest.fixture
def rig(request: pytest.FixtureRequest, kind: str, name: str) -> Iterator[Rig]:
    """The backend with what it needs, or a skip."""
    spec = backend_spec(kind, name)
    options: dict[str, object] = {}
    with _Environment(request, spec, options):
        clock: Callable[[], Clock] = (lambda: WallClock(spin_s=0.0)) if spec.clock else SimClock

        def make(seed: int) -> Device:
            return create_device(kind, name, BackendContext(seed=seed), **options)

        yield Rig(kind, make, clock, spec.deterministic)


class _Environment:
    """Provides ``spec.needs`` by adding options (and starting what must run meanwhile)."""

    def __init__(
        self, request: pytest.FixtureRequest, spec: BackendSpec, options: dict[str, object]
    ) -> None:
        self.request, self.spec, self.options = request, spec, options
        self.stream: _LslStream | None = None
        self.emulator: DeviceEmulator | None = None

    def __enter__(self) -> None:
        for need in self.spec.needs:
            if need == "session_log":
                self.options["log"] = self.request.getfixturevalue("replay_session")
            elif need == "ros1":
                self.request.getfixturevalue("ros1_world")  # roscore, the twin, a hand
            elif need == "ros2":  # a robot and a mocap hand over DDS, in another process
                self.request.getfixturevalue("ros2_world")
            elif need == "ros2_cartesian":  # the same robot's JT Cartesian topics and its box
                self.options.update(self.request.getfixturevalue("ros2_world").cartesian())
            elif need == "ros1_cartesian":  # a second twin, its arm under the JT Cartesian topics
                self.options.update(self.request.getfixturevalue("ros1_world").cartesian())
            elif need == "lsl_stream":
                self.stream = _LslStream()
                self.options.update(name=self.stream.name, resolve_timeout_s=20.0)
            elif need == "serial_device":
                self.emulator = DeviceEmulator().start()
                self.options["port"] = self.emulator.port
            else:
                pytest.skip(f"needs {need!r}, which this suite cannot provide")

    def __exit__(self, *exc: object) -> None:
        if self.stream is not None:
            self.stream.stop()
        if self.emulator is not None:
            self.emulator.stop()


def _planar_row(n: int) -> list[float]:
    return [0.05 + 0.02 * math.sin(n / 60.0), 0.40, 1.0]


class _LslStream:
    """A 120 Hz hand stream pushed from a thread of this process: ``row(n)`` (default x, y,
    valid), with channel ``labels`` declared in its description when given."""

    def __init__(
        self,
        row: Callable[[int], list[float]] = _planar_row,
        labels: tuple[str, ...] = (),
    ) -> None:
        if not LSL_API_CFG.exists():
            pytest.skip(f"no loopback LSL configuration at {LSL_API_CFG}")
        os.environ.setdefault("LSLAPICFG", str(LSL_API_CFG))  # before pylsl is imported
        pylsl = pytest.importorskip("pylsl")
        self.name = f"teleoplab_conformance_{os.getpid()}_{time.monotonic_ns()}"
        self.row = row
        info = pylsl.StreamInfo(self.name, "Mocap", len(row(0)), 120.0, "double64", self.name)
        chans = info.desc().append_child("channels")
        for label in labels:
            chans.append_child("channel").append_child_value("label", label)
        self._outlet = pylsl.StreamOutlet(info)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._push, daemon=True)
        self._thread.start()

    def _push(self) -> None:
        t0, n = time.perf_counter(), 0
        while not self._stop.is_set():
            self._outlet.push_sample(self.row(n))
            n += 1
            self._stop.wait(max(0.0, t0 + n / 120.0 - time.perf_counter()))

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)


@pytest.mark.parametrize(("kind", "name"), list(declared_backends()))
@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__.removeprefix("check_"))
def test_backend_keeps_the_device_contract(rig: Rig, check: Callable[[Rig], None]) -> None:
    check(rig)


def _posed_row(n: int) -> list[float]:
    """A 6-DOF hand: x, y, z [m, table frame] and a yaw about +z as qw, qx, qy, qz."""
    half_yaw = 0.5 * 0.6 * math.sin(n / 60.0)
    return [0.05, 0.40 + 0.01 * math.sin(n / 60.0), 0.9, math.cos(half_yaw), 0.0, 0.0,
            math.sin(half_yaw)]  # fmt: skip


POSED_LABELS = ("x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")


@pytest.fixture
def posed_stream() -> Iterator[_LslStream]:
    stream = _LslStream(_posed_row, POSED_LABELS)
    yield stream
    stream.stop()


def _posed_tracker(stream: _LslStream, **options: object) -> Device:
    options = {"z_channel": 2, "valid_channel": None, **options}
    return create_device(
        "tracker",
        "lsl",
        BackendContext(seed=0),
        name=stream.name,
        resolve_timeout_s=20.0,
        **options,
    )


@pytest.mark.lsl
@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__.removeprefix("check_"))
def test_an_lsl_stream_with_a_quaternion_keeps_the_device_contract(
    posed_stream: _LslStream, check: Callable[[Rig], None]
) -> None:
    """x, y, z, qw, qx, qy, qz with labels: the orientation is found by its labels."""
    check(Rig("tracker", lambda seed: _posed_tracker(posed_stream), lambda: WallClock(0.0)))


@pytest.mark.lsl
def test_the_lsl_orientation_is_the_streamed_quaternion(posed_stream: _LslStream) -> None:
    with _posed_tracker(posed_stream) as tracker:
        assert tracker.oriented  # type: ignore[attr-defined]
        clock = WallClock(spin_s=0.0)
        clock.start()
        tracker.on_start(clock)
        sample = None
        while sample is None:
            clock.wait_until(clock.now_s() + 0.01)
            sample = tracker.read(clock.now_s())  # type: ignore[attr-defined]
    w, _, _, z = sample.quat_wxyz
    yaw = 2.0 * math.atan2(z, w)
    assert math.isclose(yaw, 60.0 * (sample.y_m - 0.40), abs_tol=1e-9), sample  # same row


@pytest.mark.lsl
def test_a_quat_channel_that_points_elsewhere_is_refused(posed_stream: _LslStream) -> None:
    tracker = _posed_tracker(posed_stream, z_channel=None, quat_channel=2)  # z_m, qw, qx, qy
    with pytest.raises(DeviceError, match=r"quat_channel 2 .*\['z_m', 'qw', 'qx', 'qy'\]"):
        tracker.connect()


def test_every_kind_has_a_checked_backend() -> None:
    """The suite is not empty by accident: the built-in backends are all in it."""
    ids = {p.id for p in declared_backends()}  # type: ignore[attr-defined]
    assert {"tracker.sim", "robot.sim", "robot.cartesian", "gripper.sim", "haptic.sim"} <= ids
    assert {f"{k}.replay" for k in DEVICE_KINDS} | {"tracker.lsl", "haptic.serial"} <= ids


# -- the checks fail for a backend that breaks the contract ------------------------------------
class GoodHaptic(HapticDevice):
    """A small haptic device that keeps the contract: the encoder counts the torque's
    integral, commands are clipped to the paper device's limits, close retracts."""

    def __init__(self, context: BackendContext) -> None:
        super().__init__()
        self.counts, self.torque_nm, self.t_s = 0.0, 0.0, 0.0

    def advance(self, now_s: float) -> None:
        self.counts += 1e4 * self.torque_nm * (now_s - self.t_s)
        self.t_s = now_s

    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        return DeviceState(now_s, int(self.counts))

    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        self._require_connected()
        self.last_command = clip_haptic(cmd)
        self.torque_nm = self.last_command.torque_nm
        return self.last_command

    def _close(self) -> None:
        self.last_command = HapticCommand(0.0, -1.0, -1.0)
        self.torque_nm = 0.0


class ReadsUnconnected(GoodHaptic):
    def read(self, now_s: float) -> DeviceState:
        return DeviceState(now_s, int(self.counts))


class ClosesTwice(GoodHaptic):
    def close(self) -> None:
        if not self.connected:
            raise DeviceError("already closed")
        super().close()


class ReturnsTheRequest(GoodHaptic):
    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        super().command(cmd, now_s)
        return cmd  # not what was sent


class ForgetsWhatItSent(GoodHaptic):
    def command(self, cmd: HapticCommand, now_s: float) -> HapticCommand:
        sent = super().command(cmd, now_s)
        self.last_command = HapticCommand(0.0, -1.0, -1.0)
        return sent


class LeavesTorqueOn(GoodHaptic):
    def _close(self) -> None:
        pass  # the motor keeps its last torque


class StampsWithTheWallClock(GoodHaptic):
    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        return DeviceState(time.time(), int(self.counts))  # not the session clock


class ReadsATuple(GoodHaptic):
    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        return (now_s, int(self.counts), True)  # type: ignore[return-value]


class Noisy(GoodHaptic):
    def read(self, now_s: float) -> DeviceState:
        self._require_connected()
        return DeviceState(now_s, int(self.counts) + int.from_bytes(os.urandom(2), "big"))


def _haptic_rig(cls: type[GoodHaptic]) -> Rig:
    return Rig("haptic", lambda seed: cls(BackendContext(seed=seed)), SimClock, deterministic=True)


def test_a_backend_that_keeps_the_contract_passes_every_check() -> None:
    for check in CHECKS:
        check(_haptic_rig(GoodHaptic))


@pytest.mark.parametrize(
    ("broken", "check"),
    [
        (ReadsUnconnected, check_lifecycle),
        (ClosesTwice, check_lifecycle),
        (ReturnsTheRequest, check_commands),
        (ForgetsWhatItSent, check_commands),
        (LeavesTorqueOn, check_commands),
        (StampsWithTheWallClock, check_readings),
        (ReadsATuple, check_readings),
        (Noisy, check_determinism),
    ],
    ids=lambda x: getattr(x, "__name__", ""),
)
def test_the_checks_catch_a_broken_backend(
    broken: type[GoodHaptic], check: Callable[[Rig], None]
) -> None:
    with pytest.raises((AssertionError, pytest.fail.Exception, DeviceError)):
        check(_haptic_rig(broken))


def test_a_tracker_stamping_in_the_future_fails() -> None:
    class Ahead(HandTracker):
        def read(self, now_s: float) -> HandSample | None:
            self._require_connected()
            return HandSample(now_s + 0.5, 0.1, 0.4)

    rig = Rig("tracker", lambda seed: Ahead(), SimClock)
    with pytest.raises(AssertionError, match="future"):
        check_readings(rig)
