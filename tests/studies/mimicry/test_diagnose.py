"""The mimicry diagnostic (6.2): scores as percentiles of a reference, an unusual person
found unusual, and one page per person that says it is not a medical device."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.studies.mimicry.compare import simulate_default_study
from teleoplab.studies.mimicry.diagnose import DIAGNOSTIC_MODELS, analyze_people, diagnose
from teleoplab.studies.mimicry.diagnostic_scores import SCORES
from teleoplab.studies.mimicry.metrics import SubjectAnalysis

SHORT = {"subjects": 4, "loops": 3, "motions": ("ch2/1", "ch2/5")}


pytestmark = pytest.mark.slow  # simulates a small reference population (~1 min)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("diagnose")
    folder = simulate_default_study(out, seed=5, workers=0, **SHORT)
    return folder, analyze_people([folder], workers=0)


def _rotated(s: SubjectAnalysis, deg: float) -> SubjectAnalysis:
    """The same person with their hand turned ``deg`` counter-clockwise about the shoulder."""
    from teleoplab.calibration.validation import fit_mapping, run_validation

    c, sn = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    R = np.array([[c, -sn], [sn, c]])
    recs = [replace(r, human_xy_m=r.human_xy_m @ R.T) for r in s.recordings]
    rows = run_validation(recs, tests=(1, 2, 3), models=DIAGNOSTIC_MODELS)
    vs = fit_mapping("variable-similarity", recs, validation_arm_length_m=s.arm_length_m)
    return SubjectAnalysis("odd", recs, rows, vs, s.arm_length_m)


def test_a_person_whose_errors_turn_far_more_is_outside_the_reference(reference) -> None:
    _, ref = reference
    typical = diagnose(ref[:1], ref, "ref")[0]
    assert all(0 <= p <= 100 for p in typical.percentiles.values())
    assert len(typical.reference) == len(ref) - 1  # left out of their own reference
    odd = diagnose([_rotated(ref[0], 60.0)], ref, "ref")[0]
    # the hand turned +60 deg: the mapping back to the robot turns 60 deg less
    turn = odd.person.values["rotation_deg"] - typical.person.values["rotation_deg"]
    assert turn == pytest.approx(-60.0, abs=1.0)
    others = [r.values["rotation_deg"] for r in odd.reference]
    assert odd.percentiles["rotation_deg"] == 0.0, (odd.person.values, others)
    assert odd.percentiles["systematic_error_mm"] == 100.0
    # on the map, unusual on average over the cells both share with the reference: with a
    # reference of three people one cell's z can be large for anyone (the typical person's
    # largest is 5.2 with seed 5), so the largest is no measure of a person
    assert np.nanmean(np.abs(odd.cell_z)) > np.nanmean(np.abs(typical.cell_z))


def test_cli_writes_one_page_per_person_with_the_disclaimer(reference, tmp_path) -> None:
    folder, _ = reference
    person = sorted(p for p in folder.iterdir() if p.is_dir())[0]
    out = tmp_path / "pages"
    args = [str(person), "--reference", str(folder), "--out", str(out), "--workers", "0"]
    result = CliRunner().invoke(app, ["diagnose", *args])
    assert result.exit_code == 0, result.output
    assert "not a medical device" in result.output
    page = (out / f"{person.name}.html").read_text()
    assert "not a medical device" in page
    assert f"{person.name}_scores.png" in page and (out / f"{person.name}_map.png").exists()
    doc = json.loads((out / f"{person.name}.json").read_text())
    assert set(doc["scores"]) == set(SCORES) and doc["n_reference"] == SHORT["subjects"] - 1
