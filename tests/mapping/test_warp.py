"""The thin-plate warp: tabulation error within its bound, cross-validated smoothing, and
bijectivity enforced by raising the smoothing."""

from __future__ import annotations

import numpy as np
import pytest
from mapping_cases import known_mapping
from typer.testing import CliRunner

from teleoplab.mapping import make_model, population_mapping
from teleoplab.mapping.bijectivity import check_bijective
from teleoplab.mapping.synthetic import synthetic_recordings
from teleoplab.mapping.warp import ThinPlateWarp
from teleoplab.mapping.warp_fit import SMOOTHING_GRID


def test_tabulated_warp_is_within_its_stated_error_bound(rng: np.random.Generator) -> None:
    warp = known_mapping("warp")
    assert isinstance(warp, ThinPlateWarp)
    grid = warp.grid()
    bound = grid.error_bound_m()
    assert 0 < bound < 5e-4  # a 1 cm grid: well under a millimetre on this field
    pts = rng.uniform([-0.3, 0.1], [0.3, 0.55], size=(3000, 2))
    gap = np.abs(warp.transform(pts) - warp.exact(pts)).max()
    assert gap <= bound
    nodes = np.column_stack([grid.x0_m + grid.step_m * np.arange(5), np.full(5, grid.y0_m)])
    np.testing.assert_allclose(warp.transform(nodes), warp.exact(nodes), atol=1e-12)


def test_fit_recovers_the_generating_field_and_picks_smoothing_by_cv() -> None:
    truth = population_mapping()
    rec = synthetic_recordings(truth, n_recordings=4, duration_s=60, noise_m=0.005, seed=11)
    warp = make_model("warp").fit(rec.human_xy_m, rec.robot_xy_m, recording_ids=rec.recording_ids)
    details = warp.details()
    assert details["smoothing_cv"] in SMOOTHING_GRID
    cv = details["cv_mse_m2"]
    assert min(cv.values()) == cv[f"{details['smoothing_cv']:.0e}"]
    on_data = rec.human_xy_m[::20]
    err = np.hypot(*(warp.transform(on_data) - truth.transform(on_data)).T)
    assert np.median(err) < 0.003  # 5 mm noise, averaged over half-second segments


class _Folding:
    """A field that folds: x_r = x + 0.08 sin(20 x) has dx_r/dx = 1 + 1.6 cos(20 x) < 0 in bands."""

    dims = 2

    def transform(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, float)
        return np.column_stack([xy[:, 0] + 0.08 * np.sin(20 * xy[:, 0]), xy[:, 1]])


def _folding_recording():
    return synthetic_recordings(_Folding(), n_recordings=4, duration_s=60, noise_m=0.001, seed=5)


def test_a_folding_field_is_smoothed_until_the_warp_is_one_to_one() -> None:
    rec = _folding_recording()
    folded = ThinPlateWarp(allow_fold=True).fit(
        rec.human_xy_m, rec.robot_xy_m, recording_ids=rec.recording_ids
    )
    assert folded.details()["folded_cells"] > 0  # the cross-validated spline does fold
    warp = ThinPlateWarp().fit(rec.human_xy_m, rec.robot_xy_m, recording_ids=rec.recording_ids)
    details = warp.details()
    assert details["raised_for_bijectivity"] >= 1
    assert details["folded_cells"] == 0
    assert details["smoothing"] > details["smoothing_cv"]
    radius = float(np.max(np.hypot(*rec.human_xy_m.T)))
    assert check_bijective(warp, radius, step_m=0.004).bijective


def test_cli_fit_says_whether_smoothing_was_raised(tmp_path) -> None:
    from teleoplab.cli import app
    from teleoplab.io.csv_xy import write_xy_csv

    rec = synthetic_recordings(population_mapping(), n_recordings=1, duration_s=60, seed=2)
    human = write_xy_csv(tmp_path / "h.csv", rec.t_s, rec.human_xy_m)
    robot = write_xy_csv(tmp_path / "r.csv", rec.t_s, rec.robot_xy_m)
    out = tmp_path / "w.json"
    result = CliRunner().invoke(app, ["mapping", "fit", "--model", "warp", "--human", str(human),
                                      "--robot", str(robot), "--out", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "bijective on the workspace" in result.output
    assert "centres_x_m" in result.output and out.exists()


def test_effective_numbers_lie_between_the_affine_map_and_one_per_centre() -> None:
    from teleoplab.mapping.warp_fit import effective_dof

    warp = known_mapping("warp")
    assert isinstance(warp, ThinPlateWarp)
    p = warp.params_
    centres = np.column_stack([p.centres_x_m, p.centres_y_m])
    assert 2 * 3 + 1 < warp.effective_params() < warp.n_fitted_params()
    assert effective_dof(centres, 1e6) == pytest.approx(3.0, abs=0.05)  # λ → ∞: affine
    assert effective_dof(centres, 1e-9) == pytest.approx(len(centres), rel=0.02)  # interpolates
