"""The targeting study runner end to end: simulate, score, analyse and report (3.3-3.4)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from teleoplab.studies.targeting.study import run_targeting_study
from teleoplab.studies.targeting.trial import TargetingConfig


@pytest.mark.slow
def test_a_short_study_writes_logs_results_tables_and_figures(tmp_path: Path) -> None:
    outcome = run_targeting_study(
        tmp_path,
        subjects=2,
        seed=3,
        config=TargetingConfig(n_sets=1, targets_per_set=4),
        calibration_loops=3,
        washout_loops=2,
        workers=0,
        progress=False,
    )
    assert len(outcome.subjects) == 2
    assert outcome.timing["simulated_s"] > 0 and outcome.timing["realtime_factor"] > 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results  # a JSON object with the study's statistics
    assert list(tmp_path.rglob("*.mcap")), "each subject's session log is kept"
    assert list(tmp_path.rglob("*.csv")), "per-trial and per-subject tables"
    figures = list(tmp_path.rglob("*.png"))
    assert figures and all(f.stat().st_size > 0 for f in figures)
    assert all(fig.sentence for fig in outcome.report.figures)
