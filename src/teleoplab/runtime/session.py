"""A runtime session: backends from the registry, the loop, and its session log.

:func:`run_session` builds the devices named in a :class:`SessionConfig`, runs the loop and
writes everything to one session log (config, mapping and timing summary in its metadata).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING

from teleoplab.errors import ConfigError, SafeStopError
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec
from teleoplab.runtime.clock import Clock, SimClock, WallClock
from teleoplab.runtime.devices import DeviceProtocol, Gripper, HapticDevice
from teleoplab.runtime.haptic_chain import HapticChain
from teleoplab.runtime.loop import Devices, RunResult, Runtime
from teleoplab.runtime.realtime import cpus_held_awake, realtime_process
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.safety import SafetySupervisor
from teleoplab.runtime.session_config import NONE, SessionConfig

if TYPE_CHECKING:
    from teleoplab.haptics import HapticRenderer
    from teleoplab.io.foxglove_view import FoxgloveView, ViewSpec
    from teleoplab.runtime.backends.lsl import LslOutlets
    from teleoplab.runtime.log_process import ProcessLog
    from teleoplab.runtime.seams import ArmControl, PointMapping


def default_mapping(dims: int = 2) -> PointMapping:
    """The mapping of a session that names none: for the planar arm the population preset of
    Table 3.1 (variable similarity, shoulder frame, metres); for a Cartesian arm the
    table-frame identity (the hand moves the robot's hand directly)."""
    if dims == 3:
        from teleoplab.runtime.cartesian import TableMapping

        return TableMapping()
    from teleoplab.mapping import population_mapping

    return population_mapping()


def build_devices(config: SessionConfig, context: BackendContext | None = None) -> Devices:
    """The session's devices from the registry; ``context`` may carry shared pieces a
    protocol built (a simulated world), else a fresh one is made."""
    context = context or BackendContext(
        period_s=config.period_s, seed=config.seed, duration_s=config.duration_s
    )
    opts = config.options
    # The robot first: simulated grippers and operators may look at it through the context.
    robot = create_device("robot", config.robot, context, **opts.get("robot", {}))
    tracker = create_device("tracker", config.tracker, context, **opts.get("tracker", {}))
    if config.faults:  # a rehearsal: the safety paths meet the faults a lab names
        from teleoplab.runtime.faults import FaultyTracker, parse_faults

        tracker = FaultyTracker(tracker, parse_faults(config.faults))
    gripper: Gripper | None = None
    haptic: HapticDevice | None = None
    if config.gripper != NONE:
        gripper = create_device("gripper", config.gripper, context, **opts.get("gripper", {}))
    if config.haptic != NONE:
        haptic = create_device("haptic", config.haptic, context, **opts.get("haptic", {}))
    return Devices(tracker=tracker, robot=robot, gripper=gripper, haptic=haptic)


def run_session(
    config: SessionConfig,
    log_path: str | Path,
    *,
    mapping: PointMapping | None = None,
    devices: Devices | None = None,
    tick_times_s: Iterable[float] | None = None,
    start_xy_m: tuple[float, ...] | None = None,
    on_tick: Callable[[Runtime, float], None] | None = None,
    renderer: HapticRenderer | None = None,
    index_is_left: bool = True,
    streams: list[StreamSpec] | None = None,
    view: ViewSpec | None = None,
) -> RunResult:
    """Run one session and log it; devices are connected and closed here.

    ``renderer``: the :class:`teleoplab.haptics.HapticRenderer` to run (a protocol's, with its
    grip controller); ``index_is_left``: the robot's left finger is the operator's index
    (4.3.2; a pose-controlled arm's protocol says from its configuration); ``streams``:
    extra streams a protocol's ``on_tick`` writes to the log.
    The robot brings its arm controller (``controller()``: the planar arm's elbow-out IK, the
    Cartesian arm's servo box); without a ``mapping`` the session uses
    :func:`default_mapping` for the arm's dimensions. ``view``: the Foxglove 3-D view's scene
    (:mod:`teleoplab.runtime.view3d`; default: the arm's own, :func:`~.view3d.session_view`).
    """
    devices = devices or build_devices(config)
    arm = devices.robot.controller()
    dims = _check_dims(devices, arm)
    mapping = mapping if mapping is not None else default_mapping(dims)
    realtime = config.clock == "wall"
    loop_cpu = _loop_cpu(config) if realtime else None
    with (
        _open_log(config, log_path, _metadata(config, mapping, arm, renderer), loop_cpu) as log,
        realtime_process(config.rt_priority, poll_idle=True if loop_cpu is None else loop_cpu)
        if realtime
        else nullcontext(),
        _Connected(devices),
    ):
        haptics = _haptic_chain(config, devices, renderer, index_is_left)
        oriented = bool(getattr(devices.tracker, "oriented", False))  # known once connected
        recorder = RuntimeRecorder(
            log, 1.0 / config.period_s, config.tracker_rate_hz, dims, oriented=oriented
        )
        for spec in streams or ():
            log.add_stream(spec)
        view3d = _attach_view(config, log, view or _default_view(dims, arm))
        runtime = Runtime(
            devices,
            mapping,
            arm,
            period_s=config.period_s,
            clock=_clock(config),
            safety=SafetySupervisor(config.limits, clamp=arm.clamp, dims=dims),
            haptics=haptics,
            recorder=recorder,
            on_tick=on_tick,
            sinks=_sinks(config, dims),
            rt_priority=config.rt_priority,
            rt_cpu=loop_cpu,
            on_log_loss=config.on_log_loss,
        )
        try:
            if tick_times_s is not None:
                result = runtime.run(tick_times_s=tick_times_s, start_xy_m=start_xy_m)
            else:
                result = runtime.run(config.duration_s, start_xy_m=start_xy_m)
        except SafeStopError as fault:  # stopped safely: say why in the log, if it still takes it
            if isinstance(fault.result, RunResult):
                with contextlib.suppress(Exception):
                    log.update_metadata(_summary(fault.result, devices))
            raise
        finally:
            if view3d is not None:
                view3d.close()
        if not result.log_lost:
            log.update_metadata(_summary(result, devices))
    return result


def _default_view(dims: int, arm: ArmControl) -> ViewSpec:
    from teleoplab.runtime.view3d import session_view

    return session_view(dims, arm.to_dict())


def _attach_view(
    config: SessionConfig, log: SessionLogWriter | ProcessLog, view: ViewSpec
) -> FoxgloveView | None:
    """The Foxglove 3-D view (docs/foxglove.md), served live if ``foxglove_port`` is set;
    the in-process view is returned to be closed (a child's closes with its log)."""
    if not config.view3d:
        return None
    from teleoplab.runtime.view3d import attach_view

    live = None if config.foxglove_port is None else (config.foxglove_host, config.foxglove_port)
    in_process, port = attach_view(log, view, live)
    if port is not None:
        log.update_metadata({"foxglove_live": f"ws://{config.foxglove_host}:{port}"})
    return in_process


def _summary(result: RunResult, devices: Devices) -> dict[str, object]:
    """The run's figures for the log's metadata."""
    summary: dict[str, object] = {
        "timing": result.timing,
        "e2e_latency_ms": _e2e(result),
        # trackers that count arrivals: more than the hand stream if superseded
        "tracker_samples_received": devices.tracker.received,
        "cpus_held_awake": list(cpus_held_awake()),  # CPUs that polled when idle
    }
    if result.fault:
        summary["fault"] = result.fault
    return summary


def _check_dims(devices: Devices, arm: ArmControl) -> int:
    """The arm's dimensions (2 planar, 3 Cartesian), which its controller and the tracker (if
    it declares them) must share."""
    robot, tracker = devices.robot, devices.tracker
    dims = robot.dims
    if arm.dims != dims:
        raise ConfigError(
            f"the robot arm ({type(robot).__name__}) works in {dims}-D but its controller "
            f"({type(arm).__name__}) in {arm.dims}-D"
        )
    if tracker.dims is not None and tracker.dims != dims:
        raise ConfigError(
            f"the robot arm ({type(robot).__name__}) works in {dims}-D but the hand tracker "
            f"({type(tracker).__name__}) gives {tracker.dims}-D hands: choose a tracker of the "
            "arm's dimensions (a 3-D stream or log for a Cartesian arm)"
        )
    return dims


def _open_log(
    config: SessionConfig, path: str | Path, metadata: dict[str, object], loop_cpu: int | None
) -> SessionLogWriter | ProcessLog:
    """In real time the log is written by a child process off the loop's core
    (:mod:`.log_process`); in simulated time, where nothing waits for it, in process."""
    in_child = config.log_process if config.log_process is not None else config.clock == "wall"
    if not in_child:
        return SessionLogWriter(path, metadata, flush_interval_s=config.flush_interval_s)
    from teleoplab.runtime.log_process import ProcessLog

    return ProcessLog(
        path,
        metadata,
        flush_interval_s=config.flush_interval_s,
        rate_hz=1.0 / config.period_s,
        avoid_cpus=None if loop_cpu is None else {loop_cpu},
    )


def _loop_cpu(config: SessionConfig) -> int | None:
    """The loop's own core: with real-time priority on a machine of two or more CPUs, the last
    one no other real-time loop holds (the others keep liblsl, the log process and the rest)."""
    if config.rt_cpu is not None:
        return None if config.rt_cpu < 0 else config.rt_cpu
    if not config.rt_priority:
        return None
    from teleoplab.runtime.realtime import free_cpu

    return free_cpu()


def _clock(config: SessionConfig) -> Clock:
    return WallClock(config.spin_s) if config.clock == "wall" else SimClock()


def _sinks(config: SessionConfig, dims: int) -> list[LslOutlets]:
    if not config.publish_lsl:
        return []
    from teleoplab.runtime.backends.lsl import LslOutlets

    return [LslOutlets(1.0 / config.period_s, dims=dims)]


def _haptic_chain(
    config: SessionConfig,
    devices: Devices,
    renderer: HapticRenderer | None,
    index_is_left: bool = True,
) -> HapticChain | None:
    if devices.gripper is None or devices.haptic is None:
        return None
    return HapticChain(
        config.modalities,
        renderer=renderer,
        period_s=config.period_s,
        index_is_left=index_is_left,
    )


def _metadata(
    config: SessionConfig,
    mapping: PointMapping,
    arm: ArmControl,
    renderer: HapticRenderer | None,
) -> dict[str, object]:
    """The log's metadata: what a replay needs to rebuild the chain (mapping, configuration,
    a Cartesian arm's servo box as ``arm``; a protocol's own renderer is marked ``renderer``
    unless the protocol put its recipe there, teleoplab.runtime.replay)."""
    meta: dict[str, object] = {
        "protocol": "runtime",
        **config.metadata,
        "mapping": mapping.to_dict(),  # teleoplab's models: their mapping file's document
        "configuration": config.to_json(),
    }
    arm_doc = arm.to_dict()  # the Cartesian controller's box; the planar arm is fixed
    if arm_doc is not None:
        meta["arm"] = arm_doc
    if renderer is not None and "renderer" not in meta:
        meta["renderer"] = {"builder": None, "type": type(renderer).__name__}
    return meta


def _e2e(result: RunResult) -> dict[str, float]:
    import numpy as np

    lat = result.e2e_latency_s
    if lat.size == 0:
        return {}
    q = np.percentile(lat, [50, 95, 99]) * 1e3
    return {
        "p50": float(q[0]),
        "p95": float(q[1]),
        "p99": float(q[2]),
        "max": float(lat.max() * 1e3),
    }


class _Connected:
    """Connect every device; close all of them (safe state) whatever happens."""

    def __init__(self, devices: Devices) -> None:
        self.devices: list[DeviceProtocol] = devices.all()

    def __enter__(self) -> None:
        for d in self.devices:
            d.connect()

    def __exit__(self, *exc: object) -> None:
        for d in reversed(self.devices):
            d.close()


__all__ = ["SessionConfig", "build_devices", "default_mapping", "run_session"]
