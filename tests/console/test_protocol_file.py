"""`teleoplab console --protocol FILE`: per-activity default options, checked at start-up."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.console.activities import base
from teleoplab.console.hub import ConsoleHub
from teleoplab.errors import ConfigError, InputError


def _nested(depth: int) -> Any:
    doc: Any = []
    for _ in range(depth):
        doc = [doc]
    return doc


def _write(tmp_path: Path, doc: Any) -> Path:
    path = tmp_path / "protocol.json"
    path.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return path


def test_a_valid_protocol_is_read_as_given(tmp_path: Path) -> None:
    doc = {"targeting": {"n_sets": 1, "targets_per_set": 10}, "calibration": {"loops": 2}}
    assert base.load_protocol(_write(tmp_path, doc)) == doc


def test_a_lab_can_turn_the_washout_off_or_shorten_it(tmp_path: Path) -> None:
    doc = {"targeting": {"washout": False, "washout_viewings": 1, "washout_loops": 2}}
    assert base.load_protocol(_write(tmp_path, doc)) == doc


@pytest.mark.parametrize(
    ("doc", "error", "words"),
    [
        ("{not json", InputError, "not JSON"),
        ([1, 2], InputError, "object of activity names"),
        ({"dance": {}}, ConfigError, "no activity named 'dance'"),
        ({"targeting": 3}, InputError, "must be an object"),
        ({"targeting": {"n_set": 1}}, InputError, "unknown options ['n_set']"),
        ("[" * 50_000 + "]" * 50_000, InputError, "not JSON"),  # past Python's recursion
        ({"targeting": {"n_sets": _nested(80)}}, InputError, "nested deeper than 64"),
        ('{"targeting": {"n_sets": ' + "7" * 5000 + "}}", InputError, "not JSON"),
    ],
)
def test_a_bad_protocol_is_refused_with_the_reason(
    tmp_path: Path, doc: Any, error: type[Exception], words: str
) -> None:
    with pytest.raises(error, match=words.replace("[", r"\[").replace("]", r"\]")):
        base.load_protocol(_write(tmp_path, doc))


def test_the_cli_refuses_a_bad_protocol_before_serving(tmp_path: Path) -> None:
    path = _write(tmp_path, {"targeting": {"n_set": 1}})
    result = CliRunner().invoke(
        app, ["console", "--protocol", str(path), "--out", str(tmp_path), "--rt-priority", "0"]
    )
    assert result.exit_code == 2
    assert "unknown options ['n_set']" in result.output


def test_the_cli_refuses_a_bad_mapping_file_before_serving(tmp_path: Path) -> None:
    bad = tmp_path / "m.json"
    bad.write_text('{"format": "teleoplab.mapping", "version": 1, "model": [], "params": 3}')
    result = CliRunner().invoke(
        app, ["console", "--mapping", str(bad), "--out", str(tmp_path), "--rt-priority", "0"]
    )
    assert result.exit_code == 2, result.output
    assert "m.json: bad mapping file: model: input should be a valid string" in result.output


def test_the_pages_options_override_the_protocols(tmp_path: Path, monkeypatch: Any) -> None:
    seen: list[dict[str, Any]] = []

    class Recorder(base.Activity):
        name = "free"

        def __init__(self, options: dict[str, Any], context: Any) -> None:
            seen.append(dict(options))
            raise InputError("recorded")  # never run: only the options matter here

    monkeypatch.setattr("teleoplab.console.hub.activity_class", lambda name: Recorder)
    hub = ConsoleHub(tmp_path, protocol={"free": {"duration_s": 30.0, "mapping": "population"}})
    with pytest.raises(Exception, match="recorded"):
        hub._on_start(None, {"activity": "free", "options": {"duration_s": 5.0}})  # type: ignore[arg-type]
    assert seen == [{"duration_s": 5.0, "mapping": "population"}]
