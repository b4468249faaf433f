"""Switching one mechanism of a simulated person off (issue 16, ablations)."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplab.errors import ConfigError
from teleoplab.operator import draw_population
from teleoplab.operator.distortion import direction_bias_rad, felt_hand_m
from teleoplab.operator.grasp_traits import draw_grasp_traits
from teleoplab.operator.mechanisms import MECHANISMS, ablate, check_ablation, mechanisms_of
from teleoplab.operator.reach_traits import with_reach_traits
from teleoplab.studies import STUDIES


def _person():
    rng = np.random.default_rng(1)
    person = with_reach_traits(draw_population(1, seed=3)[0], rng)
    return person.with_traits("grasp", draw_grasp_traits(rng))


@pytest.mark.parametrize("name", sorted(MECHANISMS))
def test_each_mechanism_changes_the_person_and_only_when_asked(name: str) -> None:
    person = _person()
    assert ablate(person, []) == person
    off = ablate(person, [name])
    assert off != person and off.person_id == person.person_id
    assert ablate(off, [name]).body == person.body  # idempotent in what it leaves alone


def test_the_position_sense_bias_and_the_directional_error_switch_off_separately() -> None:
    person = _person()
    hand = np.array([[0.25, 0.4], [-0.2, 0.5]])
    x = hand[:, 0]
    no_sense = ablate(person, ["position-sense-bias"]).mimic
    no_turn = ablate(person, ["direction-bias"]).mimic
    np.testing.assert_array_equal(felt_hand_m(no_sense, hand, [0.0, 0.0]), hand)
    np.testing.assert_array_equal(
        direction_bias_rad(no_sense, x), direction_bias_rad(person.mimic, x)
    )
    assert np.all(direction_bias_rad(no_turn, x) == 0.0)
    np.testing.assert_array_equal(
        felt_hand_m(no_turn, hand, [0.0, 0.0]), felt_hand_m(person.mimic, hand, [0.0, 0.0])
    )


def test_every_study_names_its_mechanisms_and_refuses_others() -> None:
    for name, study in STUDIES.items():
        assert mechanisms_of(name), name
        config = study.Config(ablate=[mechanisms_of(name)[0]])
        assert config.ablate == (mechanisms_of(name)[0],)
    with pytest.raises(ConfigError, match="pick-and-place has no mechanism 'drift'"):
        check_ablation("pick-and-place", ["drift"])
    with pytest.raises(ConfigError, match="no mechanism 'x'"):
        ablate(_person(), ["x"])


def test_the_command_line_lists_and_takes_mechanisms(tmp_path) -> None:
    from typer.testing import CliRunner

    from teleoplab.cli import app

    listed = CliRunner().invoke(app, ["study", "targeting", "--list-mechanisms"])
    assert listed.exit_code == 0
    assert [line.split()[0] for line in listed.output.splitlines()] == list(
        mechanisms_of("targeting")
    )
    bad = CliRunner().invoke(
        app, ["study", "mimicry", "--out", str(tmp_path), "--ablate", "tremor"]
    )
    assert bad.exit_code == 2 and "mimicry has no mechanism 'tremor'" in bad.output
