"""``teleoplab run | replay | export``: live sessions, exact replays, logs to tables."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from teleoplab.cli._errors import fail

TRACKERS = ("sim", "lsl", "replay")
ROBOTS = ("sim", "cartesian")
LSL_CHANNELS = {"sim": "x,y,valid", "cartesian": "x,y,z,valid"}  # default stream layouts


def run(
    log: Annotated[Path, typer.Option(help="Session log to write (MCAP; opens in Foxglove).")],
    tracker: Annotated[
        str,
        typer.Option(
            help="Hand tracker: sim (a simulated operator), lsl (a Lab Streaming Layer stream, "
            "e.g. Vicon/OptiTrack/Qualisys), replay (the hand stream of --source)."
        ),
    ] = "sim",
    mapping: Annotated[
        Path | None,
        typer.Option(
            help="Fitted mapping JSON (teleoplab mapping fit); default: the Table 3.1 population "
            "preset."
        ),
    ] = None,
    haptics: Annotated[
        str, typer.Option(help="Feedback modalities, comma-separated: grip,contact,accel, or none.")
    ] = "grip,contact,accel",
    duration: Annotated[float, typer.Option(help="Seconds to run.")] = 10.0,
    clock: Annotated[
        str | None,
        typer.Option(
            help="sim (as fast as possible, deterministic) or wall (real time); default wall for "
            "lsl, sim otherwise."
        ),
    ] = None,
    source: Annotated[
        Path | None,
        typer.Option(
            help="With --tracker replay: the session log whose hand stream drives the robot."
        ),
    ] = None,
    lsl_name: Annotated[
        str, typer.Option(help="LSL stream name of the hand tracker.")
    ] = "teleoplab_hand",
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
    robot: Annotated[
        str,
        typer.Option(
            help="Robot: sim (the planar PR2 arm of chapter 3, elbow-out IK) or cartesian (the "
            "pick-and-place scene's hand on its 3-axis servos, x forward, y left, z up in the "
            "table frame; it takes a 3-D tracker: lsl with a z channel, or replay of a "
            "Cartesian log's hand, under the table-frame identity mapping)."
        ),
    ] = "sim",
    lsl_channels: Annotated[
        str | None,
        typer.Option(
            help="The LSL hand stream's channels in order, comma-separated, from x, y, z, "
            "valid (- for any other channel); default x,y,valid (x,y,z,valid with --robot "
            "cartesian)."
        ),
    ] = None,
    grasp_object: Annotated[
        str,
        typer.Option(
            "--object",
            help="What the simulated PR2 gripper holds (the MuJoCo scene of chapter 5): block "
            "(rigid, 5 cm) or cup (squeezable walls that buckle).",
        ),
    ] = "block",
) -> None:
    """Run a teleoperation session on the simulated robot and log every stream.

    The efferent chain (hand tracker -> mapping -> safety supervisor -> elbow-out IK -> arm)
    and the haptic chain (gripper sensors -> renderer -> device) run at 1 kHz. The simulated
    robot is the MuJoCo PR2 arm, and the PR2 gripper around --object with its pressure arrays
    and wrist accelerometer; the simulated operator wears the MuJoCo device and pinches and
    releases every 4 s, so the feedback of --haptics acts on their fingers. The
    safety supervisor is on: workspace clamp, speed cap, NaN/jump rejection, dropout hold and
    stop (100 ms), clutch and e-stop. The log holds inputs, commands, timing and events;
    `teleoplab replay LOG` re-runs it exactly.

    With --robot cartesian the robot is the scene's hand itself on its three servos (table
    frame) and the chain runs in 3-D: a motion-capture stream with a z channel (--tracker
    lsl, --lsl-channels x,y,z,valid) or a Cartesian log's hand (--tracker replay --source)
    moves it, under the table-frame identity mapping.
    """
    from teleoplab.runtime.lsl_config import ensure_lsl_config

    if tracker not in TRACKERS:
        raise fail(f"--tracker must be one of {', '.join(TRACKERS)}, got {tracker!r}")
    if tracker == "replay" and source is None:
        raise fail("--tracker replay needs --source LOG (the recorded session to play)")
    if tracker == "lsl":
        ensure_lsl_config()
    from teleoplab.sim.objects import OBJECTS

    if grasp_object not in OBJECTS:
        raise fail(f"--object must be one of {', '.join(OBJECTS)}, got {grasp_object!r}")
    _check_robot(robot, tracker, mapping, source)
    config = _config(
        tracker,
        haptics,
        duration,
        clock or ("wall" if tracker == "lsl" else "sim"),
        source,
        lsl_name,
        publish_lsl,
        rt_priority,
        seed,
        grasp_object,
        robot,
        _lsl_channels(lsl_channels or LSL_CHANNELS.get(robot, "x,y,valid"), robot),
    )
    result = _run_with_progress(config, log, _mapping(mapping, robot))
    _report(result, log, config.clock == "wall")


def _config(
    tracker: str,
    haptics: str,
    duration: float,
    clock: str,
    source: Path | None,
    lsl_name: str,
    publish_lsl: bool,
    rt_priority: int | None,
    seed: int,
    grasp_object: str = "block",
    robot: str = "sim",
    lsl_channels: dict[str, int | None] | None = None,
) -> Any:
    from teleoplab.runtime.haptic_chain import parse_modalities
    from teleoplab.runtime.session import SessionConfig

    modalities = parse_modalities(haptics)
    options: dict[str, dict[str, Any]] = {
        "tracker": {"name": lsl_name, **(lsl_channels or {})} if tracker == "lsl" else {},
    }
    if tracker == "replay":
        options["tracker"] = {"log": str(source)}
    options["gripper"] = {"object_name": grasp_object}
    if robot == "cartesian":  # one scene for the hand, the jaw and the device
        options["robot"] = {"object_name": grasp_object}
    return SessionConfig(
        tracker=tracker,
        robot=robot,
        modalities=tuple(modalities),
        clock=clock,
        duration_s=duration,
        options=options,
        publish_lsl=publish_lsl,
        rt_priority=rt_priority,
        seed=seed,
    )


def _check_robot(robot: str, tracker: str, mapping: Path | None, source: Path | None) -> None:
    """A planar arm takes 2-D hands in the shoulder frame, the Cartesian one 3-D hands in the
    table frame: refuse the combinations that would mix them."""
    if robot not in ROBOTS:
        raise fail(f"--robot must be one of {', '.join(ROBOTS)}, got {robot!r}")
    cartesian = robot == "cartesian"
    if cartesian and tracker == "sim":
        raise fail(
            "--robot cartesian takes a 3-D tracker (the sim operator is planar): --tracker lsl "
            "(a stream with a z channel) or --tracker replay --source a Cartesian log"
        )
    if cartesian and mapping is not None:
        raise fail("--mapping is a planar mapping; --robot cartesian uses the table identity")
    if tracker == "replay" and source is not None:
        from teleoplab.io.sessionlog import read_session

        hand = read_session(source).streams.get("hand")
        if hand is None:
            raise fail(f"--source {source} has no hand stream to play")
        if ("z_m" in hand.fields) != cartesian:
            kind = "a 3-D (table-frame)" if "z_m" in hand.fields else "a 2-D"
            want = "--robot cartesian" if "z_m" in hand.fields else "--robot sim"
            raise fail(f"--source {source} has {kind} hand stream; it drives {want}")


def _lsl_channels(text: str, robot: str) -> dict[str, int | None]:
    """``"x,y,z,valid"`` -> the LslHandTracker's channel options."""
    names = [n.strip() for n in text.split(",")]
    unknown = set(names) - {"x", "y", "z", "valid", "-"}
    wanted = {"x", "y", "z"} if robot == "cartesian" else {"x", "y"}
    repeated = [n for n in set(names) - {"-"} if names.count(n) > 1]
    if unknown or repeated or not wanted <= set(names):
        raise fail(
            f"--lsl-channels must name {', '.join(sorted(wanted))} (and optionally valid, "
            f"- for others) once each, got {text!r}"
        )
    index = {n: i for i, n in enumerate(names)}
    channels: dict[str, int | None] = {
        "x_channel": index["x"],
        "y_channel": index["y"],
        "valid_channel": index.get("valid"),
    }
    if "z" in index:
        channels["z_channel"] = index["z"]
    return channels


def _mapping(path: Path | None, robot: str = "sim") -> Any:
    if robot == "cartesian":
        from teleoplab.runtime.cartesian import TableMapping

        return TableMapping()
    if path is None:
        return None
    from teleoplab.mapping import load_mapping

    return load_mapping(path)


def _run_with_progress(config: Any, log: Path, mapping: Any) -> Any:
    from tqdm import tqdm

    from teleoplab.runtime.session import run_session

    total = round(config.duration_s / config.period_s)
    bar = tqdm(total=total, unit="tick", desc="run", leave=False)

    def on_tick(runtime: Any, t_s: float) -> None:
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


def _report(result: Any, log: Path, realtime: bool) -> None:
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
    parent.command("run")(run)
    parent.command("replay")(replay)
    parent.command("export")(export)
