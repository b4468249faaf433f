"""The 3-D mimicry set (6.2): chapter 2's motions lifted into space, and 2.5's validation
tests run on 3-D recordings of it."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.calibration.synthetic3d import synthetic_session_3d
from teleoplab.calibration.trajectories import CHAPTER2_MOTIONS
from teleoplab.calibration.trajectories3d import (
    MIMICRY_3D_MOTIONS,
    LiftedMotion,
    Plane,
    get_motion_3d,
)
from teleoplab.calibration.validation import rows_to_frame, validation_test
from teleoplab.errors import ConfigError
from teleoplab.mapping import VariableSimilarity3D, VariableSimilarity3DParams


def test_a_flat_lift_at_shoulder_height_is_the_planar_motion() -> None:
    motion = CHAPTER2_MOTIONS["ch2/4"]
    t = np.linspace(0.0, motion.duration_s, 500)
    lifted = LiftedMotion("flat", motion, Plane()).position(t)
    np.testing.assert_array_equal(lifted[:, :2], motion.position(t))
    assert not lifted[:, 2].any()


def test_lifting_keeps_lengths_and_timing() -> None:
    for name, lifted in MIMICRY_3D_MOTIONS.items():
        planar = lifted.motion
        assert lifted.duration_s == planar.duration_s, name
        loop3, loop2 = lifted.loop_polyline(2000), planar.loop_polyline(2000)
        length = [np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in (loop3, loop2)]
        assert length[0] == pytest.approx(length[1], rel=1e-12), name


def test_the_set_fills_a_volume_within_the_pr2_arms_reach() -> None:
    points = np.vstack([m.loop_polyline() for m in MIMICRY_3D_MOTIONS.values()])
    assert np.ptp(points[:, 2]) >= 0.24 - 1e-12  # three heights, 0.12 m apart
    assert np.linalg.norm(points, axis=1).max() < PR2_RIGHT_ARM.reach_m
    singular = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    assert singular.min() / np.sqrt(len(points)) > 0.05  # > 5 cm spread along every axis
    tilted = [m for m in MIMICRY_3D_MOTIONS.values() if m.plane.tilt_rad]
    assert len(tilted) == 2 and all(np.ptp(m.loop_polyline()[:, 2]) > 0.1 for m in tilted)


def test_unknown_motions_and_planes_are_refused() -> None:
    with pytest.raises(ConfigError, match="unknown 3-D motion"):
        get_motion_3d("3d/9")
    with pytest.raises(ConfigError, match="under 90"):
        Plane(tilt_rad=2.0)


@pytest.mark.slow  # fits four models per fold (about 2 s on a quiet machine)
def test_validation_tests_of_2_5_run_on_3d_recordings() -> None:
    """Tests 2 and 4 of 2.5 on a known 3-D distortion: every model gets a row per held-out
    recording, and the 3-D variable similarity predicts best, Cartesian scaling worst."""
    p = np.zeros(28)
    p[[0, 3, 6, 12, 15, 19, 23]] = [0.2, 0.8, 0.2, 0.3, 0.1, -0.05, -0.3]
    person = VariableSimilarity3D.from_params(VariableSimilarity3DParams.from_vector(p))
    recs = synthetic_session_3d(person, subjects=2, loops=2, rate_hz=60.0)
    assert recs[0].human_xy_m.shape[1] == 3
    for test in (2, 4):
        frame = rows_to_frame(validation_test(test, recs))
        assert len(frame) == 4 * len(recs)
        error = frame.groupby("model").error_m.mean()
        assert error["variable-similarity"] < error["similarity"] < error["cartesian"]
        # The variable similarity nests the affine map at finite numbers (flat s and r
        # fields, γ slopes = A - s R), so its least-squares optimum is no worse on the
        # training recordings (the refinement is a local search from the segment fit, so
        # this is an argument, not a guarantee); held out, its 16 more numbers over >= 1,350
        # samples of 3 coordinates per fit cost under 1 % in RMS (p / 3n of the variance),
        # and this person is not affine: it predicts better (11.1 against 13.6 mm in test 2,
        # 15.6 against 21.0 mm in test 4). Before the scale bound (vs_refine.ScaleBound) one
        # test-2 fit walked to eq. 2.4.6's limit at infinity (s_c = 5472), was refused, kept
        # its biased segment fit, and the affine won (16.1 against 13.6 mm).
        assert error["variable-similarity"] < error["affine"]
