"""The targeting study end to end through its Study interface: simulate, read the logs back,
score, analyze and report (3.3-3.4)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from teleoplab.studies.targeting.study import STUDY, TargetingStudyConfig


@pytest.mark.slow
def test_a_short_study_writes_logs_results_tables_and_figures(tmp_path: Path) -> None:
    config = TargetingStudyConfig(
        subjects=2,
        seed=3,
        sets=1,
        targets_per_set=4,
        calibration_loops=3,
        washout_loops=2,
        workers=0,
        progress=False,
    )
    logs = STUDY.run(config, tmp_path)
    assert logs == tmp_path / "subjects" and len(list(logs.glob("S*/targeting.mcap"))) == 2
    timing = json.loads((tmp_path / "study.json").read_text())["timing"]
    assert timing["simulated_s"] > 0 and timing["realtime_factor"] > 0
    results = STUDY.analyze(logs, config)
    assert [s.subject for s in results.subjects] == ["S01", "S02"]
    files = STUDY.report(results, tmp_path)
    assert all(f.is_file() and f.stat().st_size > 0 for f in files)
    assert json.loads((tmp_path / "results.json").read_text()) == json.loads(
        json.dumps(results.to_json())
    )
    figures = [f for f in files if f.suffix == ".png"]
    sentences = results.figure_sentences()
    assert figures and {f.stem for f in figures} <= set(sentences)
    assert all(sentences[f.stem] for f in figures)
    assert {f.name for f in files} >= {"trials.csv", "subject_means.csv", "index.html"}
