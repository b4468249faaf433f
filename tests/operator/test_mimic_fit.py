"""A person without distortion, drift or lag yields, through the whole chain (markers ->
shoulder frame -> preprocessing -> fit), their own comfortable mapping."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import teleoplab.calibration.preprocess as preprocess_mod
from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.operator import comfort_mapping, draw_population
from teleoplab.operator.capture import CaptureSettings


def _ideal_person():
    person = draw_population(3, seed=5)[2]
    mimic = replace(
        person.mimic.without_distortion(),
        comfort_extent=0.9,
        comfort_rotation_rad=np.deg2rad(6.0),
        comfort_offset_xy_m=(-0.03, 0.02),
    )
    body = replace(person.body, shoulder_follow=0.0)
    return replace(person.with_mimic(mimic), body=body)


def _preprocessed(person, capture, motion_name="ch2/2"):
    from teleoplab.calibration.trajectories import CHAPTER2_MOTIONS
    from teleoplab.studies.mimicry.protocol import SubjectPlan
    from teleoplab.studies.mimicry.trial import record_viewing

    plan = SubjectPlan(0, person, 1, out_dir=None, capture=capture)  # type: ignore[arg-type]
    rec = record_viewing(plan, CHAPTER2_MOTIONS[motion_name], 1, np.random.default_rng(4))
    return preprocess_mod.preprocess(rec)


def test_ideal_person_recovers_their_comfortable_mapping_through_the_chain():
    from teleoplab.mapping import Similarity, VariableSimilarity

    person = _ideal_person()
    truth = comfort_mapping(person, PR2_RIGHT_ARM.reach_m)
    pre = _preprocessed(person, CaptureSettings().quiet())
    fit = Similarity().fit(pre.human_xy_m, pre.robot_xy_m).params_
    assert fit.scale == pytest.approx(truth.scale, rel=1e-4)
    assert np.rad2deg(fit.theta_rad - truth.rotation_rad) == pytest.approx(0.0, abs=0.01)
    np.testing.assert_allclose([fit.offset_x_m, fit.offset_y_m], truth.offset_xy_m, atol=1e-4)
    vs = VariableSimilarity(method="segments").fit(pre.human_xy_m, pre.robot_xy_m)
    gap = np.hypot(*(vs.transform(pre.human_xy_m) - truth.to_robot(pre.human_xy_m)).T)
    assert gap.max() < 1e-4  # the position-dependent model finds no position dependence


def test_low_motor_noise_marker_noise_and_gaps_still_give_the_mapping():
    from teleoplab.mapping import Similarity

    ideal = _ideal_person()
    low_noise = replace(ideal.mimic, noise_gain_cv=0.01, noise_direction_rad=np.deg2rad(0.5))
    person = ideal.with_mimic(low_noise)
    truth = comfort_mapping(person, PR2_RIGHT_ARM.reach_m)
    pre = _preprocessed(person, CaptureSettings())
    assert pre.report.gaps.filled_gaps + pre.report.gaps.cut_gaps > 0  # gaps were handled
    fit = Similarity().fit(pre.human_xy_m, pre.robot_xy_m).params_
    assert fit.scale == pytest.approx(truth.scale, rel=5e-3)
    assert np.rad2deg(fit.theta_rad - truth.rotation_rad) == pytest.approx(0.0, abs=0.2)
