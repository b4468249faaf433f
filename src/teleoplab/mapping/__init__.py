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

In 3-D (6.2, the shoulder frame with z up): :class:`CartesianScaling3D`,
:class:`Similarity3D`, :class:`Affine3D` and :class:`VariableSimilarity3D`, on the same base
(:class:`MotionMapping3D`), registry (``make_model(name, dims=3)``) and file format
(version 2, ``dims``); :mod:`teleoplab.mapping.geometry3d` is their geometry.
"""

from teleoplab.mapping._base import MotionMapping, MotionMapping3D
from teleoplab.mapping.affine import Affine, Affine3D
from teleoplab.mapping.cartesian import CartesianScaling, CartesianScaling3D
from teleoplab.mapping.distance_underestimation import DistanceUnderestimation
from teleoplab.mapping.evaluation import mapping_error_m
from teleoplab.mapping.inertia_anisotropy import InertiaAnisotropy
from teleoplab.mapping.params import (
    Affine3DParams,
    AffineParams,
    CartesianScaling3DParams,
    CartesianScalingParams,
    DistanceUnderestimationParams,
    InertiaAnisotropyParams,
    Similarity3DParams,
    SimilarityParams,
    VariableSimilarity3DParams,
    VariableSimilarityParams,
    WarpParams,
)
from teleoplab.mapping.presets import population_mapping
from teleoplab.mapping.protocol import (
    AnyMappingModel,
    Mapping,
    MappingModel,
    MappingParams,
    SpatialMapping,
    SpatialMappingModel,
)
from teleoplab.mapping.registry import MODELS, MODELS_3D, make_model, model_class
from teleoplab.mapping.serialization import load_mapping, save_mapping
from teleoplab.mapping.similarity import Similarity, Similarity3D
from teleoplab.mapping.variable_similarity import VariableSimilarity
from teleoplab.mapping.variable_similarity3d import VariableSimilarity3D
from teleoplab.mapping.warp import ThinPlateWarp

__all__ = [
    "MODELS",
    "MODELS_3D",
    "Affine",
    "Affine3D",
    "Affine3DParams",
    "AffineParams",
    "AnyMappingModel",
    "CartesianScaling",
    "CartesianScaling3D",
    "CartesianScaling3DParams",
    "CartesianScalingParams",
    "DistanceUnderestimation",
    "DistanceUnderestimationParams",
    "InertiaAnisotropy",
    "InertiaAnisotropyParams",
    "Mapping",
    "MappingModel",
    "MappingParams",
    "MotionMapping",
    "MotionMapping3D",
    "Similarity",
    "Similarity3D",
    "Similarity3DParams",
    "SimilarityParams",
    "SpatialMapping",
    "SpatialMappingModel",
    "ThinPlateWarp",
    "VariableSimilarity",
    "VariableSimilarity3D",
    "VariableSimilarity3DParams",
    "VariableSimilarityParams",
    "WarpParams",
    "load_mapping",
    "make_model",
    "mapping_error_m",
    "model_class",
    "population_mapping",
    "save_mapping",
]
