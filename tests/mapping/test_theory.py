"""The theory-based mappings of 6.2: each recovers its own shape number, reduces to a
similarity at the theory's null value, and counts five fitted numbers."""

from __future__ import annotations

import numpy as np
import pytest
from mapping_cases import known_mapping

from teleoplab.mapping import (
    DistanceUnderestimation,
    DistanceUnderestimationParams,
    InertiaAnisotropy,
    InertiaAnisotropyParams,
    Similarity,
    SimilarityParams,
    make_model,
)
from teleoplab.mapping.human_arm import hand_inertia_shape, link_lengths_m
from teleoplab.mapping.synthetic import synthetic_recordings


@pytest.mark.parametrize(
    ("name", "field"), [("distance-underestimation", "beta"), ("inertia-anisotropy", "g")]
)
def test_fit_recovers_the_shape_number_it_was_given(name: str, field: str) -> None:
    truth = known_mapping(name)
    rec = synthetic_recordings(truth, n_recordings=2, duration_s=30, noise_m=0.002, seed=4)
    settings = {"arm_length_m": 0.62} if name == "inertia-anisotropy" else {}
    fitted = make_model(name, **settings).fit(rec.human_xy_m, rec.robot_xy_m)
    got, want = fitted.params_.numbers()[field], truth.params_.numbers()[field]
    assert got == pytest.approx(want, abs=0.05)
    assert fitted.n_fitted_params() == 5


def test_null_values_of_both_theories_are_a_similarity(rng: np.random.Generator) -> None:
    sim = Similarity.from_params(SimilarityParams(1.2, 0.1, 0.03, 0.2))
    dist = DistanceUnderestimation.from_params(
        DistanceUnderestimationParams(1.0, 1.2, 0.1, 0.03, 0.2)
    )
    inertia = InertiaAnisotropy.from_params(
        InertiaAnisotropyParams(0.0, 1.2, 0.1, 0.03, 0.2, 0.0, 0.35, 0.62)
    )
    pts = rng.uniform([-0.3, 0.1], [0.3, 0.55], size=(200, 2))
    np.testing.assert_allclose(dist.transform(pts), sim.transform(pts), atol=1e-12)
    np.testing.assert_allclose(inertia.transform(pts), sim.transform(pts), atol=1e-12)


def test_hand_inertia_is_anisotropic_and_larger_along_the_forearm() -> None:
    """Hogan 1985 / Gordon et al. 1994: the inertia ellipse's long axis runs about along the
    forearm (elbow to hand) in the middle of the workspace."""
    arm = 0.62
    hand = np.array([[0.0, 0.4]])
    N = hand_inertia_shape(hand, arm)[0]
    w, V = np.linalg.eigh(N)
    assert w[1] / w[0] > 2  # clearly anisotropic (determinant normalised to one)
    l1, l2 = link_lengths_m(arm)
    rho = 0.4
    c2 = (rho**2 - l1**2 - l2**2) / (2 * l1 * l2)
    q2 = np.arccos(c2)
    q1 = np.pi / 2 - np.arctan2(l2 * np.sin(q2), l1 + l2 * c2)
    elbow = l1 * np.array([np.cos(q1), np.sin(q1)])
    assert elbow[0] > 0  # the right arm's elbow is to the right
    forearm = (hand[0] - elbow) / np.linalg.norm(hand[0] - elbow)
    assert abs(forearm @ V[:, 1]) > 0.8
