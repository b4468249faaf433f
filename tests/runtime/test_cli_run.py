"""teleoplab run -> replay -> export, and replay failing on a tampered log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.replay import replay_log

from .conftest import copy_log

runner = CliRunner()


@pytest.mark.slow
def test_run_replay_export_round_trip(tmp_path: Path):
    log = tmp_path / "s.mcap"
    result = runner.invoke(
        app,
        [
            "run",
            "--log",
            str(log),
            "--duration",
            "1",
            "--haptics",
            "grip,contact",
            "-o",
            "object_name=cup",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "1000 ticks" in result.output and "safety" in result.output
    config = read_session(log).metadata["configuration"]
    assert config["modalities"] == ["contact", "grip"]
    assert config["options"]["gripper"] == {"object_name": "cup"}

    ok = runner.invoke(app, ["replay", str(log)])
    assert ok.exit_code == 0 and "reproduced exactly" in ok.output

    bad_log = tmp_path / "tampered.mcap"
    copy_log(log, bad_log, change=("hand", "x_m", 100, 0.001))  # one sample moved 1 mm
    bad = runner.invoke(app, ["replay", str(bad_log)])
    assert bad.exit_code == 1 and "differ" in bad.output

    out = tmp_path / "tables"
    exported = runner.invoke(app, ["export", str(log), "--out", str(out)])
    assert exported.exit_code == 0
    hand = pd.read_csv(out / "hand.csv")
    s = read_session(log)
    assert list(hand.columns) == ["t_s", *s.streams["hand"].fields]
    assert np.array_equal(hand.to_numpy()[:, 1:], s.streams["hand"].values, equal_nan=True)
    assert (out / "metadata.json").exists() and (out / "events.csv").exists()
    pq = runner.invoke(
        app, ["export", str(log), "--out", str(tmp_path / "pq"), "--format", "parquet"]
    )
    assert pq.exit_code == 0
    table = pd.read_parquet(tmp_path / "pq" / "robot_command.parquet")
    assert np.array_equal(table.to_numpy()[:, 1:], s.streams["robot_command"].values)


def test_run_refuses_bad_options(tmp_path: Path):
    log = ["--log", str(tmp_path / "x.mcap")]
    r = runner.invoke(app, ["run", *log, "--tracker", "vicon"])
    assert r.exit_code == 2 and "no tracker backend named 'vicon'; available:" in r.output
    r = runner.invoke(app, ["run", *log, "--tracker", "replay"])
    assert r.exit_code == 2 and "needs log=PATH" in r.output
    r = runner.invoke(app, ["run", *log, "-o", "object_name=mug"])
    assert r.exit_code == 2 and "option object_name must be one of block, cup" in r.output
    r = runner.invoke(app, ["run", *log, "-o", "tracker.rate_hz=fast"])
    assert r.exit_code == 2 and "option rate_hz must be a number, got 'fast'" in r.output
    r = runner.invoke(app, ["run", *log, "-o", "camera.x=1"])
    assert r.exit_code == 2 and "options for unknown device kind 'camera'" in r.output
    r = runner.invoke(app, ["run", *log, "-o", "nothing=1"])
    assert r.exit_code == 2 and "none of the chosen backends takes an option 'nothing'" in r.output
    assert not (tmp_path / "x.mcap").exists()


def test_run_rehearses_faults_and_the_log_records_them(tmp_path: Path):
    log = tmp_path / "f.mcap"
    args = ["run", "--log", str(log), "--duration", "1.2", "--gripper", "none", "--haptic", "none"]
    specs = ["jump@0.3:0.05=0.3", "dropout@0.6:0.5", "nan@0.4:0.05"]
    result = runner.invoke(app, [*args, *(a for spec in specs for a in ("--fault", spec))])
    assert result.exit_code == 0, result.output
    assert "dropout_stop" in result.output  # the events line names what happened
    s = read_session(log)
    assert s.metadata["configuration"]["faults"] == specs
    reasons = {e.data["reason"] for e in s.events if e.kind == "rejected_sample"}
    assert reasons == {"jump", "nan"}
    assert replay_log(log, tmp_path / "r.mcap").reproduced  # the log holds the faulted samples


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        ("dropout", "KIND@START_S:DURATION_S"),
        ("teleport@1:1", "must be one of"),
        ("dropout@1:0", "duration must be > 0"),
        ("dropout@nan:1", "must be in"),
        ("jump@1:1=9", "must be in"),
        ("nan@1:1=2", "only jump"),
    ],
)
def test_run_refuses_bad_faults_with_the_form(tmp_path: Path, spec, says):
    result = runner.invoke(app, ["run", "--log", str(tmp_path / "x.mcap"), "--fault", spec])
    assert result.exit_code == 2 and says in result.output
    assert not (tmp_path / "x.mcap").exists()


def test_run_refuses_an_unknown_log_loss_policy(tmp_path: Path):
    args = ["run", "--log", str(tmp_path / "x.mcap"), "--on-log-loss", "shrug"]
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and "on_log_loss must be one of" in result.output
