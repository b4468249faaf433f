"""Data-driven human-to-robot motion mappings (chapters 2.4–2.5, 3.1, 3.5).

Four models with one estimator contract (:class:`~teleoplab.mapping._base.MotionMapping`):
:class:`CartesianScaling` (2.4.1), :class:`Similarity` (2.4.2), :class:`Affine` (2.4.3) and
:class:`VariableSimilarity` (2.4.4). All positions are in the shoulder frame (x to the right,
y forward) in metres. :func:`save_mapping`/:func:`load_mapping` store fitted mappings as
versioned JSON; :func:`population_mapping` is Table 3.1's preset; :func:`mapping_error_m` is
the evaluation of 2.5; :mod:`teleoplab.mapping.geometry` the geometric analysis of 3.5.
What a mapping is to the rest of teleoplab is typed in :mod:`teleoplab.mapping.protocol`
(:class:`Mapping`, :class:`MappingModel`, :class:`MappingParams`).
"""

from teleoplab.mapping._base import MotionMapping
from teleoplab.mapping.affine import Affine
from teleoplab.mapping.cartesian import CartesianScaling
from teleoplab.mapping.evaluation import mapping_error_m
from teleoplab.mapping.params import (
    AffineParams,
    CartesianScalingParams,
    SimilarityParams,
    VariableSimilarityParams,
)
from teleoplab.mapping.presets import population_mapping
from teleoplab.mapping.protocol import Mapping, MappingModel, MappingParams
from teleoplab.mapping.registry import MODELS, make_model, model_class
from teleoplab.mapping.serialization import load_mapping, save_mapping
from teleoplab.mapping.similarity import Similarity
from teleoplab.mapping.variable_similarity import VariableSimilarity

__all__ = [
    "MODELS",
    "Affine",
    "AffineParams",
    "CartesianScaling",
    "CartesianScalingParams",
    "Mapping",
    "MappingModel",
    "MappingParams",
    "MotionMapping",
    "Similarity",
    "SimilarityParams",
    "VariableSimilarity",
    "VariableSimilarityParams",
    "load_mapping",
    "make_model",
    "mapping_error_m",
    "model_class",
    "population_mapping",
    "save_mapping",
]
