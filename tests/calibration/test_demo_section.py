"""The calibration demo section runs the chain on a simulated person and says what it found."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplab.demo import calibration


@pytest.mark.slow
def test_demo_section_writes_its_figures_and_a_verdict(tmp_path: Path) -> None:
    section = calibration.run(tmp_path, quick=True, seed=0)
    assert section.error is None
    assert len(section.figures) == 3
    for fig in section.figures:
        assert (tmp_path / fig.path).is_file() and fig.caption
    assert (tmp_path / "calibration" / "report.txt").read_text().count("lag:") == 6
    assert str(section.numbers["verdict"]).startswith(("GO:", "NO-GO:"))
