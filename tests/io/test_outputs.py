"""Existing outputs are never replaced silently; bad output paths and full disks are one line.

Each case goes through ``teleoplab``'s real entry point (:func:`teleoplab.cli.main`), as a
person's shell would: exit code 2 and one ``error:`` line, never a traceback.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from teleoplab.io.csv_xy import write_xy_csv
from teleoplab.mapping import population_mapping, save_mapping


def teleoplab(monkeypatch, capsys, *args: str) -> tuple[int, str]:
    """Run the ``teleoplab`` command; (exit code, stderr)."""
    from teleoplab.cli import main

    monkeypatch.setattr(sys, "argv", ["teleoplab", *args])
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


def _one_error(err: str, *fragments: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], err


@pytest.fixture()
def inputs(tmp_path: Path) -> dict[str, Path]:
    t = np.arange(200) / 100.0
    xy = np.column_stack((0.1 * np.cos(t), 0.4 + 0.1 * np.sin(t)))
    mapping = save_mapping(tmp_path / "m.json", population_mapping()) or tmp_path / "m.json"
    return {
        "human": write_xy_csv(tmp_path / "h.csv", t, xy),
        "robot": write_xy_csv(tmp_path / "r.csv", t, 1.5 * xy),
        "mapping": Path(mapping),
    }


def test_run_refuses_an_existing_log_unless_overwrite(monkeypatch, capsys, tmp_path) -> None:
    log = tmp_path / "s.mcap"
    log.write_bytes(b"a session someone cares about")
    code, err = teleoplab(monkeypatch, capsys, "run", "--log", str(log), "--duration", "0.01")
    assert code == 2 and log.read_bytes() == b"a session someone cares about"
    _one_error(err, str(log), "exists", "--overwrite")


@pytest.mark.parametrize(
    ("where", "message"),
    [("folder", "is a folder"), ("missing/s.mcap", "does not exist")],
)
def test_run_refuses_a_log_path_it_cannot_write(monkeypatch, capsys, tmp_path, where, message):
    (tmp_path / "folder").mkdir()
    code, err = teleoplab(monkeypatch, capsys, "run", "--log", str(tmp_path / where))
    assert code == 2
    _one_error(err, message)


def test_mapping_fit_refuses_an_existing_out(monkeypatch, capsys, tmp_path, inputs) -> None:
    out = tmp_path / "fit.json"
    out.write_text("{}")
    args = ("mapping", "fit", "--model", "similarity", "--human", str(inputs["human"]),
            "--robot", str(inputs["robot"]), "--out", str(out))  # fmt: skip
    code, err = teleoplab(monkeypatch, capsys, *args)
    assert code == 2 and out.read_text() == "{}"
    _one_error(err, "exists", "--overwrite")
    assert teleoplab(monkeypatch, capsys, *args, "--overwrite")[0] == 0
    assert '"similarity"' in out.read_text()


def test_export_refuses_a_folder_that_holds_files(monkeypatch, capsys, tmp_path) -> None:
    out = tmp_path / "tables"
    out.mkdir()
    (out / "hand.csv").write_text("mine")
    code, err = teleoplab(
        monkeypatch, capsys, "export", str(tmp_path / "s.mcap"), "--out", str(out)
    )
    assert code == 2 and (out / "hand.csv").read_text() == "mine"
    _one_error(err, "already holds files", "--overwrite")


@pytest.mark.parametrize(
    ("err", "hint"),
    [(28, "disk is full"), (30, "read-only"), (13, "permission denied")],  # ENOSPC, EROFS, EACCES
)
def test_a_write_that_fails_is_one_clear_line(monkeypatch, capsys, tmp_path, inputs, err, hint):
    import os

    def refuse(*args: object, **kwargs: object) -> None:
        raise OSError(err, os.strerror(err), str(tmp_path / "o.csv"))

    monkeypatch.setattr("teleoplab.io.csv_xy.write_xy_csv", refuse)
    code, out = teleoplab(
        monkeypatch, capsys, "mapping", "apply", "--mapping", str(inputs["mapping"]),
        "--in", str(inputs["human"]), "--out", str(tmp_path / "o.csv"),
    )  # fmt: skip
    assert code == 2
    _one_error(out, "o.csv", hint)


def test_a_read_only_folder_is_refused_before_any_work(tmp_path) -> None:
    import os

    from teleoplab.errors import OutputError
    from teleoplab.io.outputs import check_output_file

    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        if os.access(folder, os.W_OK):
            pytest.skip("running as root: every folder is writable")
        with pytest.raises(OutputError, match="not writable"):
            check_output_file(folder / "x.json", overwrite=False)
    finally:
        folder.chmod(0o755)


def test_an_oserror_anywhere_in_a_command_is_one_line(monkeypatch, capsys, tmp_path) -> None:
    import errno

    from teleoplab.calibration import importers

    def refuse(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", "/somewhere")

    monkeypatch.setattr(importers, "load_recording", refuse)
    code, err = teleoplab(monkeypatch, capsys, "calibrate", "--recording", str(tmp_path / "r.mcap"))
    assert code == 2
    _one_error(err, "/somewhere", "disk is full")
