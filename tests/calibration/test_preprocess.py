"""Preprocessing (2.3): the lag put in comes out; repairs are counted; bad input is refused."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from teleoplab.calibration.preprocess import TRIM_CH2, TRIM_WASHOUT, Trim, default_trim, preprocess
from teleoplab.calibration.recording import Recording
from teleoplab.calibration.streams import HandStream, RobotStream
from teleoplab.errors import InputError

from .fakes import fake_recording


@pytest.mark.parametrize("lag_s", [-0.4, 0.0, 0.237, 1.3])
def test_alignment_recovers_the_lag_put_in(lag_s: float) -> None:
    rec = fake_recording("ch2/6", lag_s=lag_s, noise_m=0.001, seed=3)
    out = preprocess(rec)
    assert out.report.lag_s == pytest.approx(lag_s, abs=2e-3)
    # with the lag removed the person is exactly the inverse similarity (plus noise)
    assert out.report.lag_cost_m < 0.004


def test_trim_drops_the_first_20_and_last_2_seconds() -> None:
    rec = fake_recording("ch2/1", lag_s=0.0)
    out = preprocess(rec)
    assert out.t_s[0] >= rec.hand.t_s[0] + 20.0 - 1e-9
    assert out.t_s[-1] <= rec.robot.t_s[-1] - 2.0 + 1e-9
    assert out.report.kept_s == pytest.approx(rec.hand.t_s[-1] - 22.0, abs=0.02)
    assert default_trim("washout-ch3") == TRIM_WASHOUT and default_trim("mimicry-ch2") == TRIM_CH2


def test_resampled_robot_matches_the_motion_at_the_shifted_times() -> None:
    from teleoplab.calibration.trajectories import get_motion

    rec = fake_recording("ch2/2", lag_s=0.5)
    out = preprocess(rec)
    expected = get_motion("ch2/2").position(out.t_s - out.report.lag_s)
    np.testing.assert_allclose(out.robot_xy_m, expected, atol=5e-5)


def test_gaps_are_filled_or_cut_and_counted() -> None:
    rec = fake_recording("ch2/3")
    xy = rec.hand.xy_m.copy()
    xy[3000:3005] = np.nan  # 42 ms: filled
    xy[5000:5100] = np.nan  # 0.83 s: cut
    holed = replace(rec, hand=HandStream(rec.hand.t_s, xy))
    rep = preprocess(holed).report
    assert (rep.gaps.filled_gaps, rep.gaps.cut_gaps, rep.gaps.cut_frames) == (1, 1, 100)
    assert any("1 filled" in line for line in rep.lines())


def test_repeated_and_backward_timestamps_are_repaired_and_reported() -> None:
    rec = fake_recording("ch2/3")
    t = rec.robot.t_s.copy()
    t[1000] = t[999]
    t[2000] = t[1990]
    robot = RobotStream(t, rec.robot.q_rad, rec.robot.hand_xy_m)
    rep = preprocess(replace(rec, robot=robot)).report
    assert (rep.timestamps[0].repeated, rep.timestamps[0].backwards) == (1, 1)


def _short(rec: Recording, seconds: float) -> Recording:
    keep = rec.hand.t_s < seconds
    return replace(rec, hand=HandStream(rec.hand.t_s[keep], rec.hand.xy_m[keep]))


def test_a_recording_shorter_than_the_trim_is_refused() -> None:
    with pytest.raises(InputError, match=r"lasts 2\d\.\d s, shorter than the trim"):
        preprocess(_short(fake_recording(), 25.0))
    assert len(preprocess(_short(fake_recording(), 25.0), trim=Trim(2.0, 0.5))) > 1000


def test_all_nan_markers_and_a_still_subject_are_refused() -> None:
    rec = fake_recording()
    nan = replace(rec, hand=HandStream(rec.hand.t_s, np.full_like(rec.hand.xy_m, np.nan)))
    with pytest.raises(InputError, match="all NaN"):
        preprocess(nan)
    still = replace(rec, hand=HandStream(rec.hand.t_s, np.full_like(rec.hand.xy_m, 0.3)))
    with pytest.raises(InputError, match="did not move"):
        preprocess(still)


def test_swapped_or_irregular_streams_are_refused() -> None:
    rec = fake_recording()
    slow_robot = RobotStream(rec.robot.t_s[::20], rec.robot.q_rad[::20], rec.robot.hand_xy_m[::20])
    with pytest.raises(InputError, match="much slower than the hand"):  # 50 Hz, hand 120 Hz
        preprocess(replace(rec, robot=slow_robot))
    t = rec.hand.t_s + np.random.default_rng(0).uniform(0, 0.004, len(rec.hand))
    t.sort()
    with pytest.raises(InputError, match="not at a constant rate"):
        preprocess(replace(rec, hand=HandStream(t, rec.hand.xy_m)))


def test_streams_that_do_not_overlap_are_refused() -> None:
    rec = fake_recording()
    late = RobotStream(rec.robot.t_s + 200.0, rec.robot.q_rad, rec.robot.hand_xy_m)
    with pytest.raises(InputError, match="overlap"):
        preprocess(replace(rec, robot=late))


def test_a_lag_beyond_the_search_window_is_refused() -> None:
    with pytest.raises(InputError, match="edge of the search"):
        preprocess(fake_recording("ch2/2", lag_s=4.0))
    assert preprocess(fake_recording("ch2/2", lag_s=4.0), max_lag_s=5.0).report.lag_s == (
        pytest.approx(4.0, abs=2e-3)
    )


def test_a_robot_stream_with_nan_is_refused() -> None:
    rec = fake_recording()
    xy = rec.robot.hand_xy_m.copy()
    xy[500] = np.nan
    with pytest.raises(InputError, match=r"1 sample.*without a finite hand"):
        preprocess(replace(rec, robot=RobotStream(rec.robot.t_s, rec.robot.q_rad, xy)))


def test_closed_form_lag_cost_equals_a_fitted_similarity() -> None:
    from teleoplab.calibration.align import similarity_cost_m
    from teleoplab.mapping import Similarity

    rng = np.random.default_rng(4)
    human = rng.normal(0.0, 0.1, size=(500, 2)) + np.array([0.1, 0.4])
    robot = 1.4 * human @ np.array([[0.8, -0.6], [0.6, 0.8]]).T + rng.normal(0, 0.02, (500, 2))
    mapped = Similarity().fit(human, robot).transform(human)
    want = float(np.mean(np.hypot(*(mapped - robot).T)))
    assert similarity_cost_m(human, robot) == pytest.approx(want, rel=1e-12)


def test_the_lag_grid_matches_one_similarity_fit_per_lag() -> None:
    from teleoplab.calibration.align import _UniformGrid, find_lag
    from teleoplab.mapping import Similarity

    rec = fake_recording("ch2/6", lag_s=0.3, noise_m=0.002, seed=5)
    t_h, h = rec.hand.t_s, rec.hand.xy_m
    fit = find_lag(t_h, h, rec.robot.t_s, rec.robot.hand_xy_m)
    assert fit.lag_s == pytest.approx(0.3, abs=2e-3)
    inside = (t_h >= rec.robot.t_s[0] + 3.0) & (t_h <= rec.robot.t_s[-1] - 3.0)
    grid = _UniformGrid(rec.robot.t_s, rec.robot.hand_xy_m)
    hh, tt = h[inside][::8], t_h[inside][::8]
    for lag, cost in zip(fit.grid_lags_s[::5], fit.grid_costs_m[::5], strict=True):
        robot = grid.at(tt - lag)
        mapped = Similarity().fit(hh, robot).transform(hh)
        assert cost == pytest.approx(np.mean(np.hypot(*(mapped - robot).T)), rel=1e-9)


def _without(t_s: np.ndarray, t0_s: float, t1_s: float) -> np.ndarray:
    return (t_s < t0_s) | (t_s >= t1_s)


def test_a_hole_in_the_robot_stream_cuts_the_recording_and_is_reported() -> None:
    from teleoplab.calibration.trajectories import get_motion

    rec = fake_recording("ch2/2", lag_s=0.25)
    keep = _without(rec.robot.t_s, 40.0, 46.0)  # the robot log lacks 6 s
    robot = RobotStream(rec.robot.t_s[keep], rec.robot.q_rad[keep], rec.robot.hand_xy_m[keep])
    whole, out = preprocess(rec), preprocess(replace(rec, robot=robot))
    expected = get_motion("ch2/2").position(out.t_s - out.report.lag_s)
    assert np.abs(out.robot_xy_m - expected).max() < 1e-4  # never interpolated across it
    (hole,) = out.report.gaps.holes
    assert hole.stream == "robot" and hole.length_s == pytest.approx(6.0, abs=0.01)
    assert out.report.kept_s == pytest.approx(whole.report.kept_s - 6.0, abs=0.05)
    assert len(np.unique(out.pieces)) == 2
    assert any("robot at 4" in line and "for 6.00 s" in line for line in out.report.lines())


def test_a_hand_dropout_with_no_samples_is_a_hole_against_the_kept_time() -> None:
    rec = fake_recording("ch2/3")
    keep = _without(rec.hand.t_s, 50.0, 53.0)  # the tracker delivered nothing for 3 s
    hand = HandStream(rec.hand.t_s[keep], rec.hand.xy_m[keep])
    whole, out = preprocess(rec), preprocess(replace(rec, hand=hand))
    (hole,) = out.report.gaps.holes
    assert hole.stream == "hand" and hole.length_s == pytest.approx(3.0, abs=0.01)
    assert out.report.kept_s == pytest.approx(whole.report.kept_s - 3.0, abs=0.02)
    assert len(np.unique(out.pieces)) == 2


def test_a_clock_jump_never_counts_as_kept_time() -> None:
    rec = fake_recording("ch2/3")
    jump = np.where(rec.hand.t_s >= 60.0, 300.0, 0.0)  # an XDF clock reset: 300 s of nothing
    rjump = np.where(rec.robot.t_s >= 60.0, 300.0, 0.0)
    hand = HandStream(rec.hand.t_s + jump, rec.hand.xy_m)
    robot = RobotStream(rec.robot.t_s + rjump, rec.robot.q_rad, rec.robot.hand_xy_m)
    whole, out = preprocess(rec), preprocess(replace(rec, hand=hand, robot=robot))
    assert out.report.kept_s <= whole.report.kept_s + 1e-9  # real samples only
    assert {h.stream for h in out.report.gaps.holes} == {"hand", "robot"}


def test_cut_occlusions_count_against_the_kept_time() -> None:
    rec = fake_recording("ch2/3")
    xy = rec.hand.xy_m.copy()
    xy[5000:5600] = np.nan  # 5 s occluded: cut
    out = preprocess(replace(rec, hand=HandStream(rec.hand.t_s, xy)))
    assert out.report.kept_s == pytest.approx(preprocess(rec).report.kept_s - 5.0, abs=0.02)
    assert [h.stream for h in out.report.gaps.holes] == ["hand"]
