"""`teleoplab study targeting --logs`: recorded logs give the study's own analysis (3.4-3.5).

One small simulated study (two subjects, one set of four targets per mapping) is the
reference: its logs, re-read from disk, must give exactly the study's results.json; the same
logs rewritten in the console's layout (mappings in ``mapping_switch`` events or a kept
``calibration.json``, no washout) must give the same statistics and geometry.
"""

from __future__ import annotations

import io
import json
import shutil
import sys
from pathlib import Path
from typing import Any

import pytest
from mcap.records import Chunk
from mcap.stream_reader import StreamReader

from teleoplab.errors import FileFormatError, InputError
from teleoplab.io.sessionlog import SessionLogWriter, read_session
from teleoplab.io.sessionlog_format import Event
from teleoplab.mapping import load_mapping, save_mapping
from teleoplab.mapping.serialization import mapping_to_dict
from teleoplab.studies.targeting.logs import (
    TargetingAnalysis,
    analyze_targeting_logs,
    write_logs_report,
)

from .short_study import ShortStudy

# every test reads one simulated study of two subjects (5-10 s on a busy machine)
pytestmark = pytest.mark.slow

WRITER_KEYS = ("format_version", "software_version", "created_utc")
SAME_IN_CONSOLE = ("mappings", "subjects", "trials", "metrics", "mapping_means", "tlx",
                   "preferences", "geometry", "common_workspace")  # fmt: skip


@pytest.fixture
def study(short_study: ShortStudy) -> Path:
    """The package's one short simulated study (conftest.short_study), its --out folder."""
    return short_study.out


def _analyze(inputs: list[Path], out: Path, **options: Any) -> TargetingAnalysis:
    """Analyze the logs and write the report, as ``teleoplab study targeting --logs`` does."""
    analysis = analyze_targeting_logs(inputs, progress=False, **options)
    write_logs_report(analysis, out)
    return analysis


def _results(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "results.json").read_text())


def _subject_dirs(study: Path) -> list[Path]:
    return sorted((study / "subjects").iterdir())


def _largest_chunk_middle(data: bytes) -> int:
    """The middle byte of the log's largest chunk (CRC-checked data): where the writer's
    wall-clock flushes put the chunk boundaries depends on the machine's load."""
    stream = io.BytesIO(data)
    spans, start = [], 8
    for record in StreamReader(stream, emit_chunks=True).records:
        if isinstance(record, Chunk):
            spans.append((stream.tell() - start, start))
        start = stream.tell()
    size, start = max(spans)
    return start + size // 2


def _rewrite(
    src: Path,
    dst: Path,
    *,
    drop: tuple[str, ...] = (),
    meta: dict[str, Any] | None = None,
    keep: Any = None,
    add: tuple[Event, ...] = (),
) -> Path:
    """``src`` written again to ``dst`` with metadata keys dropped/set, events kept/added."""
    s = read_session(src)
    metadata = {k: v for k, v in s.metadata.items() if k not in (*WRITER_KEYS, *drop)}
    events = sorted([*(e for e in s.events if keep is None or keep(e)), *add], key=lambda e: e.t_s)
    dst.parent.mkdir(parents=True, exist_ok=True)
    with SessionLogWriter(dst, {**metadata, **(meta or {})}) as log:
        for stream in s.streams.values():
            log.add_stream(stream.spec)
            log.write_block(stream.name, stream.t_s, stream.values)
        for e in events:
            log.event(e.t_s, e.kind, e.data)
    return dst


def _switches(log: Path, folder: Path, names: tuple[str, ...]) -> tuple[Event, ...]:
    """``mapping_switch`` events as the console writes them, at each mapping's start."""
    return tuple(
        Event(e.t_s, "mapping_switch", {"mapping": e.data["mapping"],
              "saved": mapping_to_dict(load_mapping(folder / f"mapping_{e.data['mapping']}.json"))})
        for e in read_session(log).events
        if e.kind == "mapping_start" and e.data["mapping"] in names
    )  # fmt: skip


@pytest.fixture
def no_figures(monkeypatch: pytest.MonkeyPatch) -> None:
    """Numbers only: the figures (most of a report's time) are checked in the first test."""
    monkeypatch.setattr("teleoplab.studies.targeting.report._figures", lambda *_: [])


def _cli(monkeypatch: pytest.MonkeyPatch, logs: str, *args: str) -> int:
    from teleoplab.cli import main

    monkeypatch.setattr(sys, "argv", ["teleoplab", "study", "targeting", "--logs", logs, *args])
    with pytest.raises(SystemExit) as exit_:
        main()
    return int(exit_.value.code or 0)


def test_the_simulated_studys_logs_give_exactly_its_results(
    study: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "from_logs"
    assert _cli(monkeypatch, str(study), "--out", str(out)) == 0
    assert "2 subjects from 2 targeting logs (16 other logs skipped)" in capsys.readouterr().out
    assert _results(out) == _results(study)  # every number, from the logs alone
    # byte for byte, too (was test_interface's --quick/--logs check for this study)
    assert (out / "results.json").read_bytes() == (study / "results.json").read_bytes()
    assert not list(out.rglob("*.mcap")), "--logs analyzes; it runs nothing"
    for table in ("trials", "subject_means", "tlx", "washout"):
        assert (out / f"{table}.csv").read_text() == (study / f"{table}.csv").read_text()
    logs = json.loads((out / "logs.json").read_text())
    assert [len(s["washout_logs"]) for s in logs["subjects"]] == [6, 6]
    assert {s["why"] for s in logs["skipped"]} == {"a calibration-ch3 mimicry recording"}
    page = (out / "index.html").read_text()
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert len(figures) >= 10 and all(f"figures/{name}" in page for name in figures)


def test_console_layout_logs_give_the_same_statistics_and_geometry(
    study: Path, tmp_path: Path, no_figures: None
) -> None:
    """Mappings from ``mapping_switch`` events (S02) or a kept calibration (S01, whose
    log also lacks its arm length); no washout recordings, as the console makes none; every
    log under the console's default subject id, so the session folders name the people."""
    root = tmp_path / "console"
    for i, folder in enumerate(_subject_dirs(study)):
        session = root / folder.name
        log = folder / "targeting.mcap"
        session.mkdir(parents=True)
        if i == 0:
            for name in ("individual_vs", "cartesian"):
                shutil.copy(folder / f"mapping_{name}.json", session / f"kept_{name}.json")
            arm = read_session(log).metadata["human_arm_length_m"]
            doc = {"subject": folder.name, "arm_length_m": arm, "individual_vs":
                   "kept_individual_vs.json", "cartesian": "kept_cartesian.json"}  # fmt: skip
            (session / "calibration.json").write_text(json.dumps(doc))
        names = ("population_vs",) if i == 0 else ("cartesian", "population_vs", "individual_vs")
        drop = ("subject_index", "human_arm_length_m") if i == 0 else ("subject_index",)
        meta = {"protocol": "console.targeting", "subject": "console"}
        _rewrite(log, session / "targeting-1.mcap", drop=drop, meta=meta,
                 add=_switches(log, folder, names))  # fmt: skip
    with pytest.raises(InputError, match=r"subject 'console' ran .*--subject-from folder"):
        _analyze([root], tmp_path / "out")
    outcome = _analyze([root], tmp_path / "out", subject_from="folder")
    got, want = _results(tmp_path / "out"), _results(study)
    assert {k: got[k] for k in SAME_IN_CONSOLE} == {k: want[k] for k in SAME_IN_CONSOLE}
    assert got["washout"] is None and want["washout"] is not None
    assert any("no washout recordings" in n for n in outcome.notes)


def test_incomplete_logs_are_noted_or_refused_and_missing_mappings_noted(
    study: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    no_figures: None,
) -> None:
    root = tmp_path / "logs"
    for folder in _subject_dirs(study):
        shutil.copytree(folder, root / folder.name, ignore=shutil.ignore_patterns("washout_*"))
    cut = root / "S01" / "targeting.mcap"
    cut.write_bytes(cut.read_bytes()[:-40])  # the footer lost: a writer killed at the end
    (root / "S02" / "mapping_population_vs.json").unlink()
    assert _cli(monkeypatch, str(root), "--out", str(tmp_path / "no"), "--refuse-incomplete") == 2
    err = capsys.readouterr().err
    assert "\nerror: " in err and "S01/targeting.mcap: incomplete" in err
    outcome = _analyze([root], tmp_path / "out")
    assert [s.subject for s in outcome.subjects] == ["S01", "S02"]
    assert any("S01/targeting.mcap: incomplete" in n for n in outcome.notes)
    assert any("mappings not found (S02: population_vs)" in n for n in outcome.notes)
    results = _results(tmp_path / "out")
    assert results["trials"] == _results(study)["trials"]  # the cut log kept every trial
    assert results["common_workspace"] is None and results["geometry"]  # fits still compared


def test_bad_sets_of_logs_are_refused_with_the_reason(study: Path, tmp_path: Path) -> None:
    s01, s02 = _subject_dirs(study)[:2]
    with pytest.raises(InputError, match=r"no \.mcap session logs"):
        _analyze([tmp_path], tmp_path / "o")
    with pytest.raises(InputError, match="no such file"):
        _analyze([tmp_path / "nope.mcap"], tmp_path / "o")
    calibration = sorted(s01.glob("calibration_*.mcap"))
    with pytest.raises(InputError, match="none of the 8 logs is a targeting session log"):
        _analyze(calibration, tmp_path / "o")
    twice = tmp_path / "again" / "targeting.mcap"
    shutil.copytree(s01, twice.parent, ignore=shutil.ignore_patterns("washout_*", "calib*"))
    with pytest.raises(InputError, match=r"subject 'S01' ran .* in two logs"):
        _analyze([s01 / "targeting.mcap", twice], tmp_path / "o")
    short = _rewrite(s02 / "targeting.mcap", tmp_path / "short" / "targeting.mcap",
                     keep=lambda e: e.data.get("mapping") != "individual_vs")  # fmt: skip
    with pytest.raises(InputError, match="different sets of mappings"):
        _analyze([s01 / "targeting.mcap", short], tmp_path / "o")
    other = tmp_path / "other_population"
    shutil.copytree(s02, other, ignore=shutil.ignore_patterns("washout_*", "calib*"))
    save_mapping(other / "mapping_population_vs.json", load_mapping(s02 / "mapping_cartesian.json"))
    with pytest.raises(InputError, match="different population_vs mappings"):
        _analyze([s01 / "targeting.mcap", other], tmp_path / "o")
    corrupt = tmp_path / "corrupt.mcap"
    data = bytearray((s01 / "targeting.mcap").read_bytes())
    middle = _largest_chunk_middle(bytes(data))
    data[middle : middle + 64] = bytes(64)
    corrupt.write_bytes(bytes(data))
    with pytest.raises(FileFormatError, match="corrupt"):
        _analyze([corrupt], tmp_path / "o")
