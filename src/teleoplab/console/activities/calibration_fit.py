"""From a console calibration pass to the person's mappings, with the report and the figure.

The samples of each viewing become a mimicry recording (the format ``teleoplab calibrate``
reads, ``docs/recording.md``) written next to the session log, and the recordings are fitted
by :func:`teleoplab.calibration.report.calibrate` -- the same preprocessing (2.3), held-out
errors (2.5), individual variable-similarity fit (2.4.4) and geometry/verdict (3.5) as the
command. Cartesian scaling (2.4.1) is fitted to the same matched samples, as in the study
(:func:`teleoplab.studies.targeting.protocol._fit_mappings`). The figure is Fig. 3.4's warped
workspace for this one person (:func:`teleoplab.analysis.warp_figure.warp_figure`).

The pointer is event-driven; motion capture, which the preprocessing expects, samples at a
constant 120 Hz (2.3). So the hand samples are put on a 120 Hz grid by linear interpolation
(what 2.3 does to the robot stream), and grid points farther than ``max_gap_s`` from any
sample (the pointer stopped reporting) become NaN, which the preprocessing fills or cuts as it
does occlusions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.calibration.preprocess import Trim, preprocess
from teleoplab.calibration.recording import Recording, RecordingMetadata, write_recording
from teleoplab.calibration.streams import HandStream, RobotStream
from teleoplab.console.activities.calibration_motion import SampleLog, Viewing
from teleoplab.errors import InputError
from teleoplab.validation import FloatArray

CAPTURE_RATE_HZ = 120.0  # the Vicon rate of 3.2.2, which the preprocessing expects
MAX_GAP_S = 0.05  # grid points this far from a pointer sample are a gap (NaN)
LAG_TAIL_S = 1.0  # hand samples kept after a viewing's end: the person lags the robot (2.3)


def on_capture_grid(
    t_s: FloatArray,
    xy_m: FloatArray,
    rate_hz: float = CAPTURE_RATE_HZ,
    max_gap_s: float = MAX_GAP_S,
) -> tuple[FloatArray, FloatArray]:
    """Irregular samples -> a constant-rate stream (linear interpolation; NaN in gaps)."""
    if len(t_s) < 2:
        raise InputError("the pointer sent fewer than two samples during this viewing")
    grid = np.arange(np.ceil(t_s[0] * rate_hz), np.floor(t_s[-1] * rate_hz) + 1) / rate_hz
    xy = np.column_stack([np.interp(grid, t_s, xy_m[:, k]) for k in range(2)])
    nearest = np.searchsorted(t_s, grid)
    after = t_s[np.minimum(nearest, len(t_s) - 1)] - grid
    before = grid - t_s[np.maximum(nearest - 1, 0)]
    xy[np.minimum(np.abs(after), np.abs(before)) > max_gap_s] = np.nan
    return grid, xy


def viewing_samples(
    viewing: Viewing, hands: SampleLog, robot: SampleLog
) -> tuple[float, FloatArray, FloatArray, FloatArray, FloatArray]:
    """One viewing's robot samples (``q0, q1, x, y`` per tick) and the person's hand samples
    (to ``LAG_TAIL_S`` after its end): ``(start_s, t_robot, robot, t_hand, hand)``."""
    t_r, r = robot.between(viewing.start_s, viewing.end_s)
    t_h, h = hands.between(viewing.start_s, viewing.end_s + LAG_TAIL_S)
    return viewing.start_s, t_r, r, t_h, h


def viewing_recording(
    metadata: RecordingMetadata,
    samples: tuple[float, FloatArray, FloatArray, FloatArray, FloatArray],
) -> Recording:
    """A mimicry recording of one viewing's samples, on the viewing's clock (0 = the robot
    starts tracing); the hand on the capture grid (:func:`on_capture_grid`)."""
    t0, t_r, r, t_h, h = samples
    if len(t_r) < 2:
        raise InputError(f"no robot samples during viewing {metadata.trial} ({metadata.motion})")
    grid, hand_xy = on_capture_grid(t_h, h)
    return Recording(
        metadata,
        RobotStream(t_r - t0, r[:, :2], r[:, 2:4]),
        HandStream(grid - t0, hand_xy),
    )


def fit_viewings(
    viewings: list[tuple[RecordingMetadata, tuple[Any, ...]]], folder: Path, **settings: Any
) -> CalibrationOutcome:
    """Recordings from ``(metadata, viewing_samples(...))`` pairs, then :func:`fit_pass`
    (run in a worker process: everything here pickles)."""
    recordings = [viewing_recording(meta, samples) for meta, samples in viewings]
    return fit_pass(recordings, folder, **settings)


@dataclass
class CalibrationOutcome:
    """A fitted pass: the individual fit, Cartesian scaling, the report and where files went."""

    individual: Any
    cartesian: Any
    report: Any
    arm_length_m: float
    recordings: list[Path]
    figure: Path
    report_json: Path
    summary: dict[str, Any] = field(default_factory=dict)


def fit_pass(
    recordings: list[Recording],
    folder: Path,
    *,
    trim: Trim,
    max_lag_s: float,
    min_data_s: float,
    arm_length_m: float,
) -> CalibrationOutcome:
    """Write the recordings, fit them as ``teleoplab calibrate`` does, draw Fig. 3.4 for this
    person and write the report (JSON). Raises :class:`InputError` for unusable data."""
    from teleoplab.calibration.report import calibrate, front_workspace
    from teleoplab.calibration.validation import fit_mapping

    folder.mkdir(parents=True, exist_ok=True)
    paths = [
        write_recording(
            folder / f"calibration_{k:02d}_{r.metadata.motion.replace('/', '-')}.mcap", r
        )
        for k, r in enumerate(recordings)
    ]
    individual, report = calibrate(
        recordings, "variable-similarity", trim=trim, max_lag_s=max_lag_s, min_data_s=min_data_s
    )
    matched = [preprocess(r, trim=trim, max_lag_s=max_lag_s) for r in recordings]
    cartesian = fit_mapping("cartesian", matched, validation_arm_length_m=arm_length_m)
    figure = folder / "warped_workspace.png"
    _draw_warp(individual, arm_length_m, recordings[0].metadata.subject, figure, front_workspace())
    summary = report_summary(report)
    report_json = folder / "calibration_report.json"
    report_json.write_text(json.dumps(_jsonable(report.to_dict()), indent=2))
    return CalibrationOutcome(
        individual, cartesian, report, arm_length_m, paths, figure, report_json, summary
    )


def _draw_warp(mapping: Any, arm_length_m: float, subject: str, path: Path, robot: Any) -> None:
    from teleoplab.analysis.warp_figure import warp_figure

    fig = warp_figure({subject: (mapping, arm_length_m)}, robot)
    fig.set_size_inches(6.0, 4.8)
    fig.savefig(path, dpi=110)


def report_summary(report: Any) -> dict[str, Any]:
    """What the page shows of a :class:`~teleoplab.calibration.report.CalibrationReport`: the
    verdict, the held-out errors (mm), the geometry and the printed report's lines."""
    g = report.geometry
    return {
        "model": report.model,
        "go": bool(report.verdict.go),
        "verdict": report.verdict.line(),
        "heldout_test": int(report.heldout_test),
        "heldout_error_mm": {k: round(v * 1000, 2) for k, v in report.heldout_error_m.items()},
        "area_scale": _num(g.area_scale),
        "overall_rotation_deg": _num(g.overall_rotation_deg),
        "bijective": bool(g.bijective),
        "robot_workspace_covered": _num(g.robot_workspace_covered),
        "human_workspace_used": _num(g.human_workspace_used),
        "kept_s": round(float(sum(p.kept_s for p in report.preprocessing)), 2),
        "lines": report.lines(),
    }


def _num(x: Any) -> float | None:
    return None if x is None or not np.isfinite(x) else round(float(x), 4)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if hasattr(obj, "item"):  # numpy scalars
        return _jsonable(obj.item())
    return obj


__all__ = [
    "CalibrationOutcome",
    "fit_pass",
    "fit_viewings",
    "on_capture_grid",
    "report_summary",
    "viewing_recording",
    "viewing_samples",
]
