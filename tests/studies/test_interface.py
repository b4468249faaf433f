"""The one Study interface (studies/base.py), its registry and the command line generated from it.

Every registered study has the same shape; ``teleoplab study`` lists exactly the registered
studies (a plug-in included, without a line of CLI code); a bad setting gives the same
ConfigError text from Python as from the command line (exit 2, no traceback); OUT is never
written over silently; ``--quick`` runs each study, and ``--logs`` re-analyzes its logs to the
same numbers (the targeting study's: tests/studies/targeting/test_logs.py).
"""

from __future__ import annotations

import dataclasses
import inspect
import json
from collections.abc import Sequence
from dataclasses import dataclass
from importlib.metadata import EntryPoint
from pathlib import Path
from typing import Any, ClassVar

import pytest
import typer
from typer.testing import CliRunner

import teleoplab.studies as studies_pkg
from teleoplab.errors import ConfigError
from teleoplab.studies import STUDIES
from teleoplab.studies.base import Study, StudyConfig, log_paths, setting
from teleoplab.studies.registry import load_studies

VERBS = {"run": ["config", "out_dir"], "analyze": ["logs", "config"],
         "report": ["results", "out_dir"]}  # fmt: skip


def test_the_three_studies_are_registered_under_their_names() -> None:
    assert list(STUDIES) == ["mimicry", "targeting", "pick-and-place"]
    assert all(name == study.name for name, study in STUDIES.items())


@pytest.mark.parametrize("name", ["mimicry", "targeting", "pick-and-place"])
def test_each_study_has_the_one_shape(name: str) -> None:
    study = STUDIES[name]
    assert isinstance(study, Study) and study.summary and study.logs_help
    for verb, params in VERBS.items():
        assert list(inspect.signature(getattr(study, verb)).parameters) == params
    config = study.Config
    assert issubclass(config, StudyConfig) and config.__dataclass_params__.frozen
    fields = {f.name: f for f in dataclasses.fields(config)}
    assert {"seed", "scheduler", "workers", "progress"} <= set(fields)
    assert all(f.metadata["help"] for f in fields.values()), "every setting says what it is"
    assert set(config.QUICK) <= set(fields) and config.QUICK, "every study has a quick preset"
    quick = config.quick(seed=5)
    assert quick.seed == 5 and all(getattr(quick, k) == v for k, v in config.QUICK.items())
    with pytest.raises(dataclasses.FrozenInstanceError):
        quick.seed = 1  # type: ignore[misc]


def test_config_defaults_are_the_protocols_own() -> None:
    """The Configs are kept light for the command line, so their defaults are written out;
    here they must agree with the protocol and analysis functions they drive."""
    from teleoplab.studies.mimicry import metrics, protocol
    from teleoplab.studies.pick_and_place.protocol import design_study
    from teleoplab.studies.targeting import logs, trial
    from teleoplab.studies.targeting.protocol import plan_study

    mimicry, targeting = STUDIES["mimicry"].Config(), STUDIES["targeting"].Config()
    assert (mimicry.subjects, mimicry.vs_method) == (protocol.N_SUBJECTS, metrics.VS_METHOD)
    task = trial.TargetingConfig()
    assert (targeting.sets, targeting.targets_per_set) == (task.n_sets, task.targets_per_set)
    assert targeting.subjects == inspect.signature(plan_study).parameters["subjects"].default
    subject_from = dataclasses.fields(targeting)[-1]
    assert subject_from.metadata["choices"] == logs.SUBJECT_SOURCES
    pick = STUDIES["pick-and-place"].Config()
    assert pick.trials == inspect.signature(design_study).parameters["trials_per_block"].default


BAD_SETTINGS = [
    ("mimicry", {"subjects": 0}, "--subjects", "0", "subjects must be at least 1, got 0"),
    ("mimicry", {"vs_method": "spline"}, "--vs-method", "spline",
     "vs_method must be one of refined, segments; got 'spline'"),
    ("targeting", {"subject_from": "nobody"}, "--subject-from", "nobody",
     "subject_from must be one of metadata, folder; got 'nobody'"),
    ("targeting", {"workers": -1}, "--workers", "-1", "workers must be at least 0, got -1"),
    ("pick-and-place", {"conditions": "none,G"}, "--conditions", "none,G",
     "condition list is not the full 2x2x2 design"),
    ("pick-and-place", {"subjects": 1}, "--subjects", "1", "subjects must be at least 2, got 1"),
    # options too small for the trims they must survive (every subject would fail later)
    ("targeting", {"calibration_loops": 1}, "--calibration-loops", "1",
     "every recording would be refused; use at least 3"),
    ("targeting", {"calibration_loops": 2}, "--calibration-loops", "2", "use at least 3"),
    ("mimicry", {"loops": 2}, "--loops", "2", "loop(s) of ch2/1 last 25.5 s"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "python", "option", "value", "message"), BAD_SETTINGS)
def test_a_bad_setting_gives_the_same_error_from_python_and_the_command_line(
    tmp_path: Path, name: str, python: dict[str, Any], option: str, value: str, message: str
) -> None:
    from teleoplab.cli import app

    with pytest.raises(ConfigError) as raised:
        STUDIES[name].Config(**python)
    assert message in str(raised.value)
    result = CliRunner().invoke(app, ["study", name, "--out", str(tmp_path), option, value])
    assert result.exit_code == 2
    assert result.stderr == f"error: {raised.value}\n"  # the same text, and nothing else
    assert "Traceback" not in result.output and not list(tmp_path.iterdir())


def test_the_command_line_lists_exactly_the_registered_studies() -> None:
    from teleoplab.cli import app

    groups = {g.name: g.typer_instance for g in app.registered_groups}
    commands = [c.name for c in groups["study"].registered_commands]  # type: ignore[union-attr]
    assert commands == list(STUDIES)
    listing = CliRunner().invoke(app, ["study", "--help"], env={"COLUMNS": "200"}).output
    assert all(f" {name} " in listing for name in STUDIES)


def test_options_come_from_the_config_fields() -> None:
    from teleoplab.cli import app

    help_text = (
        CliRunner().invoke(app, ["study", "targeting", "--help"], env={"COLUMNS": "200"}).output
    )
    for option in (
        "--out",
        "--quick",
        "--logs",
        "--overwrite",
        "--seed",
        "--scheduler",
        "--workers",
        "--targets-per-set",
        "--subject-from",
        "--refuse-incomplete",
    ):
        assert option in help_text  # fmt: skip
    assert "Bounds: at least 1." in help_text and "[default: 40; --quick: 12]" in help_text
    assert "--progress" not in help_text  # cli=False settings stay out


# -- a plug-in study, found through the entry-point group ----------------------------------------


@dataclass(frozen=True)
class CountConfig(StudyConfig):
    QUICK: ClassVar[dict[str, Any]] = {"subjects": 1}

    subjects: int = setting(3, "People.", low=1, high=5)
    loud: bool = setting(False, "Shout.")


@dataclass
class CountResults:
    values: dict[str, int]

    def to_json(self) -> dict[str, Any]:
        return {"values": self.values}

    def describe(self) -> list[str]:
        return [f"{len(self.values)} logs, total {sum(self.values.values())}"]


class CountStudy(Study[CountConfig, CountResults]):
    """Writes one number per subject and adds them up."""

    name = "count"
    summary = "A plug-in study that counts."
    Config = CountConfig
    logs_help = "folders of S*.txt"

    def run(self, config: CountConfig, out_dir: Path) -> Path:
        logs = Path(out_dir) / "logs"
        logs.mkdir(parents=True, exist_ok=True)
        for i in range(config.subjects):
            (logs / f"S{i}.txt").write_text(str(config.seed + i))
        return logs

    def analyze(self, logs: Path | Sequence[Path], config: CountConfig) -> CountResults:
        files = [f for d in log_paths(logs) for f in sorted(d.glob("S*.txt"))]
        return CountResults({f.stem: int(f.read_text()) for f in files})

    def report(self, results: CountResults, out_dir: Path) -> list[Path]:
        path = Path(out_dir) / "results.json"
        path.write_text(json.dumps(results.to_json()))
        return [path]


COUNT = CountStudy()


def _entry_points(*values: str) -> Any:
    group = "teleoplab.studies"
    return lambda **_: [EntryPoint(f"p{i}", v, group) for i, v in enumerate(values)]


def test_a_plug_in_joins_the_registry_and_a_broken_one_is_left_out_with_the_reason(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    here = __name__
    monkeypatch.setattr(
        "teleoplab.studies.registry.entry_points",
        _entry_points(f"{here}:COUNT", f"{here}:CountConfig", "no_such_module:STUDY"),
    )
    with pytest.warns(UserWarning) as warned:
        found = load_studies()
    assert list(found) == [*STUDIES, "count"] and found["count"] is COUNT
    reasons = " | ".join(str(w.message) for w in warned)
    assert "not a teleoplab Study" in reasons and "failed to load" in reasons


@pytest.fixture
def count_app(monkeypatch: pytest.MonkeyPatch) -> typer.Typer:
    """``teleoplab`` with the plug-in registered (the command line built afresh)."""
    from teleoplab.cli import study as study_cli

    monkeypatch.setattr(studies_pkg, "_studies", {**STUDIES, "count": COUNT})
    app = typer.Typer()
    app.callback()(lambda: None)
    study_cli.register(app)
    return app


def _invoke(app: typer.Typer, *args: str | Path) -> Any:
    return CliRunner().invoke(app, ["study", *map(str, args)], env={"COLUMNS": "200"})


def test_a_plug_in_gets_a_command_with_its_options(count_app: typer.Typer, tmp_path: Path):
    assert "count" in _invoke(count_app, "--help").output
    assert "--loud" in _invoke(count_app, "count", "--help").output
    result = _invoke(count_app, "count", "--out", tmp_path / "a", "--seed", "10")
    assert result.exit_code == 0, result.output
    assert "3 logs, total 33" in result.output
    assert json.loads((tmp_path / "a" / "results.json").read_text())["values"]["S2"] == 12
    quick = _invoke(count_app, "count", "--quick", "--out", tmp_path / "b")
    assert "1 logs, total 0" in quick.output  # the preset
    both = _invoke(count_app, "count", "--quick", "--subjects", "2", "--out", tmp_path / "c")
    assert "2 logs" in both.output  # an option given overrides the preset
    bounded = _invoke(count_app, "count", "--subjects", "6", "--out", tmp_path / "d")
    assert bounded.exit_code == 2 and "subjects must be at most 5, got 6" in bounded.output


def test_nothing_is_written_over_silently(count_app: typer.Typer, tmp_path: Path) -> None:
    out = tmp_path / "study"
    assert _invoke(count_app, "count", "--out", out).exit_code == 0
    again = _invoke(count_app, "count", "--out", out)
    held = "(ablation.json, logs, results.json)"  # a run also records its ablation
    assert again.exit_code == 2 and f"{out} is not empty {held}" in again.output
    analyzed = _invoke(count_app, "count", "--logs", out / "logs", "--out", out)
    assert analyzed.exit_code == 2 and "already holds a study's results" in analyzed.output
    moved = _invoke(count_app, "count", "--logs", out / "logs", "--out", tmp_path / "other")
    assert moved.exit_code == 0 and "3 logs" in moved.output
    redo = _invoke(count_app, "count", "--seed", "1", "--overwrite", "--out", out)
    assert redo.exit_code == 0 and "total 6" in redo.output
    (tmp_path / "file").write_text("x")
    assert "is a file" in _invoke(count_app, "count", "--out", tmp_path / "file").output


# -- every study's --quick, and --logs giving the same numbers -----------------------------------


# The targeting study's run and its --logs re-read (byte-equal results.json, nothing run) are
# tests/studies/targeting/test_logs.py's, on the package's one short study (its --quick preset
# with four targets a set), which the targeting tests share instead of simulating it again.
@pytest.mark.slow
@pytest.mark.parametrize("name", ["mimicry", "pick-and-place"])
def test_quick_runs_each_study_and_its_logs_give_the_same_results(
    tmp_path: Path, name: str
) -> None:
    from teleoplab.cli import app

    out, again = tmp_path / "run", tmp_path / "again"
    # the default executor, as a person runs it: one process per subject up to one per core
    # (the subjects' logs do not depend on where they ran: tests/studies/mimicry/test_study.py)
    run = CliRunner().invoke(app, ["study", name, "--quick", "--out", str(out)])
    assert run.exit_code == 0, run.output
    logs = {"mimicry": "recordings", "pick-and-place": "logs"}[name]
    reread = CliRunner().invoke(
        app, ["study", name, "--logs", str(out / logs), "--out", str(again)]
    )
    assert reread.exit_code == 0, reread.output
    assert (again / "results.json").read_bytes() == (out / "results.json").read_bytes()
    assert not list(again.rglob("*.mcap")), "--logs analyzes; it runs nothing"
