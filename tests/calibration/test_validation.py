"""The four validation tests of 2.5 on people whose mapping is known exactly."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.calibration.preprocess import Preprocessed, preprocess
from teleoplab.calibration.validation import (
    MODEL_NAMES,
    fit_mapping,
    rows_to_frame,
    run_validation,
    validation_test,
)
from teleoplab.errors import InputError

from .fakes import fake_recording


@pytest.fixture(scope="module")
def recs() -> list[Preprocessed]:
    out = []
    for subject, theta in (("s1", 0.15), ("s2", -0.10)):  # two people, two mappings
        for trial, motion in enumerate(("ch3/top-left", "ch3/bottom-right"), start=1):
            rec = fake_recording(motion, theta=theta, noise_m=0.001, subject=subject,
                                 trial=trial, seed=trial)  # fmt: skip
            out.append(preprocess(rec))
    return out


SEGMENTS = {"variable-similarity": {"method": "segments"}}


@pytest.fixture(scope="module")
def rows(recs: list[Preprocessed]) -> list:
    # the dissertation's segment fit keeps this fast; the refined default runs in the last test
    return run_validation(recs, decimate=3, settings=SEGMENTS)


def test_every_test_gives_a_row_per_model_and_recording(
    recs: list[Preprocessed], rows: list
) -> None:
    frame = rows_to_frame(rows)
    assert len(frame) == 4 * len(MODEL_NAMES) * len(recs)
    assert set(frame["test"]) == {1, 2, 3, 4}
    assert frame["error_m"].notna().all()


def test_data_driven_models_recover_a_known_similarity(rows: list) -> None:
    frame = rows_to_frame(rows)
    frame = frame[frame["test"].isin([1, 3])]
    means = frame.groupby("model")["error_m"].mean()
    for model in ("similarity", "affine", "variable-similarity"):
        assert means[model] < 0.0025, model  # the noise (median 1.65 mm), nothing more
    assert means["cartesian"] > 5 * means["similarity"]  # it cannot undo the rotation


def test_leave_one_subject_out_trains_only_on_the_others(rows: list) -> None:
    frame = rows_to_frame(rows)
    sim = frame[frame["model"] == "similarity"].groupby("test")["error_m"].mean()
    # the other person's rotation differs by 0.25 rad: test 4 must pay for it, test 3 not
    assert sim[4] > 10 * sim[3]


def test_fitted_similarity_is_the_inverse_of_the_one_put_in(recs: list[Preprocessed]) -> None:
    s1 = [r for r in recs if r.metadata.subject == "s1"]
    mapping = fit_mapping("similarity", s1, validation_arm_length_m=0.62)
    p = mapping.params_
    assert p.scale == pytest.approx(1.4, rel=2e-3)
    assert p.theta_rad == pytest.approx(0.15, abs=2e-3)


def test_cartesian_uses_the_validation_subjects_arm() -> None:
    rec = preprocess(fake_recording("ch3/top-left"))
    m = fit_mapping("cartesian", [rec], validation_arm_length_m=0.5)
    assert m.params_.scale == pytest.approx(rec.metadata.robot_arm_length_m / 0.5)


def test_tests_that_cannot_run_say_why(recs: list[Preprocessed]) -> None:
    one_subject = [r for r in recs if r.metadata.subject == "s1"]
    with pytest.raises(InputError, match="two or more subjects"):
        validation_test(4, one_subject)
    with pytest.raises(InputError, match="two or more recordings"):
        validation_test(3, one_subject[:1])
    with pytest.raises(InputError, match="unknown validation test"):
        validation_test(5, recs)
    with pytest.raises(InputError, match="share a subject"):
        validation_test(1, [recs[0], recs[0]])
    assert np.isfinite([r.error_m for r in validation_test(2, recs[:1])]).all()


def test_variable_similarity_segments_never_straddle_two_training_recordings(
    recs: list[Preprocessed],
) -> None:
    from teleoplab.mapping import VariableSimilarity

    train = recs[:2]
    got = fit_mapping("variable-similarity", train, validation_arm_length_m=0.6,
                      settings=SEGMENTS["variable-similarity"])  # fmt: skip
    human = np.vstack([r.human_xy_m for r in train])
    robot = np.vstack([r.robot_xy_m for r in train])
    ids = np.repeat([0, 1], [len(r) for r in train])
    want = VariableSimilarity("segments", allow_fold=True).fit(human, robot, recording_ids=ids)
    assert got.params_ == want.params_
    blind = VariableSimilarity("segments", allow_fold=True).fit(human, robot)
    assert blind.params_ != want.params_  # the boundary matters, so the ids were used


def test_rows_do_not_depend_on_the_number_of_threads(recs: list[Preprocessed]) -> None:
    one = validation_test(4, recs, settings=SEGMENTS, threads=1)
    two = validation_test(4, recs, settings=SEGMENTS, threads=2)
    assert one == two


def test_training_labels_never_join_the_pieces_of_a_cut_recording() -> None:
    from dataclasses import replace

    from teleoplab.calibration.streams import HandStream
    from teleoplab.calibration.validation import TrainingSet

    rec = fake_recording("ch2/3")
    keep = (rec.hand.t_s < 50.0) | (rec.hand.t_s >= 53.0)
    cut = preprocess(replace(rec, hand=HandStream(rec.hand.t_s[keep], rec.hand.xy_m[keep])))
    ids = TrainingSet.stack([cut, preprocess(rec)]).recording_ids
    assert len(np.unique(ids)) == 3  # two pieces, then the whole recording
    assert (np.diff(ids) >= 0).all()
