"""Each model recovers, from noisy synthetic data, the transform it was given."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space

from teleoplab.errors import ConfigError, FitError
from teleoplab.mapping import (
    Affine,
    AffineParams,
    CartesianScaling,
    Similarity,
    SimilarityParams,
    VariableSimilarity,
    load_mapping,
    population_mapping,
    save_mapping,
    vs_refine,
)
from teleoplab.mapping.fit_report import fit_with_report
from teleoplab.mapping.synthetic import synthetic_recordings
from teleoplab.mapping.vs3_refine import LinearGivenRotation3D
from teleoplab.mapping.vs3_segments import Features
from teleoplab.mapping.vs_field import jacobian_params
from teleoplab.mapping.vs_refine import (
    MAX_SCALE_PER_GAIN,
    ScaleBound,
    rms_distance_m,
)
from teleoplab.mapping.workspace import semicircle_grid

NOISE_M = 0.005  # white noise on the robot positions, per axis


def test_cartesian_scale_is_arm_ratio_and_offset_joins_means() -> None:
    rec = synthetic_recordings(
        Similarity.from_params(SimilarityParams(1.25, 0.0, 0.03, -0.02)),
        n_recordings=1,
        duration_s=30,
        noise_m=NOISE_M,
        seed=1,
    )
    model = CartesianScaling(human_arm_length_m=0.64, robot_arm_length_m=0.8)
    p = model.fit(rec.human_xy_m, rec.robot_xy_m).params_
    assert p.scale == pytest.approx(0.8 / 0.64, rel=1e-12)
    # the offset is mean(robot) - s mean(human): within 3 noise standard errors
    n = len(rec.human_xy_m)
    assert p.offset_x_m == pytest.approx(0.03, abs=3 * NOISE_M / np.sqrt(n))
    assert p.offset_y_m == pytest.approx(-0.02, abs=3 * NOISE_M / np.sqrt(n))


def test_cartesian_without_arm_lengths_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="arm lengths"):
        CartesianScaling().fit([[0, 0.1], [0.2, 0.3]], [[0, 0.1], [0.2, 0.3]])


def test_similarity_recovers_scale_rotation_offset() -> None:
    truth = SimilarityParams(1.3, np.deg2rad(12.0), 0.05, 0.08)
    rec = synthetic_recordings(
        Similarity.from_params(truth), n_recordings=1, duration_s=30, noise_m=NOISE_M, seed=2
    )
    p = Similarity().fit(rec.human_xy_m, rec.robot_xy_m).params_
    assert p.scale == pytest.approx(1.3, abs=0.005)
    assert np.rad2deg(p.theta_rad) == pytest.approx(12.0, abs=0.3)
    assert (p.offset_x_m, p.offset_y_m) == pytest.approx((0.05, 0.08), abs=0.002)
    assert not p.reflection


def _umeyama(h: np.ndarray, r: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Umeyama (1991), written out independently of teleoplab: scale, rotation, offset."""
    mh, mr = h.mean(0), r.mean(0)
    cov = (r - mr).T @ (h - mh) / len(h)
    U, D, Vt = np.linalg.svd(cov)
    S = np.diag([1.0, np.sign(np.linalg.det(U) * np.linalg.det(Vt))])
    R = U @ S @ Vt
    var_h = ((h - mh) ** 2).sum() / len(h)
    c = np.trace(np.diag(D) @ S) / var_h
    return c, R, mr - c * R @ mh


def test_similarity_agrees_with_independent_closed_forms(rng: np.random.Generator) -> None:
    h = rng.normal(size=(200, 2)) * 0.2
    r = h @ np.array([[0.9, -0.4], [0.3, 1.2]]).T + rng.normal(size=(200, 2)) * 0.05 + 0.1
    model = Similarity().fit(h, r)
    c, R, t = _umeyama(h, r)
    np.testing.assert_allclose(Similarity.matrix(model.params_), c * R, atol=1e-12)
    np.testing.assert_allclose([model.params_.offset_x_m, model.params_.offset_y_m], t, atol=1e-12)
    # the complex-number form: r ≈ a h + b with a = s e^{iθ}
    zh, zr = h @ [1, 1j], r @ [1, 1j]
    a = np.vdot(zh - zh.mean(), zr - zr.mean()) / np.vdot(zh - zh.mean(), zh - zh.mean())
    assert model.params_.scale == pytest.approx(abs(a), rel=1e-12)
    assert model.params_.theta_rad == pytest.approx(np.angle(a), abs=1e-12)


def test_reflection_only_when_asked(rng: np.random.Generator) -> None:
    h = rng.uniform(-0.3, 0.3, size=(300, 2)) + np.array([0, 0.4])
    mirrored = h * [-1.0, 1.0] * 1.1 + [0.02, 0.0]  # a mirror image, scaled
    proper = Similarity().fit(h, mirrored).params_
    assert not proper.reflection
    free = Similarity(allow_reflection=True).fit(h, mirrored)
    assert free.params_.reflection
    assert free.params_.scale == pytest.approx(1.1, rel=1e-9)
    np.testing.assert_allclose(free.transform(h), mirrored, atol=1e-12)


def test_affine_recovers_its_matrix_and_offset() -> None:
    truth = AffineParams(1.1, 0.2, -0.15, 1.3, 0.02, 0.06)
    rec = synthetic_recordings(
        Affine.from_params(truth), n_recordings=1, duration_s=30, noise_m=NOISE_M, seed=4
    )
    p = Affine().fit(rec.human_xy_m, rec.robot_xy_m).params_
    got = np.array([p.a, p.b, p.c, p.d, p.offset_x_m, p.offset_y_m])
    np.testing.assert_allclose(got, [1.1, 0.2, -0.15, 1.3, 0.02, 0.06], atol=0.01)


def test_affine_on_a_line_is_a_fit_error() -> None:
    t = np.linspace(0, 1, 50)
    line = np.column_stack([t * 0.3, t * 0.1 + 0.2])
    with pytest.raises(FitError, match="on a line"):
        Affine().fit(line, line * 1.2)


def _max_field_error_m(
    model: VariableSimilarity, truth: VariableSimilarity, radius_m: float
) -> float:
    grid, _ = semicircle_grid(radius_m, 0.02)
    return float(np.max(np.hypot(*(model.transform(grid) - truth.transform(grid)).T)))


def test_variable_similarity_recovers_the_twelve_parameter_field() -> None:
    truth = population_mapping()
    rec = synthetic_recordings(truth, n_recordings=4, duration_s=60, noise_m=NOISE_M, seed=5)
    model = VariableSimilarity().fit(
        rec.human_xy_m, rec.robot_xy_m, recording_ids=rec.recording_ids
    )
    # the field is recovered where the hand went (within 2 mm) ...
    err = np.hypot(*(model.transform(rec.human_xy_m) - truth.transform(rec.human_xy_m)).T)
    assert np.percentile(err, 99) < 0.002
    # ... and the twelve numbers, each within 4.5 of its standard errors. The planes of s and
    # of the γ slopes are nearly interchangeable when θ is small (c_s x ≈ a_gx x, b_gy y), so
    # some numbers are much less certain than the field; the covariance says by how much.
    got, want = np.array(model.params_.as_vector()), np.array(truth.params_.as_vector())
    J = jacobian_params(want, rec.human_xy_m)
    stderr = NOISE_M * np.sqrt(np.diag(np.linalg.inv(J.T @ J)))
    assert np.all(np.abs(got - want) < 4.5 * stderr), (got - want) / stderr
    assert model.refinement_.rms_m == pytest.approx(np.sqrt(2) * NOISE_M, rel=0.02)


def test_segment_method_is_the_dissertation_fit_and_refined_is_better() -> None:
    truth = population_mapping()
    rec = synthetic_recordings(truth, n_recordings=2, duration_s=60, noise_m=NOISE_M, seed=6)
    seg = VariableSimilarity(method="segments").fit(rec.human_xy_m, rec.robot_xy_m)
    ref = VariableSimilarity(method="refined").fit(rec.human_xy_m, rec.robot_xy_m)
    assert not hasattr(seg, "refinement_")
    assert ref.segment_params_ == seg.params_  # the refinement starts from the segment fit
    assert _max_field_error_m(ref, truth, 0.5) < _max_field_error_m(seg, truth, 0.5)


def test_variable_similarity_settings_are_validated() -> None:
    with pytest.raises(ConfigError, match="unknown method"):
        VariableSimilarity(method="magic")
    with pytest.raises(ConfigError, match="fewer than 3 samples"):
        VariableSimilarity(segment_s=0.01)
    with pytest.raises(ValueError, match="rate_hz"):
        VariableSimilarity(rate_hz=-1)


def test_segments_never_straddle_recordings() -> None:
    from teleoplab.mapping.vs_segments import segment_starts

    ids = np.repeat([0, 1, 2], [130, 70, 61])
    starts = segment_starts(len(ids), 60, ids)
    assert list(starts) == [0, 60, 130, 200]


def test_variable_projection_finds_the_twelve_parameter_optimum() -> None:
    from scipy.optimize import least_squares

    from teleoplab.mapping.vs_field import field
    from teleoplab.mapping.vs_refine import refine
    from teleoplab.mapping.vs_segments import fit_segments

    rec = synthetic_recordings(
        population_mapping(), n_recordings=1, duration_s=30, noise_m=NOISE_M, seed=8
    )
    h, r = rec.human_xy_m, rec.robot_xy_m
    start = fit_segments(h, r, 60)
    target = np.concatenate([r[:, 0], r[:, 1]])

    def residuals(p: np.ndarray) -> np.ndarray:
        f = field(p, h)
        return np.concatenate([f[:, 0], f[:, 1]]) - target

    direct = least_squares(
        residuals, start, jac=lambda p: jacobian_params(p, h), method="lm", xtol=1e-12
    )
    ours = refine(h, r, start)
    cost_direct = 0.5 * direct.fun @ direct.fun
    cost_ours = 0.5 * len(h) * ours.rms_m**2
    assert cost_ours <= cost_direct * (1 + 1e-9)
    np.testing.assert_allclose(field(ours.params, h), field(direct.x, h), atol=1e-5)


def _drifting(noise_m: float, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Table 3.1's field with a slow random-walk drift on the robot side (like felt-hand
    drift in mimicry, correlated over seconds) plus a little white noise."""
    rec = synthetic_recordings(population_mapping(), n_recordings=4, duration_s=60,
                               noise_m=noise_m, seed=seed)  # fmt: skip
    rng = np.random.default_rng(seed)
    kernel = np.ones(240) / 240  # 2 s moving average of a random walk: smooth drift
    walk = np.cumsum(rng.normal(0.0, 0.0005, size=rec.robot_xy_m.shape), axis=0)
    drift = np.column_stack([np.convolve(walk[:, k], kernel, mode="same") for k in range(2)])
    return rec.human_xy_m, rec.robot_xy_m + drift - drift.mean(axis=0), rec.recording_ids


def test_thinned_refinement_matches_the_full_data_fit_on_correlated_residuals() -> None:
    from teleoplab.mapping.vs_field import field
    from teleoplab.mapping.vs_refine import refine
    from teleoplab.mapping.vs_segments import fit_segments

    h, r, ids = _drifting(noise_m=0.0005, seed=11)
    start = fit_segments(h, r, 60, ids)
    full = refine(h, r, start)  # the reference: every sample, all the way
    thin = refine(h, r, start, max_step=12)
    assert thin.step == 12 and thin.inflation < 1.02  # drift: thinning kept
    gap = np.hypot(*(field(thin.params, h) - field(full.params, h)).T)
    assert gap.max() < 2e-4  # m: 0.2 mm where the hand went
    assert thin.rms_m <= full.rms_m * (1 + 1e-5)


def test_thinning_is_undone_for_white_noise() -> None:
    from teleoplab.mapping.vs_field import field
    from teleoplab.mapping.vs_refine import refine, thinning_inflation
    from teleoplab.mapping.vs_segments import fit_segments

    rec = synthetic_recordings(population_mapping(), n_recordings=2, duration_s=60,
                               noise_m=NOISE_M, seed=12)  # fmt: skip
    h, r = rec.human_xy_m, rec.robot_xy_m
    start = fit_segments(h, r, 60, rec.recording_ids)
    thin = refine(h, r, start, max_step=12)
    assert thin.step == 1 and thin.inflation > 5  # ~12 for white noise: refit on every sample
    full = refine(h, r, start)
    np.testing.assert_allclose(field(thin.params, h), field(full.params, h), atol=1e-6)
    white = np.random.default_rng(0).normal(size=(2, 20000))
    assert thinning_inflation(white, 12) == pytest.approx(12, rel=0.3)
    assert thinning_inflation(np.cumsum(white, axis=1), 12) < 1.01


def _walking_session() -> tuple[np.ndarray, np.ndarray, np.random.Generator]:
    """A curvature eq. 2.4.6 reaches only in its limit at infinity (``x + k x·x⊥``: the
    multiplier ``1 + i k x`` is affine in position) with 2 mm noise; unbounded, the
    refinement walked out to c_s = 146 with the offset slopes at ±120 (the targeting study's
    seed 845058081 wrote such a mapping, which its own reader refused)."""
    rng = np.random.default_rng(1)
    t = np.arange(0, 60, 1 / 120)
    hx = 0.15 * np.sin(2 * np.pi * t / 7.3) + 0.05 * np.sin(2 * np.pi * t / 2.1)
    hy = 0.45 + 0.12 * np.sin(2 * np.pi * t / 5.9 + 1) + 0.04 * np.sin(2 * np.pi * t / 1.7)
    human = np.column_stack([hx, hy])
    perp = np.column_stack([-human[:, 1], human[:, 0]])
    robot = human + 2.0 * human[:, :1] * perp + rng.normal(0, 0.002, human.shape)
    return human, robot, rng


def test_a_refinement_toward_the_limit_at_infinity_stops_at_the_scale_bound(tmp_path) -> None:
    """The scale at the motion's centre is bounded (vs_refine.ScaleBound), so the refinement
    converges to finite numbers the file accepts, within 3 % of the noise floor and far
    better than the segment-plane fit the guard used to fall back to (66 mm RMS)."""
    human, robot, rng = _walking_session()
    model, report = fit_with_report(
        "variable-similarity", human, robot, settings={"allow_fold": True}
    )
    assert isinstance(model, VariableSimilarity)
    assert report.methods["refined"].scale_at_bound and not report.methods["refined"].rejected
    fit = model.refinement_
    assert fit.converged and fit.scale_at_bound and fit.rejected == ""
    p = model.params_
    centre = human.mean(axis=0)
    s_centre = p.a_s_per_m * centre[0] + p.b_s_per_m * centre[1] + p.c_s
    limit = MAX_SCALE_PER_GAIN * ScaleBound.gain(human, robot)
    assert abs(s_centre) == pytest.approx(limit, rel=1e-9)
    refined = rms_distance_m(np.asarray(p.as_vector()), human, robot)
    segments = rms_distance_m(np.asarray(model.segment_params_.as_vector()), human, robot)
    floor = 0.002 * np.sqrt(2)  # RMS distance of the noise alone
    assert refined == pytest.approx(fit.rms_m, rel=1e-9)
    assert floor * 0.97 < refined < floor * 1.03 and refined < segments / 20
    path = tmp_path / "vs.json"
    save_mapping(path, model)
    assert load_mapping(path).params_ == model.params_
    # without the walk the bound is not reached and the refinement is kept as before
    plain = VariableSimilarity(allow_fold=True).fit(
        human, human + rng.normal(0, 0.002, human.shape)
    )
    assert not plain.refinement_.scale_at_bound and plain.refinement_.rejected == ""
    assert plain.params_ != plain.segment_params_


def test_refined_numbers_a_file_refuses_keep_the_segment_fit() -> None:
    """The guard behind the bound: a fit is always one its own file accepts. With the hand's
    motion shrunk 5x and the robot's grown 4x (a gain of 13), the scale bound (ten times the
    gain) lies beyond the file's 100x scale, so the refinement is refused, the segment fit
    kept."""
    human, robot, _rng = _walking_session()
    model, report = fit_with_report(
        "variable-similarity", human / 5.0, 4.0 * robot, settings={"allow_fold": True}
    )
    assert isinstance(model, VariableSimilarity)
    assert model.refinement_.scale_at_bound and "cannot be right" in model.refinement_.rejected
    assert model.params_ == model.segment_params_
    # the report shows the refused numbers, and why they were not kept
    assert report.methods["refined"].rejected == model.refinement_.rejected
    assert report.methods["refined"].params != report.methods["segments"].params


@pytest.mark.parametrize("dims", [2, 3])
def test_kaufman_normal_equations_on_the_scale_bound(dims: int) -> None:
    """With the scale bound active, the Gram-matrix ``(JᵀJ, Jᵀr)`` are those of Kaufman's
    Jacobian built by brute force: ``∂f/∂t`` at fixed linear numbers (finite differences)
    projected off the design's span within the bound; and ``Jᵀr`` is the exact gradient of
    the bounded projected cost ``½|r(t)|²``."""
    human, robot, _rng = _walking_session()
    human, robot = human[::20], robot[::20]
    if dims == 2:
        bound = ScaleBound.of(np.r_[human.mean(axis=0), 1.0, np.zeros(6)], human, robot)
        lin = vs_refine._LinearGivenRotation(human, robot, bound)
        t = np.array([0.05, -0.02, 0.01])
    else:
        human = np.column_stack([human, 0.1 * np.sin(7 * human[:, 0])])
        robot = np.column_stack([robot, human[:, 2]])
        features = Features.of(human)
        q = features.n
        bound = ScaleBound.of(np.eye(4 * q)[q - 1], human, robot)
        lin = LinearGivenRotation3D(human, robot, features, bound)
        t = np.zeros(3 * q)
        t[[0, q + 1, 2 * q]] = [0.02, -0.03, 0.04]
    w, G, c = lin.solve(t)
    assert G.active and bound.holds(c)
    r = lin.residuals_from(w, c).ravel()
    JtJ, Jtr = lin.normal_equations(w, G, c, r)

    h = 1e-6
    steps = np.eye(len(t)) * h

    def field_at(tt: np.ndarray) -> np.ndarray:  # the residual at fixed linear numbers
        return lin.residuals_from(lin.solve(tt)[0], c).ravel()

    df = np.column_stack([(field_at(t + e) - field_at(t - e)) / (2 * h) for e in steps])
    base = lin.residuals_from(w, np.zeros_like(c)).ravel()
    B = np.column_stack([lin.residuals_from(w, e).ravel() - base for e in np.eye(len(c))])
    free = B @ null_space(bound.d[None, :])  # the design within the bound
    J = df - free @ np.linalg.lstsq(free, df, rcond=None)[0]
    np.testing.assert_allclose(JtJ, J.T @ J, rtol=1e-5, atol=1e-9 * np.abs(JtJ).max())
    np.testing.assert_allclose(Jtr, J.T @ r, rtol=1e-5, atol=1e-9 * np.abs(Jtr).max())

    def cost(tt: np.ndarray) -> float:
        return 0.5 * float(np.sum(lin.solution(tt)[1] ** 2))

    gradient = [(cost(t + e) - cost(t - e)) / (2 * h) for e in steps]
    np.testing.assert_allclose(Jtr, gradient, rtol=1e-5, atol=1e-9 * np.abs(Jtr).max())
