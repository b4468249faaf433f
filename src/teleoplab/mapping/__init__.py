"""Data-driven human-to-robot motion mappings (chapters 2.4–2.5, 3.1, 3.5).

Seven models with one estimator contract (:class:`~teleoplab.mapping._base.MotionMapping`):
:class:`CartesianScaling` (2.4.1), :class:`Similarity` (2.4.2), :class:`Affine` (2.4.3),
:class:`VariableSimilarity` (2.4.4), and beyond the dissertation (6.2) the nonparametric
:class:`ThinPlateWarp` and the theory-based :class:`DistanceUnderestimation` and
:class:`InertiaAnisotropy`. All positions are in the shoulder frame (x to the right,
y forward) in metres. :func:`save_mapping`/:func:`load_mapping` store fitted mappings as
versioned JSON; :func:`population_mapping` is Table 3.1's preset; :func:`mapping_error_m` is
the evaluation of 2.5; :mod:`teleoplab.mapping.geometry` the geometric analysis of 3.5.
What a mapping is to the rest of teleoplab is typed in :mod:`teleoplab.mapping.protocol`
(:class:`Mapping`, :class:`MappingModel`, :class:`MappingParams`).
"""

from teleoplab.mapping._base import MotionMapping
from teleoplab.mapping.affine import Affine
from teleoplab.mapping.cartesian import CartesianScaling
from teleoplab.mapping.distance_underestimation import DistanceUnderestimation
from teleoplab.mapping.evaluation import mapping_error_m
from teleoplab.mapping.inertia_anisotropy import InertiaAnisotropy
from teleoplab.mapping.params import (
    AffineParams,
    CartesianScalingParams,
    DistanceUnderestimationParams,
    InertiaAnisotropyParams,
    SimilarityParams,
    VariableSimilarityParams,
    WarpParams,
)
from teleoplab.mapping.presets import population_mapping
from teleoplab.mapping.protocol import Mapping, MappingModel, MappingParams
from teleoplab.mapping.registry import MODELS, make_model, model_class
from teleoplab.mapping.serialization import load_mapping, save_mapping
from teleoplab.mapping.similarity import Similarity
from teleoplab.mapping.variable_similarity import VariableSimilarity
from teleoplab.mapping.warp import ThinPlateWarp

__all__ = [
    "MODELS",
    "Affine",
    "AffineParams",
    "CartesianScaling",
    "CartesianScalingParams",
    "DistanceUnderestimation",
    "DistanceUnderestimationParams",
    "InertiaAnisotropy",
    "InertiaAnisotropyParams",
    "Mapping",
    "MappingModel",
    "MappingParams",
    "MotionMapping",
    "Similarity",
    "SimilarityParams",
    "ThinPlateWarp",
    "VariableSimilarity",
    "VariableSimilarityParams",
    "WarpParams",
    "load_mapping",
    "make_model",
    "mapping_error_m",
    "model_class",
    "population_mapping",
    "save_mapping",
]
