"""``teleoplab metrics reach``: the JSON contract and the refusals (exit code 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from teleoplab.cli import app

from . import reaches

KEYS = [
    "final_direction_error_deg",
    "final_extent_error_m",
    "final_distance_error_m",
    "initial_direction_error_deg",
    "min_jerk_error_m",
    "human_inefficiency",
    "robot_inefficiency",
    "human_linearity_index",
    "robot_linearity_index",
    "human_mean_speed_m_s",
    "human_peak_speed_m_s",
    "robot_mean_speed_m_s",
    "robot_peak_speed_m_s",
    "direction_correction_deg",
    "threshold_m_s",
]


def _write(path: Path, t: np.ndarray, human: np.ndarray, robot: np.ndarray) -> Path:
    rows = np.column_stack([t, human, robot])
    np.savetxt(
        path,
        rows,
        delimiter=",",
        header="t,human_x,human_y,robot_x,robot_y",
        comments="",
        fmt="%.9g",
    )
    return path


def _run(*args: str):
    return CliRunner().invoke(app, ["metrics", "reach", *args])


@pytest.fixture
def trial(tmp_path: Path) -> Path:
    t = reaches.times()
    human = reaches.straight([0.0, 0.3], [0.08, 0.36], t)
    robot = reaches.straight([0.1, 0.45], [0.2, 0.5], t)
    return _write(tmp_path / "trial.csv", t, human, robot)


def test_json_has_exactly_the_documented_keys(trial: Path) -> None:
    result = _run("--trial", str(trial), "--target", "0.2,0.5", "--json")
    assert result.exit_code == 0, result.output
    values = json.loads(result.stdout)
    assert list(values) == KEYS
    assert values["final_distance_error_m"] < 1e-3
    assert values["threshold_m_s"] == pytest.approx(0.002)


def test_table_output_names_every_metric(trial: Path) -> None:
    result = _run("--trial", str(trial), "--target", "0.2,0.5")
    assert result.exit_code == 0
    assert all(k in result.stdout for k in KEYS)


def test_target_off_by_an_angle_shows_in_the_direction_errors(trial: Path) -> None:
    # The robot went from (0.1, 0.45) along (0.1, 0.05); a target along (0.05, 0.1) is 36.87° off.
    values = json.loads(_run("--trial", str(trial), "--target", "0.15,0.55", "--json").stdout)
    expected = np.degrees(np.arctan2(0.1, 0.05) - np.arctan2(0.05, 0.1))
    assert values["final_direction_error_deg"] == pytest.approx(expected, abs=0.05)
    assert values["initial_direction_error_deg"] == pytest.approx(expected, abs=0.05)


def _bad(tmp_path: Path, kind: str) -> Path:
    t = reaches.times()
    human = reaches.straight([0.0, 0.3], [0.08, 0.36], t)
    robot = human.copy()
    path = tmp_path / f"{kind}.csv"
    if kind == "nan":
        human[40, 1] = np.nan
    elif kind == "gap":
        keep = np.ones(len(t), bool)
        keep[60:90] = False
        return _write(path, t[keep], human[keep], robot[keep])
    elif kind == "still":
        human[:] = human[0]
    elif kind == "moving":
        cut = int(1.0 * reaches.RATE_HZ)
        return _write(path, t[:cut], human[:cut], robot[:cut])
    elif kind == "header":
        path.write_text("time,hx,hy\n0,1,2\n")
        return path
    elif kind == "text":
        path.write_text("t,human_x,human_y,robot_x,robot_y\n0,a,b,c,d\n")
        return path
    return _write(path, t, human, robot)


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        ("nan", "NaN"),
        ("gap", "gap"),
        ("still", "never moves"),
        ("moving", "never stops"),
        ("header", "missing column"),
        ("text", "must be a number"),
    ],
)
def test_bad_trials_exit_2_with_a_clear_message(tmp_path: Path, kind: str, message: str) -> None:
    result = _run("--trial", str(_bad(tmp_path, kind)), "--target", "0.1,0.4", "--json")
    assert result.exit_code == 2
    assert message in result.stderr
    assert result.stderr.startswith("error: ")


def test_missing_file_and_bad_target_exit_2(tmp_path: Path, trial: Path) -> None:
    assert "no such file" in _run("--trial", str(tmp_path / "nope.csv"), "--target", "0,0").stderr
    result = _run("--trial", str(trial), "--target", "0.1")
    assert result.exit_code == 2 and "X,Y" in result.stderr


def test_plot_draws_the_trial(trial: Path, tmp_path: Path) -> None:
    out = tmp_path / "trial.png"
    result = _run("--trial", str(trial), "--target", "0.2,0.5", "--json", "--plot", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert list(json.loads(result.stdout)) == KEYS


def test_session_command_scores_a_targeting_log(tmp_path: Path) -> None:
    from tests.studies.targeting.test_metrics import _session

    targets = [np.array([0.1, 0.4]), np.array([0.0, 0.45]), np.array([0.0, 0.45])]
    _session(tmp_path, targets)
    out = tmp_path / "trials.csv"
    result = CliRunner().invoke(
        app, ["metrics", "session", "--log", str(tmp_path / "targeting.mcap"), "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    assert "3 trials, 1 not scored" in result.stdout and "cartesian" in result.stdout
    assert out.read_text().count("\n") == 4
    missing = CliRunner().invoke(app, ["metrics", "session", "--log", str(tmp_path / "no.mcap")])
    assert missing.exit_code == 2 and "no such file" in missing.stderr
