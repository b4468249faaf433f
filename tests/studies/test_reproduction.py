"""The reproduction table (issue 16): the dissertation's values, read and compared."""

from __future__ import annotations

import re

import pandas as pd
import pytest

from teleoplab.studies import STUDIES
from teleoplab.studies.reproduction import COLUMNS, agreement, load_values, reproduction_table
from teleoplab.studies.reproduction.table import agrees, resolve

PRINTED = {
    "p": r"^(<|>)?\d*\.?\d+$",
    "sign": r"^(<0|>0|-?\d*\.?\d+)$",
    "change10": r"^-?\d*\.?\d+$",
    "bool": r"^[01]$",
    "range": r"^-?\d*\.?\d+±\d*\.?\d+$",
    "value": r"^(-?\d*\.?\d+)?$",
}


def test_every_reported_value_names_a_study_a_section_and_a_comparison_it_can_make() -> None:
    values = load_values()
    assert {v.study for v in values} == set(STUDIES)
    for v in values:
        assert v.section and v.quantity, v
        assert re.match(PRINTED[v.rule], v.dissertation), v
    names = [(v.study, v.quantity) for v in values]
    assert len(names) == len(set(names)), "a quantity is listed twice"


def test_values_are_the_dissertations() -> None:
    """A few, read back against the text (2.5, Fig. 3.7, Table 5.2)."""
    by = {(v.study, v.quantity): v.dissertation for v in load_values()}
    assert by["mimicry", "test 3: ANOVA p (mapping)"] == "0.0096"
    assert by["targeting", "initial_direction_error_deg: ANOVA F (mapping)"] == "7.86"
    assert by["pick-and-place", "cup crush: count, contact on"] == "4"
    assert by["pick-and-place", "cup crush: count, contact off"] == "10"
    assert float(by["pick-and-place", "cup crush: (contact on - off) / max"]) == -0.6


DOC = {
    "metrics": {
        "ide": {
            "effects": {"mapping": {"p": 0.001, "significant": True}},
            "tukey_kramer": [{"a": "cartesian", "b": "population", "significant": True}],
        },
        "fde": {"effects": {"mapping": {"p": 0.4, "significant": False}}, "tukey_kramer": []},
    },
    "means": {"cartesian": 20.0, "population": 15.0},
    "events": [{"event": "crush", "on": 4, "off": 10}],
}


FDE_SIG = "metrics/fde/effects/mapping/significant"


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("means/population - means/cartesian", -5.0),
        ("events/event=crush/on ~ events/event=crush/off", -0.6),
        ("metrics/ide/tukey_kramer/a=population&b=cartesian/significant", 1.0),  # either way
        (f"metrics/fde/tukey_kramer/a=cartesian&b=population/significant or {FDE_SIG}", 0.0),
        ("metrics/nope/effects/mapping/p", None),
        ("", None),
    ],
)
def test_a_simulated_value_is_found_by_its_path(path: str, expected: float | None) -> None:
    assert resolve(DOC, path) == (pytest.approx(expected) if expected is not None else None)


@pytest.mark.parametrize(
    ("rule", "printed", "simulated", "verdict"),
    [
        ("p", "<0.0001", 0.03, True),
        ("p", "0.076", 0.03, False),
        ("p", ">0.05", 0.2, True),
        ("sign", "<0", 2.0, False),
        ("sign", ">0", 2.0, True),
        ("change10", "-0.6", 0.05, False),  # a 5 % change counts as none
        ("change10", "0.07", -0.09, True),
        ("bool", "1", 0.0, False),
        ("range", "90.4±8.4", 80.0, False),
        ("range", "90.4±8.4", 85.0, True),
        ("value", "26.96", 3.0, None),
        ("p", "0.01", None, None),
    ],
)
def test_directions_are_compared_by_the_rows_rule(rule, printed, simulated, verdict) -> None:
    assert agrees(rule, printed, simulated) is verdict


def test_a_study_table_has_one_row_per_reported_number_and_counts_agreements() -> None:
    table = reproduction_table("targeting", {})
    assert tuple(table.columns) == COLUMNS
    assert len(table) == len(load_values("targeting"))
    assert agreement(table) == (0, 0)  # nothing simulated, nothing judged
    assert table["note"].str.contains("not in this run's results").any()
    assert pd.isna(table["simulated"]).all()


def test_an_ablation_table_lines_up_the_headline_effects_of_runs(tmp_path) -> None:
    from teleoplab.studies.reproduction import write_reproduction
    from teleoplab.studies.reproduction.ablation import ablation_table, write_ablation

    def run(name: str, ide_p: float, ablated: list[str]):  # type: ignore[no-untyped-def]
        out = tmp_path / name
        out.mkdir()
        doc = {"metrics": {"initial_direction_error_deg": {"effects": {"mapping": {"p": ide_p}}}}}
        write_reproduction("targeting", doc, out)
        write_ablation(out, ablated)
        return out

    table = ablation_table([run("a", 0.2, []), run("b", 0.001, ["adaptation"])])
    row = table.loc["initial_direction_error_deg: ANOVA p (mapping)"]
    assert row["dissertation"] == "0.0027"
    assert row["as is"] == "0.2 *" and row["without adaptation"] == "0.001"
    assert list(table.columns) == ["section", "dissertation", "as is", "without adaptation"]


def test_unscored_trials_are_counted_by_reason_without_their_numbers() -> None:
    from teleoplab.studies.targeting.results_json import unscored_reason

    a = "the hand never stops: its speed is still 0.0380 m/s at the end of the trial"
    b = "the hand never stops: its speed is still 0.1671 m/s at the end of the trial"
    assert unscored_reason(a) == unscored_reason(b) == "the hand never stops"
    assert (
        unscored_reason(
            "the robot's hand never leaves the 1 cm circle around its start (it gets 3.6 mm away)"
        )
        == "the robot's hand never leaves the 1 cm circle around its start"
    )


def test_pick_and_place_results_json_holds_what_its_reproduction_reads() -> None:
    from teleoplab.studies.pick_and_place.statistics import PickAndPlaceResults
    from teleoplab.studies.pick_and_place.survey import SHORT_NAMES

    trials = pd.DataFrame(
        {"subject": ["S01", "S02"], "group": ["cup", "block"], "controller": "switching",
         "physics_unstable": False,
         "closing_speed_m_s": [0.029, 0.032]}
    )  # fmt: skip
    surveys = pd.DataFrame([{"group": g, "grip": on, "contact": False, "vibration": False,
                             **dict.fromkeys(SHORT_NAMES, 50.0 + 10 * on)}
                            for g in ("cup", "block") for on in (False, True)])  # fmt: skip
    anova = pd.DataFrame(
        [{"metric": "trial_time_s", "group": "block", "factor": "vibration",
          "change_on_minus_off": -0.4, "F": 7.8, "p": 0.01, "subjects": 15}]
    )  # fmt: skip
    empty = pd.DataFrame()
    doc = PickAndPlaceResults(trials, anova, empty, surveys, empty, empty, empty).to_json()
    table = reproduction_table("pick-and-place", doc).set_index("quantity")
    assert table.loc["block trial_time_s: rANOVA p (vibration)", "direction_agrees"]
    assert table.loc["block trial_time_s: on - off (vibration)", "direction_agrees"]
    assert table.loc["block - cup closing speed [m/s]", "simulated"] == pytest.approx(0.003)
    assert table.loc["questionnaire: highest condition mean [0-100]", "simulated"] == 60.0


def test_each_row_says_which_robot_carried_the_gripper() -> None:
    from teleoplab.studies.pick_and_place.statistics import PickAndPlaceResults

    empty = pd.DataFrame()
    trials = pd.DataFrame({"subject": ["S01"], "group": ["block"], "robot": ["pr2-arm"],
                           "controller": "switching", "physics_unstable": False,
                           "closing_speed_m_s": [0.03]})  # fmt: skip
    doc = PickAndPlaceResults(trials, empty, empty, empty, empty, empty, empty).to_json()
    assert doc["robot"] == "pr2-arm"
    assert set(reproduction_table("pick-and-place", doc)["robot"]) == {"pr2-arm"}
    assert set(reproduction_table("targeting", {})["robot"]) == {""}  # no robot in its results
