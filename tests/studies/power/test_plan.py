"""The grid's plan: subject counts parsed and checked, one independent seed per study, the
design key that files stored studies."""

import dataclasses

import pytest

from teleoplab.errors import ConfigError
from teleoplab.studies.power.plan import PowerPlan, config_key, parse_subjects
from tests.studies.power.synthetic import STUDY


def plan(**changes):
    fields = {"study": STUDY, "base": STUDY.Config(), "subject_counts": (4, 6), "studies": 3}
    return PowerPlan(**{**fields, **changes})


def test_subject_counts_are_parsed_sorted_and_checked():
    assert parse_subjects("12, 6,8") == (6, 8, 12)
    for bad, why in (("6,x", "whole numbers"), ("", "at least one"), ("6,6", "twice")):
        with pytest.raises(ConfigError, match=why):
            parse_subjects(bad)


def test_bad_grid_options_are_clear_errors():
    with pytest.raises(ConfigError, match="--studies must be at least 1"):
        plan(studies=0)
    with pytest.raises(ConfigError, match="--alpha must lie between 0 and 1"):
        plan(alpha=1.5)
    with pytest.raises(ConfigError, match="subjects must be at least 2"):  # the study's bound
        plan(subject_counts=(1, 4))


def test_every_study_has_its_own_seed_and_the_same_plan_the_same_seeds():
    tasks = plan().tasks()
    assert [(t.subjects, t.index) for t in tasks] == [(n, k) for n in (4, 6) for k in range(3)]
    assert len({t.seed for t in tasks}) == len(tasks)
    assert [t.seed for t in plan().tasks()] == [t.seed for t in tasks]
    assert all(t.config.workers == 0 and t.config.subjects == t.subjects for t in tasks)
    assert {t.seed for t in plan(base=STUDY.Config(seed=1)).tasks()}.isdisjoint(
        {t.seed for t in tasks}
    )


def test_the_key_names_the_design_not_the_seed_or_the_machine():
    base = STUDY.Config()
    same = dataclasses.replace(base, seed=9, subjects=12, workers=3, scheduler="tcp://x:1")
    assert config_key(STUDY, same) == config_key(STUDY, base)
    assert config_key(STUDY, dataclasses.replace(base, shift_sd=0.5)) != config_key(STUDY, base)


def test_the_key_changes_with_the_code(monkeypatch):
    import teleoplab.studies.power.plan as plan_module

    before = config_key(STUDY, STUDY.Config())
    monkeypatch.setattr(plan_module, "source_fingerprint", lambda: "0123456789ab")
    assert config_key(STUDY, STUDY.Config()) != before
