"""One person's mimicry scores (6.2's diagnostic), computed the same way for everyone.

6.2: "the motion mimicking task could be repurposed as a diagnostic tool because errors made
during this task generalize across a population". From one person's analysed recordings
(:class:`~teleoplab.studies.mimicry.metrics.SubjectAnalysis`):

- ``heldout_error_mm``: their own variable similarity's error on a recording it was not
  fitted to (2.5's test 3, mean over recordings): how predictable their errors are;
- ``systematic_error_mm``: what Cartesian scaling leaves (test 1 of ``cartesian``: median
  distance, centres aligned): the size of their systematic errors;
- ``rotation_deg``: the rotation of their best similarity (2.4.2), the mean direction of
  their errors (counter-clockwise positive);
- ``rotation_slope_deg_per_10cm``: how that rotation changes to the right (their variable
  similarity's ``a_theta``; Ghez et al.'s position-dependent directional bias, Fig. 2.10);
- ``drift_mm_per_min``: how fast their hand's position drifts against the robot's
  (proprioceptive drift, 2.5), the median over recordings of the residual's linear trend;
- ``lag_s``: their lag behind the robot (2.3's alignment, median over recordings);
- ``coverage``: the share of their workspace semicircle (arm length) whose 2 cm cells the
  hand visited.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.studies.mimicry.metrics import SubjectAnalysis
from teleoplab.validation import FloatArray

if TYPE_CHECKING:
    from teleoplab.calibration.preprocess import Preprocessed

COVERAGE_CELL_M = 0.02
MAP_CELL_M = 0.05
MAP_EXTENT_M = (-0.75, 0.0, 0.75, 0.75)  # x_min, y_min, x_max, y_max of the error map
MIN_CELL_SAMPLES = 60  # half a second of samples before a cell's mean error counts

SCORES = {  # name: (label, unit)
    "heldout_error_mm": ("held-out error of their own fit (test 3)", "mm"),
    "systematic_error_mm": ("systematic error left by Cartesian scaling", "mm"),
    "rotation_deg": ("mean direction of their errors (rotation)", "deg"),
    "rotation_slope_deg_per_10cm": ("rotation change per 10 cm to the right", "deg/10 cm"),
    "drift_mm_per_min": ("proprioceptive drift", "mm/min"),
    "lag_s": ("lag behind the robot", "s"),
    "coverage": ("workspace covered", "share"),
}


@dataclass(frozen=True)
class PersonScores:
    subject: str
    values: dict[str, float]
    cell_error_mm: FloatArray  # (ny, nx) mean error after the reference mapping; NaN: no data


def person_scores(s: SubjectAnalysis, reference_mapping: object) -> PersonScores:
    """Every score of :data:`SCORES`, and the error map after ``reference_mapping``."""
    from teleoplab.calibration.validation import TrainingSet

    rows = [r for r in s.rows if r.test == 3 and r.model == "variable-similarity"]
    cart = [r for r in s.rows if r.test == 1 and r.model == "cartesian"]
    sim = TrainingSet.stack(s.recordings).fit("similarity", s.arm_length_m)
    values = {
        "heldout_error_mm": 1000 * float(np.mean([r.error_m for r in rows])),
        "systematic_error_mm": 1000 * float(np.mean([r.error_m for r in cart])),
        "rotation_deg": float(np.rad2deg(sim.params_.theta_rad)),
        "rotation_slope_deg_per_10cm": float(np.rad2deg(s.vs_mapping.params_.a_theta_rad_per_m))
        / 10,
        "drift_mm_per_min": float(np.median([_drift_mm_per_min(r) for r in s.recordings])),
        "lag_s": float(np.median([r.report.lag_s for r in s.recordings])),
        "coverage": _coverage(np.vstack([r.human_xy_m for r in s.recordings]), s.arm_length_m),
    }
    return PersonScores(s.subject, values, _cell_errors(s, reference_mapping))


def _drift_mm_per_min(rec: Preprocessed) -> float:
    """Speed of the linear trend of ``robot - similarity(human)`` over the recording."""
    from teleoplab.mapping import Similarity

    t, h, r = rec.t_s, rec.human_xy_m, rec.robot_xy_m
    gap = r - Similarity().fit(h, r).transform(h)
    tc = t - t.mean()
    slope = (tc @ (gap - gap.mean(axis=0))) / float(tc @ tc)  # m/s per coordinate
    return float(np.hypot(*slope)) * 1000 * 60


def _coverage(human_xy_m: FloatArray, arm_m: float) -> float:
    from teleoplab.mapping.workspace import semicircle_grid

    cells, _ = semicircle_grid(arm_m, COVERAGE_CELL_M)
    visited = {tuple(c) for c in np.floor(human_xy_m / COVERAGE_CELL_M).astype(int).tolist()}
    keys = np.floor(cells / COVERAGE_CELL_M).astype(int).tolist()
    return float(np.mean([tuple(k) in visited for k in keys]))


def map_shape() -> tuple[int, int]:
    x0, y0, x1, y1 = MAP_EXTENT_M
    return round((y1 - y0) / MAP_CELL_M), round((x1 - x0) / MAP_CELL_M)


def _cell_errors(s: SubjectAnalysis, mapping: object) -> FloatArray:
    """Mean distance per 5 cm cell between the robot and the reference mapping of the hand,
    centres aligned per recording (as 2.5's error); cells with under half a second: NaN."""
    ny, nx = map_shape()
    x0, y0 = MAP_EXTENT_M[:2]
    total, count = np.zeros(ny * nx), np.zeros(ny * nx)
    for rec in s.recordings:
        mapped = mapping.transform(rec.human_xy_m)  # type: ignore[attr-defined]
        mapped += rec.robot_xy_m.mean(axis=0) - mapped.mean(axis=0)
        err = np.hypot(*(mapped - rec.robot_xy_m).T)
        i = np.floor((rec.human_xy_m[:, 0] - x0) / MAP_CELL_M).astype(int)
        j = np.floor((rec.human_xy_m[:, 1] - y0) / MAP_CELL_M).astype(int)
        ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        k = j[ok] * nx + i[ok]
        total += np.bincount(k, weights=err[ok], minlength=ny * nx)
        count += np.bincount(k, minlength=ny * nx)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count >= MIN_CELL_SAMPLES, 1000 * total / count, np.nan)
    return mean.reshape(ny, nx)


__all__ = ["MAP_CELL_M", "MAP_EXTENT_M", "SCORES", "PersonScores", "map_shape", "person_scores"]
