"""The mappings demo section runs and reports the 3.5 comparison and the four fits."""

from __future__ import annotations

import pytest

from teleoplab.demo import mappings


@pytest.mark.slow
def test_demo_section_writes_figures_and_numbers(tmp_path) -> None:
    section = mappings.run(tmp_path, quick=True, seed=0)
    assert section.error is None
    assert len(section.figures) >= 3
    for fig in section.figures:
        assert (tmp_path / fig.path.split("/")[-1]).exists()
        assert fig.caption
    errors = {k: v for k, v in section.numbers.items() if "held-out" in k}
    assert len(errors) == 4
    # the model that generated the data predicts the unseen recording best
    assert min(errors, key=errors.get) == "variable-similarity held-out mapping_error_m (2.5)"
