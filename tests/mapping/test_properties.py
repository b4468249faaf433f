"""Property-based checks (hypothesis): exact fits of exact data, exact save/load."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from teleoplab.mapping import (
    Affine,
    Similarity,
    SimilarityParams,
    VariableSimilarity,
    VariableSimilarityParams,
)
from teleoplab.mapping.serialization import mapping_from_dict, mapping_to_dict

HAND = np.random.default_rng(0).uniform([-0.5, 0.05], [0.5, 0.6], size=(200, 2))


@settings(max_examples=40, deadline=None)
@given(
    scale=st.floats(0.2, 3.0),
    theta=st.floats(-math.pi + 1e-3, math.pi - 1e-3),
    gx=st.floats(-0.5, 0.5),
    gy=st.floats(-0.5, 0.5),
)
def test_similarity_fits_exact_similarities_exactly(scale, theta, gx, gy) -> None:
    truth = Similarity.from_params(SimilarityParams(scale, theta, gx, gy))
    fitted = Similarity().fit(HAND, truth.transform(HAND))
    np.testing.assert_allclose(fitted.transform(HAND), truth.transform(HAND), atol=1e-11)
    assert math.isclose(fitted.params_.scale, scale, rel_tol=1e-9)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-2, 2), min_size=4, max_size=4), st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)
)
def test_affine_fits_exact_affine_maps_exactly(matrix, gx, gy) -> None:
    robot = HAND @ np.reshape(matrix, (2, 2)).T + np.array([gx, gy])
    assume(np.sqrt(np.var(robot, axis=0).sum()) > 1e-3)  # fits of a still robot are refused
    fitted = Affine().fit(HAND, robot)
    np.testing.assert_allclose(fitted.transform(HAND), robot, atol=1e-10)


def _within(high: float, low: float | None = None) -> st.SearchStrategy[float]:
    return st.floats(-high if low is None else low, high, allow_subnormal=False)


# every variable-similarity parameter within what a mapping file may hold
# (teleoplab.mapping.file_schema: slopes 1e3 /m, c_s in (0, 100], angles 100 rad, offsets 10 m)
PLAUSIBLE_VS = st.tuples(
    _within(1e3), _within(1e3), _within(100.0, 1e-3), _within(1e3), _within(1e3), _within(100.0),
    _within(100.0), _within(100.0), _within(10.0), _within(100.0), _within(100.0), _within(10.0),
)  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(PLAUSIBLE_VS)
def test_save_load_round_trips_any_parameters_exactly(values) -> None:
    model = VariableSimilarity.from_params(VariableSimilarityParams.from_vector(values))
    back = mapping_from_dict(json.loads(json.dumps(mapping_to_dict(model))))
    assert back.params_ == model.params_
    assert back.params_.as_vector() == tuple(values)
