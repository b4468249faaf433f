"""The models by name (the names the CLI and saved files use)."""

from __future__ import annotations

from teleoplab.errors import ConfigError
from teleoplab.mapping.affine import Affine
from teleoplab.mapping.cartesian import CartesianScaling
from teleoplab.mapping.distance_underestimation import DistanceUnderestimation
from teleoplab.mapping.inertia_anisotropy import InertiaAnisotropy
from teleoplab.mapping.protocol import MappingModel
from teleoplab.mapping.similarity import Similarity
from teleoplab.mapping.variable_similarity import VariableSimilarity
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


def model_class(name: str) -> type[MappingModel]:
    """The model class called ``name`` (``cartesian``, ``similarity``, ...)."""
    try:
        return MODELS[name]
    except KeyError:
        raise ConfigError(
            f"unknown mapping model {name!r}; choose one of {', '.join(MODELS)}"
        ) from None


def make_model(name: str, **settings: object) -> MappingModel:
    """A new, unfitted model of kind ``name`` with its settings."""
    cls = model_class(name)
    try:
        return cls(**settings)
    except TypeError as exc:
        raise ConfigError(f"{name}: {exc}") from None


__all__ = ["MODELS", "make_model", "model_class"]
