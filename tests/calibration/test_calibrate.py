"""The whole chain and ``teleoplab calibrate``: GO on good data, NO-GO with the reason."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from teleoplab.calibration.csv_format import write_csv
from teleoplab.calibration.recording import write_recording
from teleoplab.calibration.report import calibrate, heldout_test_for
from teleoplab.cli import app
from teleoplab.mapping import load_mapping

from .fakes import fake_recording

MOTIONS = ("ch3/top-right", "ch3/bottom-left")


def test_a_good_calibration_is_go_and_recovers_the_mapping() -> None:
    recs = [fake_recording(m, trial=k, seed=k, noise_m=0.001) for k, m in enumerate(MOTIONS)]
    mapping, report = calibrate(recs, "similarity")
    assert report.verdict.go, report.verdict.line()
    assert report.heldout_test == 3
    assert report.heldout_error_m["similarity"] < 0.003 < report.heldout_error_m["cartesian"]
    assert mapping.params_.scale == pytest.approx(1.4, rel=0.01)
    assert report.geometry.bijective and report.geometry.robot_workspace_covered > 0.6
    assert any(line.startswith("GO:") for line in report.lines())


def test_too_little_coverage_is_no_go_with_the_reason() -> None:
    # a person who moves twice as far as the robot: scale 0.6, the mapped workspace is small
    recs = [fake_recording(m, trial=k, scale=0.6, offset=(0.0, 0.5)) for k, m in enumerate(MOTIONS)]
    _, report = calibrate(recs, "similarity")
    assert not report.verdict.go
    assert "covers only" in report.verdict.line()


def test_heldout_test_follows_the_data() -> None:
    class _R:  # the only thing heldout_test_for reads
        def __init__(self, subject: str) -> None:
            self.metadata = type("M", (), {"subject": subject})

    assert heldout_test_for([_R("a")]) == 2
    assert heldout_test_for([_R("a"), _R("a")]) == 3
    assert heldout_test_for([_R("a"), _R("b")]) == 4


@pytest.mark.slow
def test_cli_calibrates_from_a_session_log_and_a_csv(tmp_path: Path) -> None:
    a = write_recording(tmp_path / "a.mcap", fake_recording(MOTIONS[0], trial=1, seed=1))
    b = write_csv(tmp_path / "b.csv", fake_recording(MOTIONS[1], trial=2, seed=2))
    out, rep = tmp_path / "mapping.json", tmp_path / "report.json"
    result = CliRunner().invoke(app, ["calibrate", "--recording", str(a), "--recording", str(b),
                                      "--out", str(out), "--report-json", str(rep)])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "held-out error" in result.output and "GO:" in result.output
    assert load_mapping(out).name == "variable-similarity"
    assert json.loads(rep.read_text())["verdict"]["go"] is True


@pytest.mark.slow
def test_cli_no_go_exits_1_and_keeps_the_mapping_unless_forced(tmp_path: Path) -> None:
    paths = [write_recording(tmp_path / f"{k}.mcap", fake_recording(m, trial=k, scale=0.6,
                                                                    offset=(0.0, 0.5)))
             for k, m in enumerate(MOTIONS)]  # fmt: skip
    args = ["calibrate", "--model", "affine", "--out", str(tmp_path / "m.json")]
    for p in paths:
        args += ["--recording", str(p)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 1 and "NO-GO" in result.output
    assert not (tmp_path / "m.json").exists()
    assert CliRunner().invoke(app, [*args, "--force"]).exit_code == 1
    assert (tmp_path / "m.json").exists()


@pytest.mark.slow
def test_cli_bad_input_is_one_clear_line(tmp_path: Path) -> None:
    import subprocess
    import sys

    missing = tmp_path / "nope.c3d"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    cmd = [sys.executable, "-m", "teleoplab", "calibrate", "--recording", str(missing)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, env=env)
    assert done.returncode == 2
    assert done.stderr.strip() == f"error: {missing}: no such file"


@pytest.mark.slow
def test_cli_on_lab_files_c3d_with_its_robot_log_and_xdf_without_metadata(tmp_path: Path) -> None:
    from teleoplab.calibration.c3d_format import write_c3d

    from .test_importers import _xdf_streams
    from .xdf_writer import write_xdf

    c3d_rec = fake_recording(MOTIONS[0], trial=1, seed=1)
    c3d = write_c3d(tmp_path / "trial01.c3d", c3d_rec)
    log = write_csv(tmp_path / "ros_log_01.csv", c3d_rec, mocap=False)
    xdf = write_xdf(tmp_path / "trial02.xdf", _xdf_streams(fake_recording(MOTIONS[1], seed=2)))
    args = ["calibrate", "--recording", str(c3d), "--recording", str(xdf), "--robot", str(log),
            "--subject", "s01", "--arm-length-m", "0.62", "--motion", "ch3/top-right",
            "--protocol", "calibration-ch3", "--model", "similarity"]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "GO:" in result.output and "s01 ch3/top-right #2" in result.output


def test_cli_takes_a_folder_and_skips_the_practice(tmp_path: Path) -> None:
    folder = tmp_path / "recordings" / "s01"
    folder.mkdir(parents=True)
    practice = fake_recording("ch2/practice", trial=0)
    write_recording(folder / "00_practice.mcap", practice)
    for k, m in enumerate(MOTIONS, start=1):
        write_recording(folder / f"{k:02d}.mcap", fake_recording(m, trial=k, seed=k))
    result = CliRunner().invoke(app, ["calibrate", "--recording", str(tmp_path / "recordings"),
                                      "--model", "similarity"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "skipped 1 practice" in result.output and "2 recording(s) of s01" in result.output
