"""``teleoplab run | replay | export``: live sessions, exact replays, logs to tables.

The backends ``run`` offers, their summaries and options all come from the registry
(:mod:`teleoplab.runtime.registry`): a lab's plug-in appears in ``teleoplab run --help`` as
soon as it is installed, and ``run`` builds a :class:`~teleoplab.runtime.session.SessionConfig`
and lets it say what is wrong.
"""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from teleoplab.cli._errors import fail
from teleoplab.cli._lazy_help import lazy_help

if TYPE_CHECKING:
    from teleoplab.runtime.loop import RunResult, Runtime
    from teleoplab.runtime.seams import PointMapping
    from teleoplab.runtime.session import SessionConfig

BACKEND = "Registry name (the list below)."
#: the supervisor's stopping events, as the run's summary explains them
SAFETY_STOPS = {
    "dropout_stop": "ramped to a stop; clutch to resume",
    "device_fault_stop": "ramped to a stop; clutch to resume once the robot answers",
    "estop": "the command froze",
}


def run(
    log: Annotated[Path, typer.Option(help="Session log to write (MCAP; opens in Foxglove).")],
    tracker: Annotated[str, typer.Option(help=f"Hand tracker. {BACKEND}")] = "sim",
    robot: Annotated[str, typer.Option(help=f"Robot arm. {BACKEND}")] = "sim",
    gripper: Annotated[
        str, typer.Option(help=f"Robot gripper, or none (no haptic chain). {BACKEND}")
    ] = "sim",
    haptic: Annotated[
        str,
        typer.Option(
            "--haptic",
            "--haptic-device",
            help=f"Haptic device, or none (no haptic chain). {BACKEND}",
        ),
    ] = "sim",
    port: Annotated[
        str | None,
        typer.Option(
            help="The port of a device on a serial line (the serial haptic device): the same "
            "as -o port=PORT."
        ),
    ] = None,
    option: Annotated[
        list[str] | None,
        typer.Option(
            "--option",
            "-o",
            help="A backend option: KIND.NAME=VALUE (e.g. tracker.log=s.mcap), or NAME=VALUE "
            "for every chosen backend that takes NAME (e.g. object_name=cup). Repeatable; "
            "each backend's options are listed below.",
        ),
    ] = None,
    mapping: Annotated[
        Path | None,
        typer.Option(
            help="Fitted mapping JSON (teleoplab mapping fit); default: the Table 3.1 population "
            "preset for a planar arm, the table-frame identity for a Cartesian one."
        ),
    ] = None,
    haptics: Annotated[
        str, typer.Option(help="Feedback modalities, comma-separated: grip,contact,accel, or none.")
    ] = "grip,contact,accel",
    duration: Annotated[float, typer.Option(help="Seconds to run.")] = 10.0,
    clock: Annotated[
        str | None,
        typer.Option(
            help="sim (as fast as possible, deterministic) or wall (real time); default: the "
            "clock the chosen backends need (a live stream needs wall), else sim."
        ),
    ] = None,
    publish_lsl: Annotated[
        bool, typer.Option(help="Publish robot state and haptic commands as LSL streams.")
    ] = False,
    rt_priority: Annotated[
        int | None,
        typer.Option(
            help="Run the loop under SCHED_FIFO at this priority (Linux, root) in real time."
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the simulated devices.")] = 0,
    fault: Annotated[
        list[str] | None,
        typer.Option(
            help="Rehearse the safety behaviour: inject a hand-tracker fault, "
            "KIND@START_S:DURATION_S with KIND dropout, invalid, nan, jump or stall (e.g. "
            "dropout@1.0:0.5); jump@2:1=0.3 jumps 0.3 m, stall@3:0.1=0.2 blocks the tracker "
            "0.2 s of wall-clock time (the watchdog's case: use --clock wall). Repeatable; the "
            "log records them.",
        ),
    ] = None,
    on_log_loss: Annotated[
        str,
        typer.Option(
            help="If the log's process dies or its disk fills mid-run: stop (the robot ramps "
            "to a stop at once) or continue (the session goes on UNLOGGED, with a warning).",
        ),
    ] = "stop",
    assist: Annotated[
        float | None,
        typer.Option(
            help="Blended assistance (6.2): start at this level in [0, 1] between Cartesian "
            "scaling (0, the user's motion) and --mapping (1, corrected).",
            min=0.0,
            max=1.0,
        ),
    ] = None,
    assist_at: Annotated[
        list[str] | None,
        typer.Option(
            help="Change the assistance level during the session: T:ALPHA (seconds, level); "
            "repeatable. Reached at no more than --assist-rate, so the robot does not jump.",
        ),
    ] = None,
    assist_rate: Annotated[
        float, typer.Option(help="Fastest change of the assistance level [1/s].", min=1e-3)
    ] = 0.2,
    arm_length: Annotated[
        float, typer.Option(help="The user's arm length [m], for the Cartesian base of --assist.")
    ] = 0.65,
    foxglove: Annotated[
        bool,
        typer.Option(
            help="Serve the session live to Foxglove (ws://127.0.0.1:PORT, the 3-D view of "
            "docs/foxglove.md) from the log's process; implies --clock wall unless given."
        ),
    ] = False,
    foxglove_port: Annotated[
        int, typer.Option(help="Port of the live Foxglove server (0: any free one).")
    ] = 8765,
    foxglove_host: Annotated[
        str, typer.Option(help="Address of the live Foxglove server (loopback by default).")
    ] = "127.0.0.1",
    overwrite: Annotated[bool, typer.Option(help="Replace an existing --log file.")] = False,
) -> None:
    """Run a teleoperation session with the named backends and log every stream.

    The efferent chain (hand tracker -> mapping -> safety supervisor -> arm controller ->
    robot) and the haptic chain (gripper sensors -> renderer -> device) run at 1 kHz. By
    default every device is simulated: a simulated operator copying a calibration motion,
    the MuJoCo PR2 arm, and the PR2 gripper with its pressure arrays and wrist accelerometer
    around an object, while the simulated operator wears the MuJoCo device and pinches and
    releases, so the feedback of --haptics acts on their fingers. The safety supervisor is
    on: workspace clamp, speed cap, NaN/jump rejection, dropout hold and stop (100 ms),
    clutch and e-stop. The log holds inputs, commands, timing and events; `teleoplab replay
    LOG` re-runs it exactly.

    A robot that works in 3-D (a Cartesian arm, table frame) takes a tracker that gives 3-D
    hands (a stream with a z channel, a Cartesian log's hand) and runs under the table-frame
    identity mapping.

    Every log also holds the Foxglove 3-D view (arm links, gripper, hand, scene, haptic
    plots); open it with the layout that `python -m teleoplab.io.foxglove_layout` writes
    (docs/foxglove.md).
    """
    from teleoplab.errors import TeleoplabError
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.runtime.session import SessionConfig

    backends = {"tracker": tracker, "robot": robot, "gripper": gripper, "haptic": haptic}
    try:
        check_output_file(log, overwrite=overwrite, option="--log")
        config = SessionConfig(
            tracker=tracker,
            robot=robot,
            gripper=gripper,
            haptic=haptic,
            options=_options(backends, [*([f"port={port}"] if port else []), *(option or [])]),
            modalities=tuple(haptics.split(",")),
            clock=clock if clock is not None or not foxglove else "wall",
            duration_s=duration,
            publish_lsl=publish_lsl,
            rt_priority=rt_priority,
            seed=seed,
            faults=tuple(fault or ()),
            on_log_loss=on_log_loss,
            foxglove_port=foxglove_port if foxglove else None,
            foxglove_host=foxglove_host,
        )
        if foxglove:
            where = (
                f"ws://{foxglove_host}:{foxglove_port}"
                if foxglove_port
                else (f"ws://{foxglove_host} on a free port (the log's foxglove_live metadata)")
            )
            typer.echo(f"Foxglove live view: {where} (Open connection -> Foxglove WebSocket)")
        chosen = _mapping(mapping)
        extra_tick = None
        if assist is not None or assist_at:
            chosen, extra_tick = _blend(chosen, assist, assist_at or [], assist_rate, arm_length)
        with writing(log):
            result = _run_with_progress(config, log, chosen, extra_tick)
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    _report(result, log, config.clock == "wall")
    if result.log_lost:
        typer.echo(f"WARNING: the session ran on UNLOGGED: {result.log_lost}", err=True)
        raise typer.Exit(1)


def _options(backends: dict[str, str], assignments: list[str]) -> dict[str, dict[str, object]]:
    """``-o`` options parsed by the chosen backends' specs (names they do not declare are
    left for the session's own check, so Python and the command line say the same)."""
    from teleoplab.runtime.backend_spec import parse_assignments
    from teleoplab.runtime.registry import backend_spec
    from teleoplab.runtime.session_config import NONE

    specs = {kind: backend_spec(kind, name) for kind, name in backends.items() if name != NONE}
    return parse_assignments(assignments, specs)


def _mapping(path: Path | None) -> PointMapping | None:
    if path is None:
        return None
    from teleoplab.mapping import load_mapping

    return load_mapping(path)


def _blend(
    corrective: PointMapping | None,
    initial: float | None,
    changes: list[str],
    rate_per_s: float,
    arm_length_m: float,
) -> tuple[PointMapping, Callable[[Runtime, float], None]]:
    """The blended-assistance mapping of --assist and its event logger; a blend that folds
    the workspace at some level is refused."""
    from teleoplab.arm.pr2 import PR2_RIGHT_ARM
    from teleoplab.errors import ConfigError
    from teleoplab.mapping import MotionMapping
    from teleoplab.mapping.blend import AlphaSchedule, BlendedMapping, cartesian_base, check_blend
    from teleoplab.runtime.assistance import assistance_events

    if corrective is None or not isinstance(corrective, MotionMapping) or corrective.dims != 2:
        raise ConfigError("--assist needs --mapping: the fitted corrective mapping to blend")
    parsed = []
    for text in changes:
        try:
            t, a = (float(v) for v in text.split(":"))
        except ValueError:
            raise ConfigError(f"--assist-at must be T:ALPHA (e.g. 5:0.5), got {text!r}") from None
        parsed.append((t, a))
    schedule = AlphaSchedule(1.0 if initial is None else initial, tuple(parsed), rate_per_s)
    base = cartesian_base(corrective, arm_length_m, PR2_RIGHT_ARM.reach_m, (0.0, arm_length_m / 2))
    blend = BlendedMapping(corrective, base, schedule)
    check = check_blend(blend, arm_length_m)
    if not check.bijective:
        raise ConfigError(
            f"blending this mapping with Cartesian scaling folds the workspace at some level "
            f"({check.points_failing} grid points; boundary crossing at alpha "
            f"{list(check.alphas_crossing)}); choose another corrective mapping"
        )
    on_tick = assistance_events(blend)
    return blend, on_tick


def _backends_help() -> str:
    """Every registered backend of every kind, with its summary and options (Markdown)."""
    from teleoplab.runtime.devices import DEVICE_KINDS
    from teleoplab.runtime.registry import backend_names, backend_spec

    lines = ["**Backends** (from the registry; options as `-o KIND.NAME=VALUE`):", ""]
    for kind, cls in DEVICE_KINDS.items():
        lines += [f"**--{kind}** ({cls.label}):", ""]
        for name in backend_names(kind):
            try:
                spec = backend_spec(kind, name)
            except Exception as exc:  # a plug-in that cannot be imported here
                lines.append(f"- `{name}`: unavailable ({type(exc).__name__}: {exc})")
                continue
            needs = f" Needs the {spec.clock} clock." if spec.clock else ""
            lines.append(f"- `{name}`: {spec.summary}.{needs}")
            lines += [f"  - `{o.name}={o.metavar()}` {o.describe()}" for o in spec.options]
        lines.append("")
    return "\n".join(lines)


def _run_with_progress(
    config: SessionConfig,
    log: Path,
    mapping: PointMapping | None,
    extra_tick: Callable[[Runtime, float], None] | None = None,
) -> RunResult:
    from tqdm import tqdm

    from teleoplab.runtime.session import run_session

    total = round(config.duration_s / config.period_s)
    bar = tqdm(total=total, unit="tick", desc="run", leave=False)
    signalled: list[str] = []  # SIGTERM or Ctrl-C: the next tick starts the safe stop

    def on_signal(signum: int, frame: object) -> None:
        if signalled:  # asked twice: stop waiting for the ramp
            raise KeyboardInterrupt
        signalled.append(f"{signal.Signals(signum).name} was received")

    def on_tick(runtime: Runtime, t_s: float) -> None:
        if signalled:
            runtime.terminate(signalled[0])
        n = runtime.timing.n
        if n % 1000 == 0:  # live figures over the last second
            live = runtime.timing.live()
            bar.set_postfix(
                p99_late_ms=f"{live.get('lateness_p99_ms', 0):.3f}",
                p99_tick_ms=f"{live.get('tick_p99_ms', 0):.3f}",
                state=runtime.safety.state.name,
            )
            bar.update(n - bar.n)
        if extra_tick is not None:
            extra_tick(runtime, t_s)

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        return run_session(config, log, mapping=mapping, on_tick=on_tick)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        bar.close()


def _report(result: RunResult, log: Path, realtime: bool) -> None:
    t = result.timing
    misses = (
        f"{int(t['deadline_misses'])} deadline misses ({t['miss_pct']:.3f} %)"
        if realtime
        else "simulated time, no deadlines"
    )
    typer.echo(f"wrote {log}: {int(t['ticks'])} ticks, {misses}")
    typer.echo(
        f"tick p50/p99 {t.get('tick_p50_ms', 0):.3f}/{t.get('tick_p99_ms', 0):.3f} ms, "
        f"lateness p99 {t.get('lateness_p99_ms', 0):.3f} ms"
    )
    for stage in ("tracker", "mapping", "safety", "arm", "haptics", "log"):
        p50, p95, p99 = (t.get(f"{stage}_p{q}_ms", 0.0) for q in (50, 95, 99))
        typer.echo(f"  {stage:<8} p50 {p50:.3f}  p95 {p95:.3f}  p99 {p99:.3f} ms")
    kinds = sorted({k for _, k, _ in result.events} - {"start"})
    if kinds:
        typer.echo(f"events: {', '.join(kinds)}")
    for t_s, kind, data in result.events:
        if kind in ("haptic_fault", "haptic_recovered"):
            what = data.get("reason") or "healthy again, feedback resumed"
            held = "haptic device held safe" if kind == "haptic_fault" else "haptic device"
            typer.echo(f"{held} at {t_s:.3f} s: {what}", err=True)
        if kind in SAFETY_STOPS:
            why = data.get("reason") or "no hand samples"
            typer.echo(f"safety: {kind} at {t_s:.3f} s ({why}): {SAFETY_STOPS[kind]}")


def replay(
    log: Annotated[
        Path,
        typer.Argument(help="A runtime session log (teleoplab run, a protocol on the runtime)."),
    ],
    out: Annotated[Path | None, typer.Option(help="Where to write the replay's own log.")] = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing --out file.")] = False,
) -> None:
    """Re-run a session log and check that every command reproduces bit for bit.

    The log's hand samples, operator inputs (clutch, e-stop), gripper sensors and device
    encoder are played back at the ticks that read them, under the log's mapping, safety
    limits and haptic modalities. Planar (2-D) sessions and Cartesian (3-D) ones (the
    pick-and-place scene's hand: x, y, z in the table frame, replayed within the servo box the
    log records, with the renderer its protocol recorded a recipe for) both replay. Exit code
    0 if robot, gripper and haptic commands all reproduce, 1 if any differs, 2 if the log
    lacks what a replay needs (its mapping, its arm, a runtime configuration).
    """
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.runtime.replay import replay_log

    if out is not None:
        check_output_file(out, overwrite=overwrite)
    with writing(out):
        report = replay_log(log, out)
    for c in report.comparisons:
        where = f"first at {c.first_mismatch_t_s} s"
        status = (
            "same"
            if c.mismatched == 0
            else f"{c.mismatched} differ (max {c.max_abs_diff:.3g}, {where})"
        )
        typer.echo(f"{c.name:<16} {c.samples:>8} samples  {status}")
    if not report.reproduced:
        typer.echo("error: the commands did not reproduce", err=True)
        raise typer.Exit(1)
    kept = "" if report.replayed is None else f" (replay written to {report.replayed})"
    typer.echo(f"reproduced exactly{kept}")


def export(
    logs: Annotated[list[Path], typer.Argument(help="Session logs (one for csv/parquet).")],
    out: Annotated[
        Path, typer.Option(help="Folder for the tables, the new dataset, or the .bag file.")
    ],
    fmt: Annotated[str, typer.Option("--format", help="csv, parquet, lerobot or rosbag.")] = "csv",
    fps: Annotated[int, typer.Option(help="lerobot: frames per second.")] = 100,
    camera: Annotated[
        int,
        typer.Option(
            help="lerobot: add the overhead camera (pick-and-place logs) as CAMERAxCAMERA "
            "images rendered from the logged state; 0: none. Costly: tens of ms a frame."
        ),
    ] = 0,
    overwrite: Annotated[
        bool,
        typer.Option(
            help="csv/parquet: write into an --out folder that already holds files; rosbag: "
            "replace the --out file."
        ),
    ] = False,
) -> None:
    """Write every stream of a session log as a table (t_s plus one column per field), the
    events as a table, and the metadata and stream specs (units, frames) as JSON; or, with
    --format lerobot, the logs' episodes (one per pick-and-place trial, else one per log) as
    one LeRobot dataset (docs/datasets.md); or, with --format rosbag, one log as a ROS 1 bag
    of standard messages (joint_states, the hand's PoseStamped, every stream: docs/ros.md)."""
    from teleoplab.errors import TeleoplabError
    from teleoplab.io.outputs import check_output_dir, writing

    try:
        if fmt == "lerobot":
            _export_lerobot(logs, out, fps, camera)
            return
        if len(logs) != 1:
            raise fail(f"--format {fmt} exports one log at a time, got {len(logs)}")
        if fmt == "rosbag":
            _export_rosbag(logs[0], out, overwrite)
            return
        from teleoplab.io.sessionlog_export import export_session

        check_output_dir(out, overwrite=overwrite)
        with writing(out):
            files = export_session(logs[0], out, fmt)
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    typer.echo(f"wrote {len(files)} files to {out}")


def _export_rosbag(log: Path, out: Path, overwrite: bool) -> None:
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.io.rosbag_export import export_rosbag

    check_output_file(out, overwrite=overwrite, option="--out")
    with writing(out):
        export_rosbag(log, out)
    typer.echo(f"wrote ROS 1 bag {out}")


def _export_lerobot(logs: list[Path], out: Path, fps: int, camera_px: int) -> None:
    from teleoplab.io.lerobot_export import export_lerobot
    from teleoplab.io.lerobot_frames import Episode
    from teleoplab.io.sessionlog import Session, read_session
    from teleoplab.studies.episodes import session_episodes

    def sources() -> Iterator[tuple[Session, str, list[Episode]]]:  # one log at a time
        for path in logs:
            session = read_session(path)
            yield session, path.name, session_episodes(session)

    camera = None
    if camera_px < 0:
        raise fail(f"--camera must be a size in pixels >= 0, got {camera_px}")
    if camera_px:
        from teleoplab.studies.pick_and_place.dataset import LoggedSceneCamera

        camera = LoggedSceneCamera(camera_px, camera_px)
    summary = export_lerobot(sources(), out, fps=fps, camera=camera)
    typer.echo(
        f"wrote LeRobot dataset {summary.codebase_version} to {out}: {summary.episodes} "
        f"episodes, {summary.frames} frames at {fps} fps; features {', '.join(summary.features)}"
    )


def register(parent: typer.Typer) -> None:
    parent.command("run", cls=lazy_help(epilog=_backends_help))(run)
    parent.command("replay")(replay)
    parent.command("export")(export)
