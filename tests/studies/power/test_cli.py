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
