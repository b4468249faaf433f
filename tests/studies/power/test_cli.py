"""``teleoplab study power NAME``: one command per study, and bad options as one clear line
before anything runs."""

from typer.testing import CliRunner

from teleoplab.cli import app

runner = CliRunner()


def power(*args):
    return runner.invoke(app, ["study", "power", *args])


def test_every_study_has_a_power_command():
    result = power("--help")
    assert result.exit_code == 0
    for name in ("mimicry", "targeting", "pick-and-place"):
        assert name in result.output


def test_bad_options_are_one_error_line(tmp_path):
    cases = [
        (["--subjects", "6,x"], "comma-separated whole numbers"),
        (["--subjects", "1,6"], "subjects must be at least 2"),
        (["--alpha", "0"], "--alpha must lie between 0 and 1"),
        (["--seed", "-1"], "--seed must be 0 or more"),
    ]
    for args, message in cases:
        result = power("pick-and-place", "--out", str(tmp_path / "new"), *args)
        assert result.exit_code == 2, result.output
        assert message in result.output


def test_an_out_holding_other_files_needs_overwrite(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    result = power("mimicry", "--out", str(tmp_path), "--quick", "--subjects", "2")
    assert result.exit_code == 2
    assert "already holds files; pass --overwrite" in result.output
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_an_out_of_this_design_made_by_other_code_is_named(tmp_path):
    import json

    from teleoplab.studies.power.plan import design_settings
    from teleoplab.studies.registry import load_studies

    study = load_studies()["mimicry"]
    run = tmp_path / "runs" / "0ldkey000000"
    run.mkdir(parents=True)
    settings = design_settings(study.Config.quick(seed=0, subjects=2))
    doc = {"study": "mimicry", "key": run.name, "code": "0ldc0de00000", "settings": settings}
    (run / "design.json").write_text(json.dumps(doc))
    result = power("mimicry", "--out", str(tmp_path), "--quick", "--subjects", "2")
    assert result.exit_code == 2, result.output
    assert "studies made by other teleoplab code (source 0ldc0de00000; now" in result.output


def test_an_interrupted_power_run_says_what_was_kept(tmp_path, monkeypatch):
    import teleoplab.studies.power.grid as grid

    def interrupted_run(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(grid, "run_power", interrupted_run)
    result = power("mimicry", "--out", str(tmp_path / "out"), "--quick", "--subjects", "2")
    assert result.exit_code == 130, result.output
    assert f"interrupted: the studies finished so far are stored in {tmp_path / 'out'}/runs" in (
        result.output
    )


SIGTERMED_COMMAND = """
import sys, time
from pathlib import Path
import typer
from teleoplab.cli._errors import run_with_clean_errors

app = typer.Typer()

@app.command()
def work(out: Path) -> None:
    try:
        out.with_suffix(".started").write_text("")
        time.sleep(60)
    finally:
        out.write_text("closed")

run_with_clean_errors(app)
"""


def test_sigterm_unwinds_a_command_so_its_cleanup_runs(tmp_path):
    """Every command's `with`/`finally` runs on SIGTERM (a Dask cluster shut down, a log
    finished), as on Ctrl-C, instead of the process vanishing mid-write."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "closed.txt"
    child = subprocess.Popen([sys.executable, "-c", SIGTERMED_COMMAND, str(out)],
                             stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 60
    while not out.with_suffix(".started").exists():
        assert child.poll() is None, child.stderr.read() if child.stderr else ""
        assert time.monotonic() < deadline
        time.sleep(0.05)
    child.send_signal(signal.SIGTERM)
    assert child.wait(timeout=60) != 0
    assert out.read_text() == "closed"
