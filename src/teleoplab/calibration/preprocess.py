"""From a mimicry recording to matched hand/robot samples at the mocap clock (2.3).

The chain, in the dissertation's order: repair timestamps (drop repeats and backwards steps,
bounded); fill short occlusion gaps and cut long ones; resample the robot stream onto the
120 Hz hand clock by linear interpolation; align the streams in time by the lag minimising the
mean distance under a similarity; drop the first and last seconds ("the first twenty seconds
and the last two seconds of each data set were excluded", 2.3; the washout of 3.3.4 uses 2 s
and 0.5 s). Every repair is counted in the :class:`PreprocessReport`; anything that cannot be
repaired within bounds is refused with an :class:`~teleoplab.errors.InputError`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from teleoplab.calibration.align import find_lag, resample
from teleoplab.calibration.gaps import GapReport, Hole, fill_or_cut_gaps, time_holes
from teleoplab.calibration.recording import Recording, RecordingMetadata
from teleoplab.calibration.timestamps import TimestampRepair, monotonic_mask
from teleoplab.calibration.trajectories import Motion
from teleoplab.errors import ConfigError, InputError
from teleoplab.validation import FloatArray


@dataclass(frozen=True)
class Trim:
    """Seconds dropped at the start (learning the motion) and end (stopping early) (2.3)."""

    start_s: float
    end_s: float


TRIM_CH2 = Trim(20.0, 2.0)
"""2.3's trim, also used for chapter 3's calibration ("nearly identical", 3.3.1)."""
TRIM_WASHOUT = Trim(2.0, 0.5)
"""The shorter trim for the one-minute washout segments (3.3.4)."""
MIN_KEPT_S = 5.0  # a recording must keep at least this much after trimming
MIN_ROBOT_RATE_SHARE = 0.5
"""The robot stream may be this much slower than the hand's. 2.3 recorded the robot at
~1000 Hz and down-sampled it; a PR2's ``joint_states`` come at 100 Hz by default
(pr2_controller_manager's ``joint_state_publish_rate``), below a 120 Hz mocap. Interpolated
linearly from samples 1/60 s apart, every motion of chapters 2-3 is off its path by at most
0.014 mm (0.005 mm from 100 Hz), so half the hand's rate loses nothing; slower is refused."""


def default_trim(protocol: str) -> Trim:
    return TRIM_WASHOUT if protocol == "washout-ch3" else TRIM_CH2


@dataclass(frozen=True)
class PreprocessReport:
    """What preprocessing measured, repaired and dropped."""

    hand_rate_hz: float
    robot_rate_hz: float
    lag_s: float
    lag_cost_m: float
    timestamps: tuple[TimestampRepair, ...]
    gaps: GapReport
    trim: Trim
    kept_s: float
    """Seconds of matched samples kept (sample count / hand rate): holes never count."""
    n_samples: int
    warnings: tuple[str, ...] = ()
    """What the importer assumed (the recording's ``import_warnings``)."""

    def lines(self) -> list[str]:
        ts = ", ".join(f"{r.stream}: {r.repeated} repeated, {r.backwards} backwards"
                       for r in self.timestamps)  # fmt: skip
        g = self.gaps
        return [
            f"rates: hand {self.hand_rate_hz:.1f} Hz, robot {self.robot_rate_hz:.0f} Hz "
            "(irregular) resampled to the hand clock",
            f"lag: {self.lag_s * 1000:+.1f} ms (person behind robot > 0), mean distance "
            f"{self.lag_cost_m * 1000:.1f} mm under a similarity",
            f"timestamps dropped: {ts}",
            f"occlusion gaps: {g.filled_gaps} filled ({g.filled_frames} frames), "
            f"{g.cut_gaps} cut ({g.cut_frames} frames)",
            f"holes (no usable samples > max gap, recording cut there): {len(g.holes)}"
            + "".join(
                f"; {h.stream} at {h.start_s:.2f} s for {h.length_s:.2f} s" for h in g.holes[:5]
            )
            + ("; ..." if len(g.holes) > 5 else ""),
            f"trim: first {self.trim.start_s:g} s, last {self.trim.end_s:g} s; kept "
            f"{self.kept_s:.1f} s, {self.n_samples} samples",
            *(f"warning: {w}" for w in self.warnings),
        ]


@dataclass(frozen=True, eq=False)
class Preprocessed:
    """Matched samples on the hand clock: ``human_xy_m`` and ``robot_xy_m`` are ``(n, 2)`` [m]."""

    metadata: RecordingMetadata
    t_s: FloatArray
    human_xy_m: FloatArray
    robot_xy_m: FloatArray
    report: PreprocessReport
    pieces: np.ndarray | None = None
    """Piece number per sample (the recording is cut at every hole); ``None``: one piece."""

    def __len__(self) -> int:
        return len(self.t_s)

    def halves(self) -> tuple[Preprocessed, Preprocessed]:
        """First and second half by sample count (2.5's test 2)."""
        mid = len(self) // 2
        first, second = slice(0, mid), slice(mid, None)
        return self._part(first), self._part(second)

    def _part(self, s: slice) -> Preprocessed:
        pieces = None if self.pieces is None else self.pieces[s]
        return replace(self, t_s=self.t_s[s], human_xy_m=self.human_xy_m[s],
                       robot_xy_m=self.robot_xy_m[s], pieces=pieces)  # fmt: skip


def preprocess(
    rec: Recording,
    *,
    trim: Trim | None = None,
    max_lag_s: float = 3.0,
    max_fill_s: float = 0.1,
    min_motion_m: float = 0.01,
) -> Preprocessed:
    """Repair, resample, align and trim one recording (2.3); see the module docstring."""
    trim = trim or default_trim(rec.metadata.protocol)
    keep_r, rep_r = monotonic_mask(rec.robot.t_s, "robot")
    keep_h, rep_h = monotonic_mask(rec.hand.t_s, "hand")
    t_r, robot_xy = rec.robot.t_s[keep_r], rec.robot.hand_xy_m[keep_r]
    bad = int((~np.isfinite(robot_xy)).any(axis=1).sum())
    if bad:
        raise InputError(
            f"the robot stream has {bad} sample(s) without a finite hand position; a robot log "
            "never loses samples like motion capture does, so the file is damaged"
        )
    t_h, hand_raw = rec.hand.t_s[keep_h], rec.hand.xy_m[keep_h]
    _check_duration(t_h, trim)
    hand_rate, robot_rate = _check_rates(t_h, t_r)
    hand_xy, valid, gaps = fill_or_cut_gaps(t_h, hand_raw, max_fill_s=max_fill_s)
    _check_moving(hand_xy[valid], "the subject's hand", min_motion_m)
    _check_moving(robot_xy, "the robot's hand", min_motion_m)
    lag = find_lag(t_h[valid], hand_xy[valid], t_r, robot_xy, max_lag_s=max_lag_s)
    start = max(t_h[0], t_r[0] + lag.lag_s) + trim.start_s
    end = min(t_h[-1], t_r[-1] + lag.lag_s) - trim.end_s
    robot_holes = time_holes(t_r, max_fill_s, "robot")
    holes = time_holes(t_h, max_fill_s, "hand") + gaps.holes + robot_holes
    sel = valid & (t_h >= start) & (t_h <= end) & ~_in_holes(t_h - lag.lag_s, robot_holes)
    kept_s = float(sel.sum()) / hand_rate  # real samples only: holes never count as kept
    if kept_s < MIN_KEPT_S:
        raise InputError(
            f"after alignment, the trim ({trim.start_s:g} s + {trim.end_s:g} s) and "
            f"{len(holes)} hole(s) of {sum(h.length_s for h in holes):.1f} s, {kept_s:.1f} s "
            f"of data remain, less than {MIN_KEPT_S:g} s"
        )
    t = t_h[sel]
    report = PreprocessReport(hand_rate, robot_rate, lag.lag_s, lag.cost_m, (rep_r, rep_h),
                              replace(gaps, holes=holes), trim, kept_s, int(sel.sum()),
                              rec.metadata.import_warnings)  # fmt: skip
    return Preprocessed(rec.metadata, t, hand_xy[sel], resample(t_r, robot_xy, t - lag.lag_s),
                        report, _pieces(t, np.flatnonzero(sel), max_fill_s))  # fmt: skip


def _in_holes(t_s: FloatArray, holes: tuple[Hole, ...]) -> np.ndarray:
    """Which of ``t_s`` fall strictly inside a hole (no samples to interpolate from there)."""
    inside = np.zeros(len(t_s), dtype=bool)
    for h in holes:
        inside |= (t_s > h.start_s) & (t_s < h.start_s + h.length_s)
    return inside


def _pieces(t_s: FloatArray, index: np.ndarray, max_gap_s: float) -> np.ndarray:
    """Piece number of each kept sample: a new piece after every cut or hole."""
    cut = (np.diff(index) > 1) | (np.diff(t_s) > max_gap_s + 1e-9)
    return np.concatenate(([0], np.cumsum(cut))).astype(np.int64)


def check_loops(
    option: str, motions: Iterable[Motion], loops: int | None, trim: Trim, max_lag_s: float = 3.0
) -> None:
    """Refuse ``loops`` per motion too few for a recording to survive preprocessing: the trim,
    :data:`MIN_KEPT_S` and the alignment search's ``max_lag_s`` (a ConfigError naming the
    option and the fewest loops that do)."""
    if loops is None:
        return
    need_s = trim.start_s + trim.end_s + MIN_KEPT_S + max_lag_s
    for motion in motions:
        if replace(motion, n_loops=loops).duration_s < need_s:
            fewest = next(n for n in range(loops, 1000)
                          if replace(motion, n_loops=n).duration_s >= need_s)  # fmt: skip
            raise ConfigError(
                f"{option} = {loops}: {loops} loop(s) of {motion.name} last "
                f"{replace(motion, n_loops=loops).duration_s:.1f} s, but preprocessing trims "
                f"{trim.start_s + trim.end_s:g} s and needs {MIN_KEPT_S:g} s more (and "
                f"{max_lag_s:g} s for the alignment): every recording would be refused; "
                f"use at least {fewest}"
            )


def _check_duration(t_h: FloatArray, trim: Trim) -> None:
    span = float(t_h[-1] - t_h[0])
    if span < trim.start_s + trim.end_s + MIN_KEPT_S:
        raise InputError(
            f"the recording lasts {span:.1f} s, shorter than the trim ({trim.start_s:g} s at the "
            f"start + {trim.end_s:g} s at the end) plus {MIN_KEPT_S:g} s to fit; record longer "
            "or pass a shorter trim"
        )


def _check_rates(t_h: FloatArray, t_r: FloatArray) -> tuple[float, float]:
    """Hand at a constant rate (dropped frames allowed), robot at least
    :data:`MIN_ROBOT_RATE_SHARE` as fast."""
    dt = np.diff(t_h)
    step = float(np.median(dt))
    frames = dt / step
    off_grid = np.abs(frames - np.round(frames)) > 0.1
    if off_grid.mean() > 0.05:
        raise InputError(
            f"the hand stream is not at a constant rate: {off_grid.mean():.0%} of its intervals "
            f"are not whole multiples of {step * 1000:.2f} ms; is it the mocap stream?"
        )
    hand_rate = 1.0 / step
    robot_rate = (len(t_r) - 1) / float(t_r[-1] - t_r[0])
    if robot_rate < MIN_ROBOT_RATE_SHARE * hand_rate:
        raise InputError(
            f"the robot stream ({robot_rate:.1f} Hz) is much slower than the hand stream "
            f"({hand_rate:.1f} Hz); 2.3 resamples the robot onto the hand's clock, so it must "
            f"come at least {MIN_ROBOT_RATE_SHARE:g} x as fast (are the two files swapped?)"
        )
    return hand_rate, robot_rate


def _check_moving(xy: FloatArray, what: str, min_motion_m: float) -> None:
    spread = float(np.sqrt(np.var(xy[:, 0]) + np.var(xy[:, 1]))) if len(xy) else 0.0
    if spread < min_motion_m:
        raise InputError(
            f"{what} did not move (position spread {spread * 1000:.1f} mm < "
            f"{min_motion_m * 1000:.0f} mm): nothing to calibrate from"
        )


__all__ = [
    "MIN_KEPT_S",
    "TRIM_CH2",
    "TRIM_WASHOUT",
    "PreprocessReport",
    "Preprocessed",
    "Trim",
    "check_loops",
    "default_trim",
    "preprocess",
]
