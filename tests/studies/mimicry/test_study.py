"""The chapter 2 protocol and a short study end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.studies.mimicry.protocol import (
    NUMBERED,
    PRACTICE,
    motion_order,
    plan_study,
    run_study,
)

SHORT = {"loops": 3, "motions": ("ch2/1", "ch2/5")}


def test_order_is_practice_then_each_motion_twice_in_a_row_in_random_order():
    order = motion_order(np.random.default_rng(0))
    assert order[0] == PRACTICE and len(order) == 1 + 2 * len(NUMBERED)
    pairs = order[1::2]
    assert order[2::2] == pairs and sorted(pairs) == sorted(NUMBERED)
    orders = {tuple(motion_order(np.random.default_rng(s))) for s in range(5)}
    assert len(orders) > 1


def _hands(paths):
    from teleoplab.calibration.recording import read_recording

    return [read_recording(p).hand.xy_m for p in paths]


def test_recordings_do_not_depend_on_where_a_subject_ran(tmp_path):
    inline = run_study(
        plan_study(tmp_path / "a", subjects=2, seed=4, **SHORT), workers=0, progress=False
    )
    pooled = run_study(
        plan_study(tmp_path / "b", subjects=2, seed=4, **SHORT), workers=2, progress=False
    )
    for a, b in zip(inline, pooled, strict=True):
        for ha, hb in zip(_hands(a), _hands(b), strict=True):
            np.testing.assert_array_equal(ha, hb)


def test_a_subject_simulated_on_dask_gives_the_same_recordings(tmp_path):
    distributed = pytest.importorskip("distributed")
    plan = {"subjects": 1, "seed": 9, "loops": 3, "motions": ("ch2/5",)}
    local = run_study(plan_study(tmp_path / "a", **plan), workers=0, progress=False)
    with distributed.LocalCluster(
        host="127.0.0.1", protocol="tcp", n_workers=1, processes=False, dashboard_address=None
    ) as cluster:
        remote = run_study(
            plan_study(tmp_path / "b", **plan), scheduler=cluster.scheduler_address, progress=False
        )
    for ha, hb in zip(_hands(local[0]), _hands(remote[0]), strict=True):
        np.testing.assert_array_equal(ha, hb)


@pytest.mark.slow
def test_short_study_runs_end_to_end_and_writes_its_files(tmp_path):
    from teleoplab.calibration.validation import recording_id
    from teleoplab.studies.mimicry.report import write_report
    from teleoplab.studies.mimicry.statistics import analyze_study

    run_study(plan_study(tmp_path, subjects=3, seed=2, **SHORT), workers=0, progress=False)
    results = analyze_study(tmp_path / "recordings", workers=0, progress=False)
    paths = write_report(results, tmp_path)
    assert all(p.exists() and p.stat().st_size > 0 for p in paths.values())
    summary = json.loads(paths["results"].read_text())
    assert summary["n_subjects"] == 3 and summary["n_recordings"] == 3 * 4
    assert set(summary["tests"]) == {"1", "2", "3", "4"}
    for test in summary["tests"].values():
        effect = test["anova"]["effects"]["model"]
        assert effect["df"] == 3 and effect["df_resid"] == 6  # (4 - 1)(3 - 1)
        assert 0.0 <= effect["p"] <= 1.0 and 0.0 <= test["eta_squared"] <= 1.0
    assert len(results.per_subject) == 4 * 4 * 3
    # Test 1's Cartesian error of each recording, recomputed here from its preprocessed
    # samples: scale by robot/human arm length, align centres, median distance (2.4.1, 2.5)
    rows = results.rows[(results.rows.test == 1) & (results.rows.model == "cartesian")]
    for subject in results.subjects:
        for rec in subject.recordings:
            meta = rec.metadata
            mapped = rec.human_xy_m * (meta.robot_arm_length_m / meta.human_arm_length_m)
            d = (mapped - mapped.mean(0)) - (rec.robot_xy_m - rec.robot_xy_m.mean(0))
            row = rows[(rows.subject == subject.subject) & (rows.recording == recording_id(rec))]
            assert row.error_m.item() == pytest.approx(np.median(np.hypot(*d.T)), rel=1e-9)

    # a corrupt recording leaves its subject out, named, and the others are still analyzed
    broken = sorted((tmp_path / "recordings" / "S02").glob("*.mcap"))[1]
    broken.write_bytes(broken.read_bytes()[:1000])
    with pytest.warns(UserWarning, match="S02"):
        partial = analyze_study(tmp_path / "recordings", workers=0, progress=False)
    assert [s.subject for s in partial.subjects] == ["S01", "S03"]
    assert "S02" in partial.settings["failed_subjects"]


def test_cli_refuses_bad_input_with_a_clear_message(tmp_path):
    from teleoplab.cli import app

    result = CliRunner().invoke(
        app, ["study", "mimicry", "--out", str(tmp_path), "--subjects", "0"]
    )
    assert result.exit_code == 2 and "subjects must be at least 1, got 0" in result.output
    help_text = CliRunner().invoke(app, ["study", "mimicry", "--help"]).output
    assert "--scheduler" in help_text and "2.5" in help_text


@pytest.mark.slow
def test_analysis_results_do_not_depend_on_where_subjects_ran(tmp_path):
    distributed = pytest.importorskip("distributed")
    from teleoplab.studies.mimicry.statistics import analyze_study

    run_study(plan_study(tmp_path, subjects=2, seed=5, **SHORT), workers=0, progress=False)
    inline = analyze_study(tmp_path / "recordings", workers=0, progress=False)
    pooled = analyze_study(tmp_path / "recordings", workers=2, progress=False)
    with distributed.LocalCluster(
        host="127.0.0.1", protocol="tcp", n_workers=1, processes=False, dashboard_address=None
    ) as cluster:
        remote = analyze_study(
            tmp_path / "recordings", scheduler=cluster.scheduler_address, progress=False
        )
    assert inline.settings["vs_method"] == "refined"  # the mapping's default fit
    assert inline.rows.equals(pooled.rows)  # local processes: bit for bit
    for a, b in zip(inline.subjects, pooled.subjects, strict=True):
        assert a.vs_mapping.params_ == b.vs_mapping.params_
    # On Dask (a worker thread) the refined fits of test 3 differed in the last bits (1e-13 m)
    # in this test; everything else is bit for bit.
    keys = ["test", "model", "subject", "recording", "n_train", "n_validate"]
    assert inline.rows[keys].equals(remote.rows[keys])
    np.testing.assert_allclose(remote.rows.error_m, inline.rows.error_m, rtol=0, atol=1e-9)


def test_figs_2_4_to_2_7_show_each_tests_mapped_motion(tmp_path):
    """Each overlay panel's error is the one its validation test scored for that recording."""
    from teleoplab.studies.mimicry.overlay_figures import plot_test_overlay
    from teleoplab.studies.mimicry.statistics import analyze_study

    run_study(plan_study(tmp_path, subjects=2, seed=2, loops=3, motions=("ch2/3",)),
              workers=0, progress=False)  # fmt: skip
    results = analyze_study(tmp_path / "recordings", workers=0, progress=False)
    errors: dict[str, float] = {}
    path = plot_test_overlay(results, 1, tmp_path / "fig_2_4.png", errors_m=errors)
    assert path.stat().st_size > 0
    first = results.subjects[-1].recordings[0]
    rows = results.rows[(results.rows.test == 1) & (results.rows.subject == first.metadata.subject)]
    from teleoplab.calibration.validation import recording_id

    rows = rows[rows.recording == recording_id(first)].set_index("model").error_m
    assert errors == pytest.approx(rows.to_dict(), rel=1e-9)
