"""``teleoplab calibrate``: recordings of a person mimicking the robot -> a fitted mapping."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from teleoplab.arm import pr2_topics as topics
from teleoplab.cli._lazy_help import lazy_help
from teleoplab.cli.mapping import MODEL_HELP, models_help

EXIT_NO_GO = 1


def calibrate(
    recording: Annotated[
        list[Path],
        typer.Option(
            help="A mimicry recording: session log (.mcap), CSV, C3D (robot log in "
            "STEM.robot.csv next to it), XDF or a ROS 1 bag (.bag); or a folder of them "
            "(practice runs skipped, as in 2.5). Repeat for several recordings.",
        ),
    ],
    robot: Annotated[
        list[Path] | None,
        typer.Option(
            help="The robot's CSV log of a C3D recording, if not STEM.robot.csv; repeat "
            "in the order of the C3D --recording options.",
        ),
    ] = None,
    bag_joint_states: Annotated[
        str,
        typer.Option(
            help="ROS bags: the sensor_msgs/JointState topic, or an arm controller's "
            "state (pr2_controllers_msgs/JointTrajectoryControllerState, e.g. "
            "r_arm_controller/state)."
        ),
    ] = topics.JOINT_STATES,
    bag_tracker: Annotated[
        str,
        typer.Option(
            help="ROS bags: the hand's PoseStamped/TransformStamped topic (x, y in the "
            "right-shoulder frame, metres)."
        ),
    ] = topics.HAND_POSE,
    model: Annotated[str, typer.Option(help=MODEL_HELP)] = "variable-similarity",
    out: Annotated[
        Path | None, typer.Option(help="Where to save the fitted mapping (JSON), on GO.")
    ] = None,
    report_json: Annotated[
        Path | None, typer.Option(help="Also write the whole report as JSON here.")
    ] = None,
    force: Annotated[
        bool, typer.Option(help="Save the mapping even when the verdict is NO-GO.")
    ] = False,
    subject: Annotated[str | None, typer.Option(help="Subject id, if the files lack it.")] = None,
    arm_length_m: Annotated[
        float | None,
        typer.Option("--arm-length-m", help="Subject's arm length [m] (shoulder to hand)."),
    ] = None,
    motion: Annotated[
        str | None, typer.Option(help="Motion name (ch2/1 ... ch3/top-right), if missing.")
    ] = None,
    protocol: Annotated[
        str | None, typer.Option(help="mimicry-ch2, calibration-ch3 or washout-ch3, if missing.")
    ] = None,
    trim_start_s: Annotated[
        float | None, typer.Option(help="Seconds dropped at the start (2.3: 20; washout: 2).")
    ] = None,
    trim_end_s: Annotated[
        float | None, typer.Option(help="Seconds dropped at the end (2.3: 2; washout: 0.5).")
    ] = None,
    max_lag_s: Annotated[
        float, typer.Option(help="Search the alignment lag within +- this [s].")
    ] = 3.0,
    max_gap_s: Annotated[
        float,
        typer.Option(
            help="Occlusion gaps up to this long [s] are interpolated; a longer hole in "
            "either stream (no samples) cuts the recording there and is reported."
        ),
    ] = 0.1,
    min_coverage: Annotated[
        float, typer.Option(help="NO-GO below this share (0-1) of the robot's front workspace.")
    ] = 0.6,
    overwrite: Annotated[
        bool, typer.Option(help="Replace existing --out and --report-json files.")
    ] = False,
) -> None:
    """Fit a motion mapping from mimicry recordings and say whether to use it.

    Runs the chain of 2.3 on each recording (timestamp repair, occlusion gaps, resampling the
    robot to the 120 Hz capture clock, alignment by the lag minimising the distance under a
    similarity, trimming), then prints each model's error on held-out data (2.5), the geometry
    of the chosen model's mapping (3.5) and a GO/NO-GO verdict with its reason. NO-GO (exit
    code 1) when the mapping folds, is worse than Cartesian scaling on held-out data, or
    covers too little of the robot's workspace; the mapping is then not saved unless --force.
    """
    from teleoplab.calibration.preprocess import Trim, default_trim
    from teleoplab.calibration.report import calibrate as run
    from teleoplab.io.outputs import check_output_file, writing
    from teleoplab.mapping import save_mapping

    for path, option in ((out, "--out"), (report_json, "--report-json")):
        if path is not None:
            check_output_file(path, overwrite=overwrite, option=option)
    overrides = {
        "subject": subject,
        "human_arm_length_m": arm_length_m,
        "motion": motion,
        "protocol": protocol,
    }
    bag_topics = {"joint_states_topic": bag_joint_states, "tracker_topic": bag_tracker}
    recs = _load(_expand(recording), robot or [], overrides, bag_topics)
    practice = [r for r in recs if r.metadata.motion.endswith("/practice")]
    if practice and len(practice) < len(recs) and any(p.is_dir() for p in recording):
        recs = [r for r in recs if r not in practice]
        typer.echo(f"skipped {len(practice)} practice recording(s) found in the folder(s)")
    trim = None
    if trim_start_s is not None or trim_end_s is not None:
        base = default_trim(recs[0].metadata.protocol)
        trim = Trim(
            base.start_s if trim_start_s is None else trim_start_s,
            base.end_s if trim_end_s is None else trim_end_s,
        )
    mapping, report = run(recs, model, trim=trim, max_lag_s=max_lag_s, max_fill_s=max_gap_s,
                          min_coverage=min_coverage, progress=True)  # fmt: skip
    typer.echo("\n".join(report.lines()))
    if report_json is not None:
        with writing(report_json):
            report_json.write_text(json.dumps(_jsonable(report.to_dict()), indent=2))
        typer.echo(f"report written to {report_json}")
    if out is not None and (report.verdict.go or force):
        with writing(out):
            save_mapping(out, mapping)
        typer.echo(f"mapping written to {out}")
    elif out is not None:
        typer.echo(f"mapping NOT written to {out} (NO-GO; --force writes it anyway)")
    if not report.verdict.go:
        raise typer.Exit(EXIT_NO_GO)


def _expand(paths: list[Path]) -> list[Path]:
    """Folders stand for the recordings in them (session logs, CSV, C3D, XDF), sorted."""
    from teleoplab.calibration.importers import READERS
    from teleoplab.errors import InputError

    out: list[Path] = []
    for path in paths:
        if not path.is_dir():
            out.append(path)
            continue
        found = sorted(p for p in path.rglob("*") if p.suffix.lower() in READERS
                       and not p.name.endswith(".robot.csv"))  # fmt: skip
        if not found:
            raise InputError(f"{path}: no recordings ({', '.join(READERS)}) in this folder")
        out += found
    return out


def _load(
    paths: list[Path],
    robots: list[Path],
    overrides: dict[str, Any],
    bag_topics: dict[str, str] | None = None,
) -> list[Any]:
    """Read every recording; C3D files take their robot log from ``robots`` in order, bags
    their topics from ``bag_topics``."""
    from teleoplab.calibration.importers import load_recording
    from teleoplab.errors import InputError

    c3d = [p for p in paths if p.suffix.lower() == ".c3d"]
    if robots and len(robots) != len(c3d):
        raise InputError(f"{len(robots)} --robot log(s) for {len(c3d)} C3D recording(s)")
    logs = dict(zip(c3d, robots, strict=False))
    recs = []
    for trial, path in enumerate(paths, start=1):
        extra: dict[str, Any] = {"robot_csv": logs[path]} if path in logs else {}
        if path.suffix.lower() == ".bag":
            extra = dict(bag_topics or {})
        recs.append(load_recording(path, overrides=overrides, defaults={"trial": trial}, **extra))
    return recs


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if hasattr(obj, "item"):  # numpy scalars
        return obj.item()
    return obj


def register(parent: typer.Typer) -> None:
    parent.command("calibrate", cls=lazy_help(options={"model": models_help}))(calibrate)
