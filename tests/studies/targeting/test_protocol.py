"""One simulated subject through the whole chapter 3 session: files, surveys, washout, order."""

from __future__ import annotations

from collections import Counter

import pytest

from teleoplab.calibration.recording import read_recording
from teleoplab.errors import FitError
from teleoplab.io.sessionlog import read_session
from teleoplab.mapping import load_mapping, save_mapping
from teleoplab.mapping.params import VariableSimilarityParams
from teleoplab.mapping.variable_similarity import VariableSimilarity
from teleoplab.studies.targeting.mapping_order import MAPPINGS, ORDERS
from teleoplab.studies.targeting.protocol import plan_study, run_subject
from teleoplab.studies.targeting.trial import TargetingConfig

TINY = TargetingConfig(n_sets=1, targets_per_set=3, rest_s=2.0)


def test_plans_balance_the_orders_and_skip_the_first_three_preferences(tmp_path) -> None:  # type: ignore[no-untyped-def]
    plans = plan_study(tmp_path, subjects=12, seed=3)
    assert Counter(p.order for p in plans) == dict.fromkeys(ORDERS, 2)
    assert [p.ask_preference for p in plans] == [False] * 3 + [True] * 9


def test_one_subject_leaves_every_file_the_analysis_needs(tmp_path) -> None:  # type: ignore[no-untyped-def]
    plan = plan_study(tmp_path, subjects=4, seed=1, config=TINY, calibration_loops=3,
                      washout_loops=1)[3]  # fmt: skip
    result = run_subject(plan)
    session = read_session(result.session)
    assert session.metadata["mapping_order"] == list(plan.order)
    shown = session.events_of("target_shown")
    assert [e.data["mapping"] for e in shown] == [m for m in plan.order for _ in range(3)]
    assert len(result.calibration) == 8  # four motions, each mimicked twice (3.3.1)
    assert set(result.mappings) == set(MAPPINGS)
    saved = {load_mapping(p).name for p in result.mappings.values()}
    assert saved == {"cartesian", "variable-similarity"}
    assert [row["mapping"] for row in result.tlx] == list(plan.order)
    assert [row["set"] for row in result.tlx] == [1, 2, 3]
    washed = [(m, read_recording(p).metadata) for m, p in result.washout]
    assert [m for m, _ in washed] == [m for m in plan.order for _ in range(2)]
    assert all(meta.extra["tested_before"] == m for m, meta in washed)
    assert all(meta.protocol == "washout-ch3" for _, meta in washed)
    assert result.preference in MAPPINGS
    assert session.events_of("survey_preference")[0].data["preferred"] == result.preference


def test_a_given_mapping_that_folds_is_refused_unless_allowed(tmp_path) -> None:  # type: ignore[no-untyped-def]
    folding = VariableSimilarity.from_params(VariableSimilarityParams(
        a_s_per_m=-5.0, b_s_per_m=0.0, c_s=1.5, a_theta_rad_per_m=0.0, b_theta_rad_per_m=0.0,
        c_theta_rad=0.0, a_gx=0.0, b_gx=0.0, c_gx_m=0.0, a_gy=0.0, b_gy=0.0, c_gy_m=0.2,
    ))  # fmt: skip
    path = save_mapping(tmp_path / "folding.json", folding)
    plan = plan_study(tmp_path, subjects=1, config=TINY, calibration_loops=3, washout_loops=1,
                      population_file=path)[0]  # fmt: skip
    with pytest.raises(FitError, match="folds"):
        run_subject(plan)


def test_the_individual_fit_cuts_no_segment_across_two_calibration_recordings(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The calibration recordings are stacked for the fit; each keeps its own label, so no
    variable-similarity segment spans the join of two of them (2.4)."""
    from types import SimpleNamespace

    import numpy as np

    from teleoplab.operator.capture import CaptureSettings
    from teleoplab.studies.targeting.protocol import _fit_mappings
    from tests.operator.test_mimic_fit import _ideal_person, _preprocessed

    pre = _preprocessed(_ideal_person(), CaptureSettings().quiet())
    labels: list[np.ndarray] = []
    fit = VariableSimilarity.fit

    def spy(self, human, robot, **kwargs):  # type: ignore[no-untyped-def]
        labels.append(np.asarray(kwargs["recording_ids"]))
        return fit(self, human, robot, **kwargs)

    monkeypatch.setattr(VariableSimilarity, "fit", spy)
    plan = SimpleNamespace(population_file=None, allow_fold=True, allow_folded_fit=True)
    _fit_mappings(plan, [pre, pre], 0.62)  # type: ignore[arg-type]
    (ids,) = labels
    n = len(pre)
    assert len(ids) == 2 * n
    assert set(ids[:n].tolist()).isdisjoint(ids[n:].tolist())
