"""``teleoplab mapping fit|apply|analyze`` end to end, and every refusal as one line + exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.io.csv_xy import read_xy_csv, write_xy_csv
from teleoplab.mapping import load_mapping, population_mapping, save_mapping
from teleoplab.mapping.synthetic import synthetic_recordings


def _run(*args: str):
    return CliRunner().invoke(app, ["mapping", *args])


@pytest.fixture(scope="module")
def csvs(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("csv")
    rec = synthetic_recordings(population_mapping(), n_recordings=1, duration_s=40, seed=2)
    human = write_xy_csv(folder / "human.csv", rec.t_s, rec.human_xy_m)
    robot = write_xy_csv(folder / "robot.csv", rec.t_s, rec.robot_xy_m)
    return human, robot


def _fit(csvs, out: Path, *extra: str):
    human, robot = csvs
    return _run("fit", "--human", str(human), "--robot", str(robot), "--out", str(out), *extra)


@pytest.mark.parametrize(
    "model", ["cartesian", "similarity", "affine", "variable-similarity", "warp"]
)
def test_fit_then_apply_reproduces_the_library(csvs, tmp_path, model) -> None:
    extra = ["--arm-lengths", "0.65,1.0"] if model == "cartesian" else []
    result = _fit(csvs, tmp_path / "m.json", "--model", model, "--json", *extra)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["model"] == model
    mapped = tmp_path / "robot_pred.csv"
    result = _run(
        "apply", "--mapping", str(tmp_path / "m.json"), "--in", str(csvs[0]), "--out", str(mapped)
    )
    assert result.exit_code == 0, result.output
    human = read_xy_csv(csvs[0])
    got = read_xy_csv(mapped)
    np.testing.assert_array_equal(got.t_s, human.t_s)
    want = load_mapping(tmp_path / "m.json").transform(human.xy_m)
    np.testing.assert_array_equal(got.xy_m, want)


def test_variable_similarity_report_shows_both_methods(csvs, tmp_path) -> None:
    result = _fit(
        csvs,
        tmp_path / "m.json",
        "--model",
        "variable-similarity",
        "--method",
        "segments",
        "--json",
    )
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert set(report["methods"]) == {"segments", "refined"}
    assert load_mapping(tmp_path / "m.json").get_settings()["method"] == "segments"
    assert report["methods"]["refined"]["rms_m"] <= report["methods"]["segments"]["rms_m"]
    assert load_mapping(tmp_path / "m.json").get_settings()["rate_hz"] == pytest.approx(120.0)


def test_analyze_the_population_preset(tmp_path) -> None:
    plot = tmp_path / "pop.png"
    result = _run(
        "analyze", "--preset", "population", "--arm-length", "0.65", "--json", "--plot", str(plot)
    )
    assert result.exit_code == 0, result.output
    values = json.loads(result.stdout.strip().splitlines()[-1])
    for key in (
        "area_scale",
        "inversion_point_m",
        "overall_rotation_deg",
        "bijective",
        "robot_workspace_covered",
        "human_workspace_used",
    ):
        assert key in values
    assert values["inversion_point_m"] == pytest.approx(0.0512, abs=1e-4)  # 3.5
    assert values["bijective"] is True
    assert 0 < values["robot_workspace_covered"] <= 1
    assert plot.read_bytes()[:4] == b"\x89PNG"
    text = _run("analyze", "--preset", "population", "--arm-length", "0.65")
    assert "area_scale" in text.stdout and "human_workspace_used" in text.stdout


def _bad_csv(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("unknown-model", "unknown mapping model 'spline'"),
        ("no-arm-lengths", "needs --arm-lengths"),
        ("bad-arm-lengths", "--arm-lengths must be H,R"),
        ("method-on-affine", "--method applies only"),
        ("bad-method", "unknown method 'magic'"),
        ("header", "expected the header 't,x,y'"),
        ("nan", "non-finite value"),
        ("text", "not numbers"),
        ("mm", "look like millimetres"),
        ("lengths", "mismatched lengths"),
        ("times", "time columns differ"),
        ("missing", "no such file"),
        ("still", "no motion"),
    ],
)
def test_fit_refuses_bad_input_with_one_line(csvs, tmp_path, case, message) -> None:
    human, robot = csvs
    model = ["--model", "affine"]
    rows = human.read_text().splitlines()
    if case == "unknown-model":
        model = ["--model", "spline"]
    elif case == "no-arm-lengths":
        model = ["--model", "cartesian"]
    elif case == "bad-arm-lengths":
        model = ["--model", "cartesian", "--arm-lengths", "0.65"]
    elif case == "method-on-affine":
        model = ["--model", "affine", "--method", "refined"]
    elif case == "bad-method":
        model = ["--model", "variable-similarity", "--method", "magic"]
    elif case == "header":
        human = _bad_csv(tmp_path, "h.csv", "time,x,y\n0,0.1,0.2\n")
    elif case == "nan":
        human = _bad_csv(tmp_path, "h.csv", "\n".join([*rows[:5], "0.05,nan,0.3", *rows[6:]]))
    elif case == "text":
        human = _bad_csv(tmp_path, "h.csv", "t,x,y\n0,abc,0.2\n")
    elif case == "mm":
        t, xy = read_xy_csv(human).t_s, read_xy_csv(human).xy_m
        human = write_xy_csv(tmp_path / "h.csv", t, xy * 1000)
    elif case == "lengths":
        human = _bad_csv(tmp_path, "h.csv", "\n".join(rows[:-10]))
    elif case == "times":
        s = read_xy_csv(human)
        human = write_xy_csv(tmp_path / "h.csv", s.t_s + 0.5, s.xy_m)
    elif case == "missing":
        human = tmp_path / "absent.csv"
    elif case == "still":
        s = read_xy_csv(human)
        human = write_xy_csv(tmp_path / "h.csv", s.t_s, np.full_like(s.xy_m, 0.3))
    result = _run(
        "fit",
        "--human",
        str(human),
        "--robot",
        str(robot),
        "--out",
        str(tmp_path / "m.json"),
        *model,
    )
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("error: ")
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "m.json").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--arm-length", "0.65"], "exactly one of --mapping"),
        (["--arm-length", "0.65", "--preset", "best"], "unknown preset 'best'"),
        (["--arm-length", "-1", "--preset", "population"], "arm length"),
        (["--arm-length", "0.6", "--mapping", "corrupt"], "invalid JSON"),
        (["--arm-length", "0.6", "--mapping", "future"], "newer teleoplab"),
    ],
)
def test_analyze_refuses_bad_input(tmp_path, args, message) -> None:
    (tmp_path / "corrupt").write_text("{not json")
    (tmp_path / "future").write_text(json.dumps({"format": "teleoplab.mapping", "version": 99}))
    args = [a if a not in ("corrupt", "future") else str(tmp_path / a) for a in args]
    result = _run("analyze", *args)
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("error: ") and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_apply_refuses_a_corrupt_mapping(csvs, tmp_path) -> None:
    bad = _bad_csv(tmp_path, "m.json", "[1, 2")
    result = _run(
        "apply", "--mapping", str(bad), "--in", str(csvs[0]), "--out", str(tmp_path / "o.csv")
    )
    assert result.exit_code == 2
    assert "invalid JSON" in result.stderr


def test_a_folding_fit_is_refused_unless_allow_fold(tmp_path) -> None:
    from teleoplab.mapping import VariableSimilarity, VariableSimilarityParams

    folding = VariableSimilarity.from_params(
        VariableSimilarityParams(0, 0, 1.0, 12.0, 0, 0, 0, 0, 0, 0, 0, 0)
    )
    rec = synthetic_recordings(folding, n_recordings=1, duration_s=30, noise_m=0.001, seed=9)
    human = write_xy_csv(tmp_path / "h.csv", rec.t_s, rec.human_xy_m)
    robot = write_xy_csv(tmp_path / "r.csv", rec.t_s, rec.robot_xy_m)
    args = ["fit", "--model", "variable-similarity", "--human", str(human), "--robot", str(robot)]
    refused = _run(*args, "--out", str(tmp_path / "m.json"))
    assert refused.exit_code == 2
    assert "folds" in refused.stderr and "--allow-fold" in refused.stderr
    assert not (tmp_path / "m.json").exists()
    accepted = _run(*args, "--out", str(tmp_path / "m.json"), "--allow-fold", "--json")
    assert accepted.exit_code == 0, accepted.output
    assert json.loads(accepted.stdout)["methods"]["refined"]["bijective"] is False


def test_text_report_gives_standard_errors_for_the_refined_fit(csvs, tmp_path) -> None:
    result = _fit(csvs, tmp_path / "m.json", "--model", "variable-similarity")
    assert result.exit_code == 0, result.output
    assert "c_s" in result.stdout and "±" in result.stdout
    assert "method segments" in result.stdout and "method refined (saved)" in result.stdout


@pytest.mark.parametrize(
    ("case", "message"),
    [("mm", "look like millimetres"), ("missing", "no such file"), ("nan", "non-finite")],
)
def test_apply_refuses_bad_input(csvs, tmp_path, case, message) -> None:
    mapping = save_mapping(tmp_path / "m.json", population_mapping())
    s = read_xy_csv(csvs[0])
    if case == "mm":
        src = write_xy_csv(tmp_path / "in.csv", s.t_s, s.xy_m * 1000)
    elif case == "missing":
        src = tmp_path / "absent.csv"
    else:
        src = tmp_path / "in.csv"
        src.write_text("t,x,y\n0,0.1,0.2\n0.01,nan,0.2\n")
    out = tmp_path / "out.csv"
    result = _run("apply", "--mapping", str(mapping), "--in", str(src), "--out", str(out))
    assert result.exit_code == 2
    assert result.stderr.startswith("error: ") and message in result.stderr
    assert not out.exists()
