"""A runtime session: backends from the registry, the loop, and its session log.

:func:`run_session` builds the devices named in a :class:`SessionConfig`, runs the loop and
writes everything to one session log (config, mapping and timing summary in its metadata).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import SessionLogWriter, StreamSpec
from teleoplab.runtime.arm_control import ArmController
from teleoplab.runtime.clock import CLOCKS, SimClock, WallClock
from teleoplab.runtime.devices import Device
from teleoplab.runtime.haptic_chain import MODALITIES, HapticChain, parse_modalities
from teleoplab.runtime.loop import Devices, RunResult, Runtime
from teleoplab.runtime.realtime import cpus_held_awake, realtime_process
from teleoplab.runtime.recorder import RuntimeRecorder
from teleoplab.runtime.registry import BackendContext, create_device
from teleoplab.runtime.safety import SafetyLimits, SafetySupervisor


@dataclass
class SessionConfig:
    """Everything that defines a run; stored in the log's ``configuration`` metadata.

    Backend names are registry names (``sim``, ``lsl``, ``replay``, or your own);
    ``options`` holds per-kind keyword arguments (``{"tracker": {"log": "s.mcap"}}``). A
    gripper or haptic backend of ``"none"`` runs the efferent chain only.
    """

    tracker: str = "sim"
    robot: str = "sim"
    gripper: str = "sim"
    haptic: str = "sim"
    options: dict[str, dict[str, Any]] = field(default_factory=dict)
    modalities: tuple[str, ...] = MODALITIES
    clock: str = "sim"
    period_s: float = 1e-3
    duration_s: float = 10.0
    seed: int = 0
    limits: SafetyLimits = field(default_factory=SafetyLimits)
    tracker_rate_hz: float = 120.0
    publish_lsl: bool = False  # LSL outlets for the robot state and haptic commands
    rt_priority: int | None = None  # SCHED_FIFO priority of the loop in wall-clock runs
    rt_cpu: int | None = None  # its core; None: the last free one with rt_priority; -1: any
    spin_s: float = 6e-4  # wall clock: spin this long before each deadline instead of sleeping
    flush_interval_s: float = 0.1  # the most wall-clock time a crash can lose from the log
    log_process: bool | None = None  # write the log in a child process; None: in wall-clock runs
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.clock not in CLOCKS:
            raise ConfigError(f"clock must be one of {sorted(CLOCKS)}, got {self.clock!r}")
        self.modalities = tuple(sorted(parse_modalities(self.modalities)))
        if not self.duration_s > 0:
            raise ConfigError(f"duration_s must be > 0, got {self.duration_s}")

    def to_json(self) -> dict[str, Any]:
        d = dataclasses.asdict(dataclasses.replace(self, options={}))
        d["options"] = {
            k: {n: _option_json(v) for n, v in o.items()} for k, o in self.options.items()
        }
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> SessionConfig:
        """The configuration stored in a log (backend options, which may not be
        JSON-typed, are left out)."""
        known = {f.name for f in dataclasses.fields(cls)} - {"options", "limits"}
        kwargs = {k: v for k, v in d.items() if k in known}
        kwargs["modalities"] = tuple(kwargs.get("modalities", ()))
        return cls(**kwargs, limits=SafetyLimits(**d.get("limits", {})))


def _option_json(value: Any) -> Any:
    """Backend options as JSON: plain values, lists and dicts of them as they are, others
    (a Session, a PinchCycle) by type."""
    if value is None or isinstance(value, str | int | float | bool):
        return value
    if isinstance(value, list | tuple):
        return [_option_json(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _option_json(v) for k, v in value.items()}
    return f"<{type(value).__name__}>"


def default_mapping() -> Any:
    """The population preset of Table 3.1 (variable similarity, shoulder frame, metres)."""
    from teleoplab.mapping import population_mapping

    return population_mapping()


def build_devices(config: SessionConfig, context: BackendContext | None = None) -> Devices:
    """The session's devices from the registry; ``context`` may carry shared pieces a
    protocol built (a simulated world), else a fresh one is made."""
    context = context or BackendContext(
        period_s=config.period_s, seed=config.seed, duration_s=config.duration_s
    )
    opts = config.options

    def make(kind: str, name: str) -> Any:
        return None if name == "none" else create_device(kind, name, context, **opts.get(kind, {}))

    # The robot first: simulated grippers and operators may look at it through the context.
    robot = make("robot", config.robot)
    return Devices(
        tracker=make("tracker", config.tracker),
        robot=robot,
        gripper=make("gripper", config.gripper),
        haptic=make("haptic", config.haptic),
    )


def run_session(
    config: SessionConfig,
    log_path: str | Path,
    *,
    mapping: Any = None,
    devices: Devices | None = None,
    tick_times_s: Any = None,
    start_xy_m: tuple[float, ...] | None = None,
    on_tick: Callable[[Runtime, float], None] | None = None,
    renderer: Any = None,
    streams: list[StreamSpec] | None = None,
) -> RunResult:
    """Run one session and log it; devices are connected and closed here.

    ``renderer``: the :class:`teleoplab.haptics.HapticRenderer` to run (a protocol's, with its
    grip controller); ``streams``: extra streams a protocol's ``on_tick`` writes to the log.
    A robot backend with a ``controller()`` (the Cartesian arm) brings its own arm controller;
    the planar arm gets the PR2 elbow-out IK.
    """
    mapping = mapping if mapping is not None else default_mapping()
    devices = devices or build_devices(config)
    arm = _arm_controller(devices.robot)
    dims = int(getattr(arm, "dims", 2))
    realtime = config.clock == "wall"
    loop_cpu = _loop_cpu(config) if realtime else None
    with (
        _open_log(config, log_path, _metadata(config, mapping, arm, renderer), loop_cpu) as log,
        realtime_process(config.rt_priority, poll_idle=True if loop_cpu is None else loop_cpu)
        if realtime
        else nullcontext(),
        _Connected(devices),
    ):
        haptics = _haptic_chain(config, devices, renderer)
        recorder = RuntimeRecorder(log, 1.0 / config.period_s, config.tracker_rate_hz, dims)
        for spec in streams or ():
            log.add_stream(spec)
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
        )
        if tick_times_s is not None:
            result = runtime.run(tick_times_s=tick_times_s, start_xy_m=start_xy_m)
        else:
            result = runtime.run(config.duration_s, start_xy_m=start_xy_m)
        received = getattr(devices.tracker, "received", None)  # trackers that count arrivals
        log.update_metadata(
            {
                "timing": result.timing,
                "e2e_latency_ms": _e2e(result),
                "tracker_samples_received": received,  # more than the hand stream if superseded
                "cpus_held_awake": list(cpus_held_awake()),  # CPUs that polled when idle
            }
        )
    return result


def _open_log(
    config: SessionConfig, path: str | Path, metadata: dict[str, Any], loop_cpu: int | None
) -> Any:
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


def _clock(config: SessionConfig) -> Any:
    return WallClock(config.spin_s) if config.clock == "wall" else SimClock()


def _arm_controller(robot: Any) -> Any:
    controller = getattr(robot, "controller", None)
    if controller is not None:
        return controller()
    from teleoplab.arm import PR2_RIGHT_ARM

    return ArmController(PR2_RIGHT_ARM)


def _sinks(config: SessionConfig, dims: int) -> list[Any]:
    if not config.publish_lsl:
        return []
    from teleoplab.runtime.backends.lsl import LslOutlets

    return [LslOutlets(1.0 / config.period_s, dims=dims)]


def _haptic_chain(config: SessionConfig, devices: Devices, renderer: Any) -> HapticChain | None:
    if devices.gripper is None or devices.haptic is None:
        return None
    return HapticChain(config.modalities, renderer=renderer, period_s=config.period_s)


def _metadata(config: SessionConfig, mapping: Any, arm: Any, renderer: Any) -> dict[str, Any]:
    """The log's metadata: what a replay needs to rebuild the chain (mapping, configuration,
    a Cartesian arm's servo box as ``arm``; a protocol's own renderer is marked ``renderer``
    unless the protocol put its recipe there, teleoplab.runtime.replay)."""
    from teleoplab.mapping.serialization import mapping_to_dict

    to_dict = getattr(mapping, "to_dict", None)  # mappings outside teleoplab.mapping
    meta = {
        "protocol": "runtime",
        **config.metadata,
        "mapping": to_dict() if to_dict is not None else mapping_to_dict(mapping),
        "configuration": config.to_json(),
    }
    describe = getattr(arm, "to_dict", None)  # the Cartesian controller; the planar arm is fixed
    if describe is not None:
        meta["arm"] = describe()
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
        self.devices: list[Device] = devices.all()

    def __enter__(self) -> None:
        for d in self.devices:
            d.connect()

    def __exit__(self, *exc: object) -> None:
        for d in reversed(self.devices):
            d.close()


__all__ = ["SessionConfig", "build_devices", "default_mapping", "run_session"]
