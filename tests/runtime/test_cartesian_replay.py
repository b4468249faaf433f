"""Cartesian (3-D) sessions replay bit for bit and export with their z columns: a runtime
pick-and-place session (the simulated grasping person as tracker, the scene's hand on its
servos, the study's renderer) is re-run from its log; a tampered log fails the replay."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from teleoplab.cli import app, main
from teleoplab.errors import FileFormatError
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime.replay import COMMAND_STREAMS, replay_log

from .conftest import copy_log

runner = CliRunner()


@pytest.mark.slow
def test_a_pick_and_place_session_replays_bit_for_bit(pick_and_place_log: Path, tmp_path: Path):
    original = read_session(pick_and_place_log)
    report = replay_log(pick_and_place_log, tmp_path / "replay.mcap")
    assert [c.name for c in report.comparisons] == list(COMMAND_STREAMS)
    assert report.reproduced, report.comparisons
    replayed = read_session(tmp_path / "replay.mcap")
    for name in COMMAND_STREAMS:
        a, b = original.streams[name], replayed.streams[name]
        assert a.fields == b.fields and np.array_equal(a.t_s, b.t_s)
        assert np.array_equal(a.values, b.values)  # every command, every tick
    # the streams compared are not trivially equal: the hand moved in 3-D and the jaw gripped
    cmd = original.streams["robot_command"]
    assert cmd.fields[:3] == ("x_m", "y_m", "z_m")
    assert np.ptp(cmd.column("z_m")) > 0.02 and np.ptp(cmd.column("x_m")) > 0.05
    assert original.streams["gripper_command"].column("effort_n").max() > 10.0
    assert np.ptp(original.streams["haptic_command"].column("torque_nm")) > 0.01
    # the replay ran on the log's own arm: the measured hand it played is the recorded one
    assert np.array_equal(
        replayed.streams["robot_hand"].values, original.streams["robot_hand"].values
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "change",
    [("hand", "z_m", 200, 0.001), ("gripper_state", "aperture_m", 1500, 0.0005)],
    ids=["hand-z", "gripper-aperture"],
)
def test_a_tampered_cartesian_log_fails_the_replay(
    pick_and_place_log: Path, tmp_path: Path, change: tuple[str, str, int, float]
):
    """One hand height moved by 1 mm (efferent chain) or one jaw aperture by 0.5 mm (haptic
    chain): the commands no longer reproduce and ``teleoplab replay`` exits non-zero."""
    bad = copy_log(pick_and_place_log, tmp_path / "tampered.mcap", change=change)
    result = runner.invoke(app, ["replay", str(bad), "--out", str(tmp_path / "r.mcap")])
    assert result.exit_code == 1, result.output
    assert "differ" in result.output and "did not reproduce" in result.output
    stream = "robot_command" if change[0] == "hand" else "gripper_command"
    line = next(ln for ln in result.output.splitlines() if ln.startswith(stream))
    assert "differ" in line


def test_the_untampered_log_replays_through_the_cli(pick_and_place_log: Path, tmp_path: Path):
    result = runner.invoke(
        app, ["replay", str(pick_and_place_log), "--out", str(tmp_path / "r.mcap")]
    )
    assert result.exit_code == 0, result.output
    assert "reproduced exactly" in result.output


@pytest.mark.parametrize(
    ("dropped", "message"),
    [("mapping", "Cartesian .* records no mapping"), ("arm", "no 'arm' metadata")],
)
def test_a_cartesian_log_missing_what_replay_needs_is_refused(
    pick_and_place_log: Path, tmp_path: Path, dropped: str, message: str
):
    log = copy_log(pick_and_place_log, tmp_path / "partial.mcap", drop_metadata=(dropped,))
    with pytest.raises(FileFormatError, match=message):
        replay_log(log, tmp_path / "r.mcap")


def test_the_cli_says_what_is_missing_and_exits_2(
    pick_and_place_log: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
):
    log = copy_log(pick_and_place_log, tmp_path / "nomap.mcap", drop_metadata=("mapping",))
    monkeypatch.setattr(sys, "argv", ["teleoplab", "replay", str(log)])
    with pytest.raises(SystemExit) as exited:
        main()
    assert exited.value.code == 2
    assert "error: the Cartesian (3-D) session log records no mapping" in capsys.readouterr().err


def test_the_renderer_recipe_is_what_makes_the_haptic_commands_reproduce(
    pick_and_place_log: Path, tmp_path: Path
):
    """Without its recipe the replay would run a fresh renderer, not the study's one settled
    with the scene: the haptic commands differ. A protocol's renderer marked as having no
    recipe (what run_session writes then) is refused with a clear error."""
    log = copy_log(pick_and_place_log, tmp_path / "old.mcap", drop_metadata=("renderer",))
    by_name = {c.name: c for c in replay_log(log, tmp_path / "r.mcap").comparisons}
    assert by_name["robot_command"].mismatched == 0  # the efferent chain needs no renderer
    assert by_name["haptic_command"].mismatched > 0
    marked = {"renderer": {"builder": None, "type": "HapticRenderer"}}
    log = copy_log(pick_and_place_log, tmp_path / "norecipe.mcap", set_metadata=marked)
    with pytest.raises(FileFormatError, match="no recipe to rebuild it"):
        replay_log(log, tmp_path / "r2.mcap")


@pytest.mark.slow
def test_export_writes_the_z_columns(pick_and_place_log: Path, tmp_path: Path):
    out = tmp_path / "tables"
    result = runner.invoke(app, ["export", str(pick_and_place_log), "--out", str(out)])
    assert result.exit_code == 0, result.output
    s = read_session(pick_and_place_log)
    expected = {
        "hand": [
            "x_m",
            "y_m",
            "z_m",
            "valid",
            "source_t_s",
            "mapped_x_m",
            "mapped_y_m",
            "mapped_z_m",
            "qw",  # the grasping person's hand turns (issue 17)
            "qx",
            "qy",
            "qz",
        ],
        "robot_command": ["x_m", "y_m", "z_m", "state", "clamped"],
        "robot_hand": ["x_m", "y_m", "z_m", "valid"],
    }
    for name, fields in expected.items():
        table = pd.read_csv(out / f"{name}.csv")
        assert list(table.columns) == ["t_s", *fields], name
        assert np.array_equal(table.to_numpy()[:, 1:], s.streams[name].values, equal_nan=True)
    gripper = pd.read_csv(out / "gripper.csv")  # the study's own stream, table frame
    assert {"hand_z_m", "object_z_m", "object_lift_m"} <= set(gripper.columns)
    specs = pd.read_json(out / "streams.json")
    assert specs["robot_command"]["frame"] == "table"
    assert list(specs["robot_command"]["units"])[:3] == ["m", "m", "m"]


def test_teleoplab_run_drives_the_cartesian_arm_from_a_3d_log(
    pick_and_place_log: Path, tmp_path: Path
):
    """``teleoplab run --robot cartesian --tracker replay -o tracker.log=LOG``: a recorded 3-D
    hand moves the scene's hand in a fresh session, whose log replays exactly."""
    log = tmp_path / "cli3d.mcap"
    args = ["run", "--robot", "cartesian", "--tracker", "replay", "-o"]
    args.append(f"tracker.log={pick_and_place_log}")
    result = runner.invoke(
        app, [*args, "--duration", "0.5", "--haptics", "grip", "--log", str(log)]
    )
    assert result.exit_code == 0, result.output
    s, source = read_session(log), read_session(pick_and_place_log).streams["hand"]
    hand = s.streams["hand"]
    n = len(hand)
    assert n == np.count_nonzero(source.t_s < 0.5) and s.metadata["arm"]["frame"] == "table"
    assert np.array_equal(hand.values[:, :5], source.values[:n, :5])  # x, y, z, valid, time
    assert s.streams["robot_command"].fields[:3] == ("x_m", "y_m", "z_m")
    replayed = runner.invoke(app, ["replay", str(log), "--out", str(tmp_path / "r.mcap")])
    assert replayed.exit_code == 0 and "reproduced exactly" in replayed.output


def test_teleoplab_run_refuses_to_mix_2d_and_3d(pick_and_place_log: Path, tmp_path: Path):
    """The arm's dimensions against the tracker's, whatever the backends are called."""
    log = ["--log", str(tmp_path / "x.mcap"), "--duration", "0.1"]
    cases = [
        (["--robot", "cartesian"], "(SimHandTracker) gives 2-D hands"),
        (["--tracker", "replay", "-o", f"log={pick_and_place_log}"], "gives 3-D hands"),
        (["--robot", "cartesian", "--tracker", "lsl"], "(LslHandTracker) gives 2-D hands"),
        (["--robot", "arm"], "no robot backend named 'arm'; available: ['cartesian',"),
    ]
    for args, message in cases:
        result = runner.invoke(app, ["run", *args, *log])
        assert result.exit_code == 2 and message in result.output, (args, result.output)
        assert not (tmp_path / "x.mcap").exists()  # refused before the log is opened
