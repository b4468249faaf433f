"""``teleoplab run | replay | export``: live sessions, exact replays, logs to tables.

The backends ``run`` offers, their summaries and options all come from the registry
(:mod:`teleoplab.runtime.registry`): a lab's plug-in appears in ``teleoplab run --help`` as
soon as it is installed, and ``run`` builds a :class:`~teleoplab.runtime.session.SessionConfig`
and lets it say what is wrong.
"""

from __future__ import annotations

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
        str, typer.Option(help=f"Haptic device, or none (no haptic chain). {BACKEND}")
    ] = "sim",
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
    """
    from teleoplab.errors import TeleoplabError
    from teleoplab.runtime.session import SessionConfig

    backends = {"tracker": tracker, "robot": robot, "gripper": gripper, "haptic": haptic}
    try:
        config = SessionConfig(
            tracker=tracker,
            robot=robot,
            gripper=gripper,
            haptic=haptic,
            options=_options(backends, option or []),
            modalities=tuple(haptics.split(",")),
            clock=clock,
            duration_s=duration,
            publish_lsl=publish_lsl,
            rt_priority=rt_priority,
            seed=seed,
        )
        result = _run_with_progress(config, log, _mapping(mapping))
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    _report(result, log, config.clock == "wall")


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


def _run_with_progress(config: SessionConfig, log: Path, mapping: PointMapping | None) -> RunResult:
    from tqdm import tqdm

    from teleoplab.runtime.session import run_session

    total = round(config.duration_s / config.period_s)
    bar = tqdm(total=total, unit="tick", desc="run", leave=False)

    def on_tick(runtime: Runtime, t_s: float) -> None:
        n = runtime.timing.n
        if n % 1000 == 0:  # live figures over the last second
            live = runtime.timing.live()
            bar.set_postfix(
                p99_late_ms=f"{live.get('lateness_p99_ms', 0):.3f}",
                p99_tick_ms=f"{live.get('tick_p99_ms', 0):.3f}",
                state=runtime.safety.state.name,
            )
            bar.update(n - bar.n)

    try:
        return run_session(config, log, mapping=mapping, on_tick=on_tick)
    finally:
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
        if kind in SAFETY_STOPS:
            why = data.get("reason") or "no hand samples"
            typer.echo(f"safety: {kind} at {t_s:.3f} s ({why}): {SAFETY_STOPS[kind]}")


def replay(
    log: Annotated[
        Path,
        typer.Argument(help="A runtime session log (teleoplab run, a protocol on the runtime)."),
    ],
    out: Annotated[Path | None, typer.Option(help="Where to write the replay's own log.")] = None,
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
    from teleoplab.runtime.replay import replay_log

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
    typer.echo(f"reproduced exactly (replay written to {report.replayed})")


def export(
    log: Annotated[Path, typer.Argument(help="A session log.")],
    out: Annotated[Path, typer.Option(help="Folder for the tables.")],
    fmt: Annotated[str, typer.Option("--format", help="csv or parquet.")] = "csv",
) -> None:
    """Write every stream of a session log as a table (t_s plus one column per field), the
    events as a table, and the metadata and stream specs (units, frames) as JSON."""
    from teleoplab.io.sessionlog_export import export_session

    files = export_session(log, out, fmt)
    typer.echo(f"wrote {len(files)} files to {out}")


def register(parent: typer.Typer) -> None:
    parent.command("run", cls=lazy_help(epilog=_backends_help))(run)
    parent.command("replay")(replay)
    parent.command("export")(export)
