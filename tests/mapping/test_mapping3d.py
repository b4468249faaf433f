"""The four models in 3-D (6.2): one contract with the planar ones, fits that recover what
they were given, the planar case, the geometry, the file format and the command line."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from typer.testing import CliRunner

from teleoplab.cli import app
from teleoplab.errors import FileFormatError, FitError, InputError, NotFittedError
from teleoplab.io.csv_xy import read_xy_csv, write_xy_csv
from teleoplab.mapping import (
    MODELS_3D,
    Affine3D,
    Similarity3D,
    Similarity3DParams,
    VariableSimilarity,
    VariableSimilarity3D,
    VariableSimilarity3DParams,
    load_mapping,
    make_model,
    population_mapping,
    save_mapping,
    vs3_field,
)
from teleoplab.mapping.geometry3d import analyze3d, check_folds_3d
from teleoplab.mapping.procrustes import fit_similarity
from teleoplab.mapping.serialization import mapping_from_dict
from teleoplab.mapping.synthetic import synthetic_recordings

ARMS = {"arm_lengths_m": (0.65, 0.9)}


def _true_vs3() -> VariableSimilarity3D:
    """A 3-D field: Table 3.1's planar field plus z slopes, tilts and a vertical offset."""
    p = np.array(VariableSimilarity3DParams.from_planar(population_mapping().params_).as_vector())
    p[[2, 6, 7, 8, 14, 19, 24, 26, 27]] += [0.2, 0.3, 0.05, 0.1, 0.1, -0.05, 0.1, 0.9, 0.02]
    return VariableSimilarity3D.from_params(VariableSimilarity3DParams.from_vector(p))


def _known(name: str):
    """A fitted 3-D model of each kind with known numbers."""
    if name == "variable-similarity":
        return _true_vs3()
    if name == "similarity":
        return Similarity3D.from_params(Similarity3DParams(1.4, 0.1, -0.2, 0.3, 0.1, 0.2, -0.05))
    rng = np.random.default_rng(4)
    h = rng.uniform(-0.3, 0.3, (200, 3))
    r = h @ np.array([[1.2, 0.1, 0.0], [-0.1, 1.1, 0.2], [0.05, 0.0, 0.9]]).T + 0.1
    return make_model(name, 3).fit(h, r, **(ARMS if name == "cartesian" else {}))


@pytest.fixture(params=sorted(MODELS_3D))
def name3(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture(scope="module")
def recording3():
    return synthetic_recordings(_true_vs3(), n_recordings=2, duration_s=20, seed=3)


# ----------------------------------------------------------------------------- the contract
def test_contract_in_3d(name3: str, recording3, tmp_path: Path) -> None:
    model = make_model(name3, 3)
    assert model.dims == 3
    with pytest.raises(NotFittedError):
        model.transform([0.1, 0.3, 0.0])
    kwargs = {**(ARMS if name3 == "cartesian" else {})}
    if name3 == "variable-similarity":
        kwargs["recording_ids"] = recording3.recording_ids
    assert model.fit(recording3.human_xy_m, recording3.robot_xy_m, **kwargs) is model
    assert model.params_.frame == "shoulder"
    assert set(model.params_.units()) == set(model.params_.numbers())
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.params_.frame = "other"  # type: ignore[misc]
    with pytest.raises(InputError, match=r"expected shape \(n, 3\)"):
        model.transform(np.zeros((4, 2)))
    with pytest.raises(InputError, match="non-finite"):
        model.transform_point(0.1, float("nan"), 0.0)
    path = save_mapping(tmp_path / "m.json", model)
    doc = json.loads(path.read_text())
    assert (doc["version"], doc["dims"]) == (2, 3)
    loaded = load_mapping(path, dims=3)
    assert np.array_equal(
        loaded.transform(recording3.human_xy_m), model.transform(recording3.human_xy_m)
    )
    with pytest.raises(FileFormatError, match=r"a 3-D .* mapping, but a planar"):
        load_mapping(path)


def test_one_point_and_array_paths_agree(name3: str) -> None:
    model = _known(name3)
    pts = np.random.default_rng(1).uniform([-0.5, 0.0, -0.3], [0.5, 0.6, 0.3], size=(30, 3))
    batch = model.transform(pts)
    for p, expected in zip(pts, batch, strict=True):
        np.testing.assert_allclose(model.transform(p), expected, rtol=0, atol=1e-14)
        np.testing.assert_allclose(model.transform_point(*p), expected, rtol=0, atol=1e-14)
    assert model.transform((0.1, 0.2, 0.0)).shape == (3,)


def test_jacobian_matches_finite_differences(name3: str) -> None:
    model = _known(name3)
    pts = np.random.default_rng(2).uniform([-0.5, 0.0, -0.3], [0.5, 0.6, 0.3], size=(20, 3))
    h = 1e-6
    numeric = np.stack(
        [
            (model.transform(pts + h * e) - model.transform(pts - h * e)) / (2 * h)
            for e in np.eye(3)
        ],
        axis=2,
    )
    np.testing.assert_allclose(model.jacobian(pts), numeric, atol=1e-8)
    assert model.jacobian(pts[0]).shape == (3, 3)


def test_rotation_derivative_matches_finite_differences() -> None:
    rng = np.random.default_rng(5)
    r = rng.normal(0, 0.6, (40, 3))
    r[:3] = [[0, 0, 0], [1e-9, 0, 0], [0, 2e-4, 0]]  # θ = 0 and either side of the series
    x = rng.normal(0, 0.3, (40, 3))
    _w, D = vs3_field.d_rotate(r.T, x.T)
    h = 1e-6
    turn = Rotation.from_rotvec
    numeric = np.stack(
        [(turn(r + h * e).apply(x) - turn(r - h * e).apply(x)) / (2 * h) for e in np.eye(3)],
        axis=2,
    )
    np.testing.assert_allclose(np.moveaxis(D, 2, 0), numeric, atol=1e-9)


# ----------------------------------------------------------------------------- the fits
def test_umeyama_rotation_is_scipy_kabsch_and_recovers_the_truth() -> None:
    rng = np.random.default_rng(6)
    h = rng.uniform(-0.3, 0.3, (300, 3))
    truth = Rotation.from_rotvec([0.2, -0.4, 0.7])
    r = 1.3 * truth.apply(h) + [0.1, 0.2, -0.1] + rng.normal(0, 0.01, h.shape)
    fit = fit_similarity(h, r, allow_reflection=False)
    # the least-squares rotation does not depend on the scale: Kabsch on the centred sets
    kabsch, _rssd = Rotation.align_vectors(r - r.mean(axis=0), h - h.mean(axis=0))
    np.testing.assert_allclose(fit.rotation, kabsch.as_matrix(), atol=1e-12)
    exact = fit_similarity(h, 1.3 * truth.apply(h) + 0.1, allow_reflection=False)
    np.testing.assert_allclose(exact.rotation, truth.as_matrix(), atol=1e-12)
    assert exact.scale == pytest.approx(1.3, abs=1e-12)


def test_each_model_recovers_itself_from_noise_free_data(name3: str) -> None:
    truth = _known(name3)
    rec = synthetic_recordings(truth, n_recordings=2, duration_s=20, noise_m=0.0, seed=7)
    kwargs = {"recording_ids": rec.recording_ids} if name3 == "variable-similarity" else {}
    kwargs.update(ARMS if name3 == "cartesian" else {})
    fitted = make_model(name3, 3).fit(rec.human_xy_m, rec.robot_xy_m, **kwargs)
    grid = np.random.default_rng(8).uniform([-0.3, 0.2, -0.1], [0.3, 0.5, 0.1], (200, 3))
    if name3 == "cartesian":  # its scale is the arm-length ratio, not fitted
        assert fitted.params_.scale == pytest.approx(0.9 / 0.65)
        return
    np.testing.assert_allclose(fitted.transform(grid), truth.transform(grid), atol=1e-7)


def test_refined_3d_fit_beats_the_segment_fit(recording3) -> None:
    truth = _true_vs3()
    h, r, ids = recording3.human_xy_m, recording3.robot_xy_m, recording3.recording_ids
    errors = {}
    for method in ("segments", "refined"):
        fit = VariableSimilarity3D(method).fit(h, r, recording_ids=ids)
        errors[method] = np.sqrt(((fit.transform(h) - truth.transform(h)) ** 2).sum(1).mean())
    assert errors["refined"] < 0.5e-3 < errors["segments"]


def test_a_planar_recording_fitted_in_3d_is_the_planar_fit() -> None:
    """2.4's models are the z = 0 case: fitted in 3-D to a recording in the plane they give the
    planar fit (noise-free exactly; with noise within a fraction of it, since a 3-D similarity
    may also tilt out of the plane to fit noise)."""
    for noise_m, atol_m in ((0.0, 1e-9), (0.005, 2e-4)):
        rec = synthetic_recordings(population_mapping(), n_recordings=2, duration_s=30,
                                   noise_m=noise_m, seed=9)  # fmt: skip
        h2, r2 = rec.human_xy_m, rec.robot_xy_m
        h3, r3 = (np.column_stack([a, np.zeros(len(a))]) for a in (h2, r2))
        for name in ("cartesian", "similarity", "variable-similarity"):
            kwargs = {"recording_ids": rec.recording_ids} if name == "variable-similarity" else {}
            kwargs.update(ARMS if name == "cartesian" else {})
            planar = make_model(name).fit(h2, r2, **kwargs)
            spatial = make_model(name, 3).fit(h3, r3, **kwargs)
            mapped = spatial.transform(h3)
            np.testing.assert_allclose(mapped[:, :2], planar.transform(h2), atol=atol_m)
            np.testing.assert_allclose(mapped[:, 2], 0.0, atol=atol_m)
    sim = make_model("similarity", 3).fit(h3, r3).params_
    planar_sim = make_model("similarity").fit(h2, r2).params_
    assert sim.rot_z_rad == pytest.approx(planar_sim.theta_rad, abs=1e-12)
    assert abs(sim.rot_x_rad) < 1e-12 and abs(sim.rot_y_rad) < 1e-12
    with pytest.raises(FitError, match="lies in a plane"):
        Affine3D().fit(h3, r3)  # strain across the plane is undetermined


def test_a_folding_3d_field_is_refused_unless_allowed(recording3) -> None:
    h = recording3.human_xy_m
    p = np.zeros(28)
    p[1], p[3] = -4.0, 1.0  # s = 1 - 4 y: turns inside out beyond y = 0.25 m
    folding = VariableSimilarity3D.from_params(VariableSimilarity3DParams.from_vector(p))
    r = folding.transform(h)
    with pytest.raises(FitError, match="folds"):
        VariableSimilarity3D().fit(h, r, recording_ids=recording3.recording_ids)
    fit = VariableSimilarity3D(allow_fold=True).fit(h, r, recording_ids=recording3.recording_ids)
    assert not check_folds_3d(fit, 0.6).bijective


# ----------------------------------------------------------------------------- the geometry
def test_geometry_of_a_similarity_and_of_the_planar_field() -> None:
    sim = _known("similarity")
    report = analyze3d(sim, 0.65)
    assert report.volume_scale == pytest.approx(1.4**3, rel=1e-12)
    assert report.bijective and report.jacobian_det_min == pytest.approx(1.4**3)
    angle = np.degrees(np.linalg.norm([0.1, -0.2, 0.3]))
    assert report.rotation_mean_deg == pytest.approx(angle, abs=1e-9)
    assert report.rotation_max_deg == pytest.approx(angle, abs=1e-9)
    lifted = VariableSimilarity3D.from_params(
        VariableSimilarity3DParams.from_planar(population_mapping().params_)
    )
    planar_J = population_mapping().jacobian(np.array([[0.1, 0.4], [-0.2, 0.3]]))
    J3 = lifted.jacobian(np.array([[0.1, 0.4, 0.0], [-0.2, 0.3, 0.0]]))
    np.testing.assert_allclose(J3[:, :2, :2], planar_J, atol=1e-12)


# ----------------------------------------------------------------------------- files and CLI
def test_old_planar_files_load_unchanged(tmp_path: Path) -> None:
    path = save_mapping(tmp_path / "p.json", population_mapping())
    doc = json.loads(path.read_text())
    assert doc["version"] == 1 and "dims" not in doc
    pts = np.array([[0.1, 0.4], [-0.2, 0.5]])
    assert np.array_equal(load_mapping(path).transform(pts), population_mapping().transform(pts))
    assert load_mapping(path, dims=None).dims == 2
    with pytest.raises(FileFormatError, match="'dims' needs mapping format version 2"):
        mapping_from_dict({**doc, "dims": 2})


def _run(*args: str):
    return CliRunner().invoke(app, ["mapping", *args])


@pytest.mark.slow  # a CLI run that fits
def test_cli_fits_applies_and_analyses_a_3d_mapping(recording3, tmp_path: Path) -> None:
    rec = recording3
    human = write_xy_csv(tmp_path / "h.csv", rec.t_s, rec.human_xy_m)
    robot = write_xy_csv(tmp_path / "r.csv", rec.t_s, rec.robot_xy_m)
    out = tmp_path / "m.json"
    result = _run("fit", "--model", "similarity", "--human", str(human), "--robot", str(robot),
                  "--out", str(out), "--json")  # fmt: skip
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["params"].keys() >= {"rot_x_rad", "offset_z_m"}
    mapped = tmp_path / "out.csv"
    result = _run("apply", "--mapping", str(out), "--in", str(human), "--out", str(mapped))
    assert result.exit_code == 0, result.output
    expected = load_mapping(out, dims=3).transform(rec.human_xy_m)
    np.testing.assert_array_equal(read_xy_csv(mapped).xy_m, expected)
    result = _run("analyze", "--mapping", str(out), "--arm-length", "0.65", "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["bijective"] is True
    planar = write_xy_csv(tmp_path / "p.csv", rec.t_s, rec.human_xy_m[:, :2])
    result = _run(
        "apply", "--mapping", str(out), "--in", str(planar), "--out", str(tmp_path / "x.csv")
    )
    assert result.exit_code == 2 and "mapping is 3-D" in result.output


def test_variable_similarity_3d_shares_the_planar_settings() -> None:
    assert VariableSimilarity3D().get_settings() == VariableSimilarity().get_settings()
    with pytest.raises(Exception, match="unknown method"):
        VariableSimilarity3D("spline")


def test_a_reflection_is_fitted_only_when_allowed() -> None:
    h = np.random.default_rng(10).uniform(-0.3, 0.3, (100, 3))
    mirrored = 1.1 * h * [1.0, -1.0, 1.0] + 0.2
    allowed = Similarity3D(allow_reflection=True).fit(h, mirrored)
    assert allowed.params_.reflection
    np.testing.assert_allclose(allowed.transform(h), mirrored, atol=1e-12)
    assert np.linalg.det(allowed.jacobian(h[0])) < 0
    assert not Similarity3D().fit(h, mirrored).params_.reflection
