"""The models by name (the names the CLI and saved files use), planar and 3-D.

A 3-D model has the name of its planar model (6.2: the same model in one more dimension);
``dims`` picks which: ``model_class("similarity", dims=3)`` is
:class:`~teleoplab.mapping.similarity.Similarity3D`.
"""

from __future__ import annotations

from typing import Literal, overload

from teleoplab.errors import ConfigError
from teleoplab.mapping.affine import Affine, Affine3D
from teleoplab.mapping.cartesian import CartesianScaling, CartesianScaling3D
from teleoplab.mapping.distance_underestimation import DistanceUnderestimation
from teleoplab.mapping.inertia_anisotropy import InertiaAnisotropy
from teleoplab.mapping.protocol import AnyMappingModel, MappingModel, SpatialMappingModel
from teleoplab.mapping.similarity import Similarity, Similarity3D
from teleoplab.mapping.variable_similarity import VariableSimilarity
from teleoplab.mapping.variable_similarity3d import VariableSimilarity3D
from teleoplab.mapping.warp import ThinPlateWarp

MODELS: dict[str, type[MappingModel]] = {
    cls.name: cls
    for cls in (
        CartesianScaling,
        Similarity,
        Affine,
        VariableSimilarity,
        ThinPlateWarp,
        DistanceUnderestimation,
        InertiaAnisotropy,
    )
}


#: the four models of 2.4 in 3-D (6.2), by the same names
MODELS_3D: dict[str, type[SpatialMappingModel]] = {
    cls.name: cls for cls in (CartesianScaling3D, Similarity3D, Affine3D, VariableSimilarity3D)
}


@overload
def model_class(name: str, dims: Literal[2] = 2) -> type[MappingModel]: ...
@overload
def model_class(name: str, dims: Literal[3]) -> type[SpatialMappingModel]: ...
@overload
def model_class(name: str, dims: int) -> type[AnyMappingModel]: ...
def model_class(name: str, dims: int = 2) -> type[AnyMappingModel]:
    """The model class called ``name`` (``cartesian``, ``similarity``, ...) in ``dims``."""
    table: dict[str, type[MappingModel]] | dict[str, type[SpatialMappingModel]]
    table = MODELS if dims == 2 else MODELS_3D if dims == 3 else {}
    if not table:
        raise ConfigError(f"mappings are planar (dims 2) or 3-D (dims 3), not dims {dims}")
    try:
        return table[name]
    except KeyError:
        known = ", ".join(table)
        where = "" if dims == 2 else " in 3-D"
        raise ConfigError(f"unknown mapping model {name!r}{where}; choose one of {known}") from None


@overload
def make_model(name: str, dims: Literal[2] = 2, **settings: object) -> MappingModel: ...
@overload
def make_model(name: str, dims: Literal[3], **settings: object) -> SpatialMappingModel: ...
@overload
def make_model(name: str, dims: int, **settings: object) -> AnyMappingModel: ...
def make_model(name: str, dims: int = 2, **settings: object) -> AnyMappingModel:
    """A new, unfitted model of kind ``name`` in ``dims`` with its settings."""
    cls = model_class(name, dims)
    try:
        return cls(**settings)
    except TypeError as exc:
        raise ConfigError(f"{name}: {exc}") from None


__all__ = ["MODELS", "MODELS_3D", "make_model", "model_class"]
