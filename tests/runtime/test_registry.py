"""The registry is the one list of backends: the built-in table and pyproject's entry points
agree, every spec matches its constructor, a lab's plug-in is found, listed by ``teleoplab
run --help``, run and checked without a line of teleoplab code, and a session's
configuration refuses the same mistakes with the same words from Python and the CLI."""

from __future__ import annotations

import inspect
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.errors import ConfigError
from teleoplab.io.sessionlog import read_session
from teleoplab.runtime import registry
from teleoplab.runtime.backend_spec import BackendSpec, Option, parse_assignments
from teleoplab.runtime.devices import DEVICE_KINDS, HandSample, HandTracker
from teleoplab.runtime.registry import (
    BUILTIN,
    ENTRY_POINT_GROUP,
    BackendContext,
    backend_factory,
    backend_names,
    backend_spec,
    create_device,
    register_backend,
)
from teleoplab.runtime.session import SessionConfig

ROOT = Path(__file__).parents[2]
runner = CliRunner()

PLUGIN = '''
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.devices import HandSample, HandTracker


class StillHand(HandTracker):
    """A hand held still."""

    SPEC = BackendSpec(
        "a hand held still where the lab puts it (the lab's own plug-in)",
        options=(Option("x_m", float, 0.1, "where the hand is held, x", "m", ge=-1.0, le=1.0),),
        deterministic=True,
    )
    dims = 2

    def __init__(self, context, *, x_m=0.1):
        super().__init__()
        self.x_m = x_m

    def read(self, now_s):
        self._require_connected()
        return HandSample(now_s, self.x_m, 0.4)
'''


@pytest.fixture
def lab_plugin(tmp_path: Path) -> Path:
    """A package installed the way pip installs one: a module and its dist-info, declaring a
    ``tracker.still`` entry point of the ``teleoplab.backends`` group."""
    (tmp_path / "lab_plugin.py").write_text(PLUGIN)
    info = tmp_path / "lab_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: lab-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        f"[{ENTRY_POINT_GROUP}]\ntracker.still = lab_plugin:StillHand\n"
    )
    return tmp_path


def test_pyproject_declares_the_builtin_table_as_entry_points():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["entry-points"][ENTRY_POINT_GROUP] == BUILTIN


@pytest.mark.parametrize("key", sorted(BUILTIN))
def test_every_builtin_spec_matches_its_constructor(key: str):
    """Each option is a keyword-only argument with the same default, and nothing else is
    (python-control's meta-test: no undocumented or unchecked keyword)."""
    kind, name = key.split(".")
    cls, spec = backend_factory(kind, name), backend_spec(kind, name)
    assert spec.checked and spec.summary and "\n" not in spec.summary
    params = inspect.signature(cls).parameters.values()
    keywords = {p.name: p.default for p in params if p.kind is p.KEYWORD_ONLY}
    assert keywords == spec.defaults(), key
    for option in spec.options:
        assert option.help, (key, option.name)
        if re.search(r"_(m|s|hz|rad_s|n_per_m|ns_per_m)$", option.name):
            assert option.unit, f"{key}: {option.name} carries a unit; say it in unit="


def test_listing_the_backends_imports_no_physics():
    """``teleoplab run --help`` reads every spec without MuJoCo or numba (the scene object's
    choices are named in the spec; they are the simulator's objects)."""
    from teleoplab.runtime.backends.grasp_station import OBJECT_OPTION
    from teleoplab.sim.objects import OBJECTS

    assert OBJECT_OPTION.choices == tuple(OBJECTS)
    code = (
        "import sys\n"
        "from teleoplab.cli import app\n"
        "try:\n"
        "    app(['run', '--help'], standalone_mode=False)\n"
        "finally:\n"
        "    print(sorted({m.split('.')[0] for m in sys.modules} & {'mujoco', 'numba'}))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"


def test_options_are_checked_and_parsed_by_their_spec():
    pair = Option("centre_m", float, (0.0, 0.0), "a point", "m", length=2)
    assert pair.parse("0.1, 0.2", "x") == (0.1, 0.2)
    with pytest.raises(ConfigError, match="must have 2 values"):
        pair.check((0.1,), "the test")
    with pytest.raises(ConfigError, match="must be 2 values, each a number"):
        pair.check(("a", "b"), "the test")
    channel = Option("z", int, None, "a channel", ge=0)
    assert channel.parse("none", "x") is None and channel.parse("3", "x") == 3
    with pytest.raises(ConfigError, match="must be >= 0, got -1"):
        channel.check(-1, "the test")
    with pytest.raises(ConfigError, match="must be an integer, got True"):
        channel.check(True, "the test")  # a bool is no number
    flag = Option("on", bool, False, "a switch")
    assert flag.parse("yes", "x") is True and flag.parse("0", "x") is False
    with pytest.raises(ConfigError, match="finite"):
        Option("k", float, 1.0, "gain").check(float("nan"), "the test")
    settings = Option("pinch", dict, None, "settings")
    assert settings.parse('{"closed_m": 0.05}', "x") == {"closed_m": 0.05}
    with pytest.raises(ConfigError, match="JSON object"):
        settings.parse("closed", "x")
    with pytest.raises(ConfigError, match="names an option twice"):
        BackendSpec("twice", options=(flag, flag))


def test_command_line_options_go_to_every_backend_that_takes_them():
    specs = {k: backend_spec(k, n) for k, n in [("robot", "cartesian"), ("gripper", "sim")]}
    parsed = parse_assignments(["object_name=cup", "gripper.grasp_height_m=0.02"], specs)
    assert parsed == {
        "robot": {"object_name": "cup"},
        "gripper": {"object_name": "cup", "grasp_height_m": 0.02},
    }
    unknown = parse_assignments(["gripper.height=2"], specs)  # left for the session to refuse
    assert unknown == {"gripper": {"height": "2"}}


def test_a_backend_without_a_spec_is_listed_by_its_docstring_and_passed_its_options():
    def still(context: BackendContext, **options: object) -> HandTracker:
        """A function that builds a tracker, with no spec."""

        class Still(HandTracker):
            def read(self, now_s: float) -> HandSample | None:
                return HandSample(now_s, float(options["x_m"]), 0.4)  # type: ignore[arg-type]

        return Still()

    register_backend("tracker", "undeclared", still)
    spec = backend_spec("tracker", "undeclared")
    assert spec.summary == "A function that builds a tracker, with no spec." and not spec.checked
    device = create_device("tracker", "undeclared", BackendContext(), x_m=0.3)
    assert device.read(0.0).x_m == 0.3  # type: ignore[union-attr]
    assert "undeclared" in backend_names("tracker")
    assert "undeclared" not in backend_names("tracker", declared_only=True)


def test_an_installed_plug_in_is_declared_and_passes_the_conformance_suite(
    lab_plugin: Path, monkeypatch: pytest.MonkeyPatch
):
    """Installing a package is all it takes: the registry finds its entry point and the
    conformance suite's parametrisation includes it."""
    from .conformance import Rig, check_commands, check_lifecycle, check_readings
    from .test_device_conformance import declared_backends

    monkeypatch.syspath_prepend(str(lab_plugin))
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    monkeypatch.setattr(registry, "_entry_points_loaded", False)
    assert "still" in backend_names("tracker", declared_only=True)
    assert "tracker.still" in {p.id for p in declared_backends()}  # type: ignore[attr-defined]
    from teleoplab.runtime.clock import SimClock

    def make(seed: int) -> HandTracker:
        return create_device("tracker", "still", BackendContext(seed=seed), x_m=0.2)

    for check in (check_lifecycle, check_readings, check_commands):
        check(Rig("tracker", make, SimClock))
    with pytest.raises(
        ConfigError, match=r"the still hand tracker: option x_m must be >= -1 and <= 1, got 2.0"
    ):
        SessionConfig(tracker="still", options={"tracker": {"x_m": 2.0}})


@pytest.mark.slow  # two `teleoplab run` subprocesses (5-12 s)
def test_a_plug_in_appears_in_run_help_and_runs(lab_plugin: Path, tmp_path: Path):
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), str(lab_plugin)]),
        "COLUMNS": "200",
        "MPLBACKEND": "Agg",
    }
    run = [sys.executable, "-m", "teleoplab", "run"]
    shown = subprocess.run([*run, "--help"], env=env, capture_output=True, text=True, check=True)
    help_text = " ".join(shown.stdout.split())
    assert "still: a hand held still where the lab puts it (the lab's own plug-in)" in help_text
    assert "x_m=FLOAT where the hand is held, x ([m]; >= -1 and <= 1; default 0.1)" in help_text
    for kind in DEVICE_KINDS:  # the built-in ones are listed too, by kind
        for name in backend_names(kind, declared_only=True):
            assert f"{name}: {backend_spec(kind, name).summary}" in help_text
    log = tmp_path / "still.mcap"
    args = ["--tracker", "still", "-o", "tracker.x_m=0.12", "--gripper", "none", "--haptic"]
    args += ["none", "--duration", "0.2", "--log", str(log)]
    done = subprocess.run([*run, *args], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    s = read_session(log)
    assert set(s.streams["hand"].column("x_m")) == {0.12}
    assert s.metadata["configuration"]["options"] == {"tracker": {"x_m": 0.12}}


BAD = [
    ({"robot": "arm"}, ["--robot", "arm"]),
    ({"gripper": "none", "haptic": "vibrator"}, ["--gripper", "none", "--haptic", "vibrator"]),
    ({"options": {"tracker": {"rate": 3}}}, ["-o", "tracker.rate=3"]),
    ({"options": {"tracker": {"rate_hz": -1.0}}}, ["-o", "tracker.rate_hz=-1"]),
    ({"options": {"robot": {"engine": "ode"}}}, ["-o", "robot.engine=ode"]),
    ({"options": {"gripper": {"object_name": "cup"}}, "gripper": "none"},
     ["--gripper", "none", "-o", "gripper.object_name=cup"]),
    ({"tracker": "lsl", "clock": "sim"}, ["--tracker", "lsl", "--clock", "sim"]),
    ({"clock": "lunar"}, ["--clock", "lunar"]),
    ({"duration_s": 0.0}, ["--duration", "0"]),
    ({"modalities": ("grip", "smell")}, ["--haptics", "grip,smell"]),
    ({"rt_priority": 120}, ["--rt-priority", "120"]),
]  # fmt: skip


@pytest.mark.parametrize(("kwargs", "args"), BAD, ids=[" ".join(a) for _, a in BAD])
def test_a_bad_configuration_says_the_same_from_python_and_the_cli(
    kwargs: dict[str, object], args: list[str], tmp_path: Path
):
    with pytest.raises(ConfigError) as refused:
        SessionConfig(**kwargs)  # type: ignore[arg-type]
    message = str(refused.value)
    log = tmp_path / "x.mcap"
    result = runner.invoke(app, ["run", "--log", str(log), *args])
    assert result.exit_code == 2, result.output
    assert f"error: {message}" in result.output
    assert "Traceback" not in result.output and not log.exists()
