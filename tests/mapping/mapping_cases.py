"""Known examples of the models, shared by the mapping tests."""

from __future__ import annotations

from functools import cache

from teleoplab.mapping import (
    Affine,
    AffineParams,
    CartesianScaling,
    CartesianScalingParams,
    DistanceUnderestimation,
    DistanceUnderestimationParams,
    InertiaAnisotropy,
    InertiaAnisotropyParams,
    MotionMapping,
    Similarity,
    SimilarityParams,
    make_model,
    population_mapping,
)
from teleoplab.mapping.synthetic import synthetic_recordings

MODEL_NAMES = [
    "cartesian",
    "similarity",
    "affine",
    "variable-similarity",
    "warp",
    "distance-underestimation",
    "inertia-anisotropy",
]


def known_mapping(name: str) -> MotionMapping:
    """A fitted-looking mapping of each kind with non-trivial parameters."""
    if name == "cartesian":
        return CartesianScaling.from_params(CartesianScalingParams(1.25, 0.03, -0.02, 0.64, 0.8))
    if name == "similarity":
        return Similarity.from_params(SimilarityParams(1.2, 0.15, 0.04, 0.05))
    if name == "affine":
        return Affine.from_params(AffineParams(1.1, 0.2, -0.15, 1.3, 0.02, 0.06))
    if name == "distance-underestimation":
        return DistanceUnderestimation.from_params(
            DistanceUnderestimationParams(0.8, 1.1, 0.1, 0.02, 0.2)
        )
    if name == "inertia-anisotropy":
        return InertiaAnisotropy.from_params(
            InertiaAnisotropyParams(0.5, 1.2, 0.05, 0.01, 0.1, 0.0, 0.35, 0.62)
        )
    if name == "warp":
        return _fitted_warp()
    return population_mapping()


@cache
def _fitted_warp() -> MotionMapping:
    """The warp has no closed-form parameters to write down: fit it to the population field."""
    rec = synthetic_recordings(population_mapping(), n_recordings=2, duration_s=30, seed=7)
    return make_model("warp").fit(rec.human_xy_m, rec.robot_xy_m, recording_ids=rec.recording_ids)


def fit_kwargs(name: str) -> dict[str, object]:
    return {"arm_lengths_m": (0.64, 0.8)} if name == "cartesian" else {}
