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
    from teleoplab.mapping import MODELS

    fits = {k: v for k, v in errors.items() if "mapping_error_m" in k}
    assert len(fits) == len(MODELS)
    # the model that generated the data, or the nonparametric warp that can follow it,
    # predicts the unseen recording best; the rigid ones cannot
    best = min(fits, key=fits.get)
    assert best.split()[0] in ("variable-similarity", "warp")
    assert (
        fits["variable-similarity held-out mapping_error_m (2.5)"]
        < fits["affine held-out mapping_error_m (2.5)"]
    )
    compared = [k for k in section.numbers if k.startswith("compare test 4")]
    assert len(compared) == len(MODELS)
