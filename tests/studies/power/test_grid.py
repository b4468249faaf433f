"""A power grid end to end on the tiny synthetic study: power of a real and a null effect,
a run interrupted after k studies and resumed equals an uninterrupted one, and the report's
files say which effect the simulated people do not produce."""

import json

import pandas as pd
import pytest

from teleoplab.studies.power.grid import PowerTasksFailedError, run_power
from teleoplab.studies.power.plan import PowerPlan
from teleoplab.studies.power.report import write_power_report
from teleoplab.studies.power.store import PowerStore
from teleoplab.studies.power.summary import power_table
from tests.studies.power.synthetic import STUDY

NUMBERS = ["family", "effect", "p", "p_corrected", "effect_size", "subjects", "seed"]


def plan(studies=3, **design):
    return PowerPlan(STUDY, STUDY.Config(**design), (4, 8), studies)


def test_a_real_effect_gains_power_with_subjects_and_a_null_one_stays_at_chance(tmp_path):
    p = plan(studies=12, shift_sd=1.5)
    table = power_table(run_power(p, tmp_path, workers=0, progress=False), p.alpha)
    shift = table[table["effect"] == "y: shift"].set_index("subjects")
    null = table[table["effect"] == "y: null"].set_index("subjects")
    assert shift.loc[8, "power"] >= max(shift.loc[4, "power"], 0.8)
    assert shift.loc[8, "ci_low"] > p.alpha
    assert null.loc[8, "ci_low"] <= p.alpha <= null.loc[8, "ci_high"]
    assert (table["studies"] == 12).all()
    assert ((table["ci_low"] <= table["power"]) & (table["power"] <= table["ci_high"])).all()


class InterruptedRunError(Exception):
    pass


def test_an_interrupted_run_resumes_and_equals_an_uninterrupted_one(tmp_path):
    p = plan()
    seen = []

    def stop_after_two(task, result):
        seen.append(task.name)
        if len(seen) == 2:
            raise InterruptedRunError

    with pytest.raises(InterruptedRunError):
        run_power(p, tmp_path / "a", workers=0, progress=False, on_stored=stop_after_two)
    resumed_names = []
    resumed = run_power(p, tmp_path / "a", workers=0, progress=False,
                        on_stored=lambda t, r: resumed_names.append(t.name))  # fmt: skip
    assert set(resumed_names).isdisjoint(seen) and len(resumed_names) == len(p.tasks()) - 2
    whole = run_power(p, tmp_path / "b", workers=0, progress=False)
    pd.testing.assert_frame_equal(resumed[NUMBERS], whole[NUMBERS])
    a, b = PowerStore(tmp_path / "a" / "runs", p), PowerStore(tmp_path / "b" / "runs", p)
    for task in p.tasks():
        pd.testing.assert_frame_equal(a.load(task).subjects, b.load(task).subjects)


def test_a_failing_study_is_named_and_the_others_are_stored(tmp_path, monkeypatch):
    p = plan(studies=2)
    failing = p.tasks()[1]
    original = STUDY.analyze

    def analyze(logs, config):
        if config.seed == failing.seed:
            raise ValueError("broken study")
        return original(logs, config)

    monkeypatch.setattr(STUDY, "analyze", analyze)
    with pytest.raises(PowerTasksFailedError, match=f"{failing.name}: ValueError: broken"):
        run_power(p, tmp_path, workers=0, progress=False)
    store = PowerStore(tmp_path / "runs", p)
    assert [store.has(t) for t in p.tasks()] == [t.name != failing.name for t in p.tasks()]


def test_a_study_run_by_other_code_is_named_and_not_stored(tmp_path, monkeypatch):
    """A worker of a remote cluster with another teleoplab install: its studies would be
    filed under this code's key, so they are refused."""
    import teleoplab.studies.power.task as task_module

    monkeypatch.setattr(task_module, "source_fingerprint", lambda: "0123456789ab")
    p = plan(studies=1)
    with pytest.raises(PowerTasksFailedError, match=r"runs other teleoplab code \(source 0123"):
        run_power(p, tmp_path, workers=0, progress=False)
    store = PowerStore(tmp_path / "runs", p)
    assert not any(store.has(t) for t in p.tasks())


def test_the_report_marks_the_effect_found_only_by_chance(tmp_path):
    p = plan(studies=6, shift_sd=4.0)
    files = write_power_report(p, run_power(p, tmp_path, workers=0, progress=False), tmp_path)
    assert [f.name for f in files] == ["index.html", "power.csv", "power_curves.png",
                                       "power.json"]  # fmt: skip
    doc = json.loads((tmp_path / "power.json").read_text())
    assert doc["chance_level_effects"] == ["y: null"]
    page = (tmp_path / "index.html").read_text()
    assert "no more often than chance could explain" in page and "y: null" in page
    csv = pd.read_csv(tmp_path / "power.csv")
    assert set(csv["effect"]) == {"y: shift", "y: null"} and set(csv["subjects"]) == {4, 8}


def test_a_damaged_stored_study_is_a_clear_error(tmp_path):
    from teleoplab.errors import FileFormatError

    p = plan(studies=1)
    run_power(p, tmp_path, workers=0, progress=False)
    task = p.tasks()[0]
    stored = tmp_path / "runs" / p.key / f"{task.name}.effects.parquet"
    stored.write_bytes(stored.read_bytes()[:40])
    with pytest.raises(FileFormatError, match="not a readable stored study"):
        run_power(p, tmp_path, workers=0, progress=False)


def test_a_study_its_own_analysis_refuses_is_stored_counted_and_not_retried(tmp_path, monkeypatch):
    from teleoplab.errors import InputError
    from teleoplab.studies.power.grid import refused_studies

    p = plan(studies=2)
    refused = p.tasks()[0]
    original = STUDY.analyze

    def analyze(logs, config):
        if config.seed == refused.seed:
            raise InputError("a fit the reader refuses")
        return original(logs, config)

    monkeypatch.setattr(STUDY, "analyze", analyze)
    effects = run_power(p, tmp_path, workers=0, progress=False)
    failures = refused_studies(p, tmp_path)
    assert list(failures["seed"]) == [refused.seed]
    assert failures["failed"].iloc[0] == "InputError: a fit the reader refuses"
    table = power_table(effects, p.alpha, failures).set_index(["effect", "subjects"])
    assert table.loc[("y: shift", 4), ["studies", "refused_studies"]].tolist() == [1, 1]
    assert table.loc[("y: shift", 8), ["studies", "refused_studies"]].tolist() == [2, 0]
    again = []
    run_power(p, tmp_path, workers=0, progress=False, on_stored=lambda t, r: again.append(t))
    assert again == []  # the refusal is the seed's: stored, not retried
    page = write_power_report(p, effects, tmp_path, failures)[0].read_text()
    assert "1 of 4 simulated studies were refused" in page
