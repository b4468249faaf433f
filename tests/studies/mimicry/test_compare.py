"""``teleoplab mapping compare``: every model under the four tests of 2.5, from the study's
folders and from recordings to import."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from teleoplab.calibration.validation import ALL_MODEL_NAMES
from teleoplab.cli import app
from teleoplab.studies.mimicry.compare import compare_recordings, simulate_default_study

SHORT = {"subjects": 2, "loops": 3, "motions": ("ch2/1", "ch2/5")}


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    return simulate_default_study(out, seed=3, workers=0, **SHORT)


def test_every_model_is_compared_on_all_four_tests(recordings) -> None:
    comparison = compare_recordings(recordings, workers=0)
    rows = comparison.results.rows
    assert set(rows.model) == set(ALL_MODEL_NAMES)
    assert set(rows.test) == {1, 2, 3, 4}
    assert set(comparison.results.anovas) == {1, 2, 3, 4}
    assert comparison.n_params["cartesian"] == 2
    assert comparison.n_params["variable-similarity"] == 12
    assert comparison.n_params["distance-underestimation"] == 5
    assert comparison.n_params["warp"] > 50  # nonparametric: two per centre
    assert 7 < comparison.effective_params["warp"] < comparison.n_params["warp"]
    table = comparison.table()
    assert list(table.index) == list(ALL_MODEL_NAMES)
    # the flexible models fit their own data better than the two-parameter one
    t1 = comparison.results.mean_errors_m().loc[1]
    assert t1["warp"] < t1["cartesian"] and t1["variable-similarity"] < t1["cartesian"]


@pytest.mark.slow  # the CLI fits every model again (the fit itself: the test above)
def test_cli_compares_study_folders_and_imported_recordings(recordings, tmp_path) -> None:
    out = tmp_path / "a"
    args = ["--out", str(out), "--workers", "0", "--models", "cartesian,affine,warp"]
    result = CliRunner().invoke(app, ["mapping", "compare", str(recordings), *args])
    assert result.exit_code == 0, result.output
    assert "| warp |" in result.output
    for name in ("comparison.md", "comparison.csv", "comparison.json", "fig_comparison.png"):
        assert (out / name).exists()
    # loose session logs of both subjects: imported (subject from each file's metadata)
    logs = [str(p) for p in sorted(recordings.glob("*/*.mcap")) if "practice" not in p.name]
    out_b = tmp_path / "b"
    result = CliRunner().invoke(app, ["mapping", "compare", *logs, "--out", str(out_b),
                                      "--workers", "0", "--models", "similarity,affine",
                                      "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["models"] == ["similarity", "affine"] and doc["n_subjects"] == 2
    assert (out_b / "imported").is_dir()


def test_cli_refuses_an_unknown_model_in_one_line(recordings, tmp_path) -> None:
    result = CliRunner().invoke(app, ["mapping", "compare", str(recordings), "--out",
                                      str(tmp_path), "--models", "spline"])  # fmt: skip
    assert result.exit_code == 2
    assert "unknown mapping model 'spline'" in result.output
