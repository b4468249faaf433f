"""The targeting study end to end through its Study interface: simulate, read the logs back,
score, analyze and report (3.3-3.4)."""

from __future__ import annotations

import json

import pytest

from .short_study import ShortStudy


@pytest.mark.slow
def test_a_short_study_writes_logs_results_tables_and_figures(short_study: ShortStudy) -> None:
    # run, analyzed and reported once in conftest.short_study (test_logs.py reads it too)
    out, logs, results, files = (short_study.out, short_study.logs, short_study.results,
                                 short_study.files)  # fmt: skip
    assert logs == out / "subjects" and len(list(logs.glob("S*/targeting.mcap"))) == 2
    timing = json.loads((out / "study.json").read_text())["timing"]
    assert timing["simulated_s"] > 0 and timing["realtime_factor"] > 0
    assert [s.subject for s in results.subjects] == ["S01", "S02"]
    assert all(f.is_file() and f.stat().st_size > 0 for f in files)
    assert json.loads((out / "results.json").read_text()) == json.loads(
        json.dumps(results.to_json())
    )
    figures = [f for f in files if f.suffix == ".png"]
    sentences = results.figure_sentences()
    assert figures and {f.stem for f in figures} <= set(sentences)
    assert all(sentences[f.stem] for f in figures)
    assert {f.name for f in files} >= {"trials.csv", "subject_means.csv", "index.html"}
