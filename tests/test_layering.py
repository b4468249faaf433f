"""The one-way dependencies of docs/architecture.md, checked on every import in the source.

The layers are read from the fenced ``layers`` block of ``docs/architecture.md`` (one layer a
line, lowest first, packages separated by spaces), so the doc and this test cannot disagree. A
module may import its own package and any package of a lower layer; an import of a package in
its own layer or above (an arrow back up) fails, with the file and line. Imports inside
functions and under ``TYPE_CHECKING`` count too: a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "teleoplab"
DOC = ROOT / "docs" / "architecture.md"


def layers_from_doc() -> list[list[str]]:
    """The layers, lowest first, as the architecture doc lists them."""
    match = re.search(r"```layers\n(.*?)\n```", DOC.read_text(), re.S)
    assert match, f"{DOC} has no ```layers block"
    return [line.split() for line in match.group(1).splitlines() if line.strip()]


def layer_of() -> dict[str, int]:
    return {pkg: i for i, row in enumerate(layers_from_doc()) for pkg in row}


def package_of(path: Path) -> str:
    """``teleoplab/<package>/...`` -> ``package``; a top-level module is its own package."""
    rel = path.relative_to(SRC)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def is_module(name: str) -> bool:
    """A teleoplab subpackage or module (not a name such as ``__version__``)."""
    return (SRC / name).is_dir() or (SRC / f"{name}.py").is_file()


def imported_packages(path: Path) -> list[tuple[int, str]]:
    """(line, teleoplab package) for every import of a teleoplab module in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
            if node.module == "teleoplab":  # from teleoplab import mapping, __version__
                names = [f"teleoplab.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "teleoplab" and len(parts) > 1 and is_module(parts[1]):
                found.append((node.lineno, parts[1]))
    return found


def test_every_package_has_a_layer():
    known = layer_of()
    packages = {package_of(p) for p in SRC.rglob("*.py")} - {"__init__"}
    missing = sorted(packages - set(known))
    assert not missing, f"give these a layer in docs/architecture.md: {missing}"


def test_no_import_points_up_or_sideways():
    known = layer_of()
    wrong = []
    for path in sorted(SRC.rglob("*.py")):
        here = package_of(path)
        if here == "__init__":
            continue
        for line, there in imported_packages(path):
            if there != here and known.get(there, 99) >= known[here]:
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {here} imports {there}")
    assert not wrong, "arrows back up (docs/architecture.md):\n" + "\n".join(wrong)


def test_only_sim_imports_mujoco():
    users = [
        str(p.relative_to(ROOT))
        for p in SRC.rglob("*.py")
        if package_of(p) != "sim" and re.search(r"^\s*(import|from) mujoco\b", p.read_text(), re.M)
    ]
    assert not users, f"mujoco outside teleoplab.sim: {users}"


@pytest.mark.parametrize(
    ("source", "ok"),
    [
        ("from teleoplab.studies import STUDIES\n", False),  # runtime importing a study
        ("from teleoplab.errors import InputError\n", True),
        ("def f():\n    import teleoplab.console\n", False),  # a lazy import still counts
        ("from teleoplab import analysis\n", False),  # same layer as runtime: sideways
    ],
)
def test_the_checker_sees_arrows_up(tmp_path, source, ok):
    """The checker itself: an upward import in a runtime module is caught, a downward is not."""
    module = tmp_path / "m.py"
    module.write_text(source)
    known = layer_of()
    bad = [p for _, p in imported_packages(module) if known.get(p, 99) >= known["runtime"]]
    assert (not bad) == ok
