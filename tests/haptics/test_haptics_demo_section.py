"""The haptics demo section runs, writes its four figures and meets the pipeline targets."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplab.demo import haptics


@pytest.mark.slow
def test_demo_section_writes_figures_and_numbers(tmp_path: Path) -> None:
    section = haptics.run(tmp_path, quick=True, seed=0)
    assert section.error is None
    assert len(section.figures) == 4
    for fig in section.figures:
        assert Path(fig.path).exists() and fig.caption
    n = section.numbers
    assert n["sub-band latency_ms (target <= 5)"] <= 5.0
    assert n["sub-band transient energy kept_pct (target >= 80)"] >= 80.0
    assert n["grasp: time high gain on_s"] > 0.5  # the gain went high on the object
    assert (
        n["deformable object: felt/robot force, scheduling"]
        > 10 * n["deformable object: felt/robot force, switching"]
    )
