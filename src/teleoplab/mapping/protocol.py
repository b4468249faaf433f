"""What a motion mapping is, as types (2.4): the seams the rest of teleoplab codes against.

- :class:`Mapping`: human hand position -> desired robot hand position. This is all a
  teleoperation chain, the geometry of 3.5 (:mod:`~teleoplab.mapping.geometry`) and the
  evaluation of 2.5 (:mod:`~teleoplab.mapping.evaluation`) need. ``dims`` says how many
  coordinates a point has (2: the planar shoulder frame of chapters 2-3).
- :class:`MappingParams`: learned parameters as saved, numbers with their units, in a frame.
- :class:`MappingModel`: a mapping that is also an estimator (scikit-learn's contract: ``fit``
  returns the model, learned values end in ``_``): what the registry makes and a mapping file
  holds.
- :class:`SpatialMapping`, :class:`SpatialMappingModel`: the same in 3-D (6.2; ``dims`` 3, the
  shoulder frame with z up): what the chain's Cartesian path calls
  (:class:`teleoplab.runtime.seams.SpatialMapping`). :class:`Estimator` is the estimator
  contract both kinds of model share; :data:`AnyMappingModel` either kind.

The four models (:class:`~teleoplab.mapping._base.MotionMapping` and its subclasses) satisfy
all three structurally; so may a lab's own mapping, without subclassing anything.
"""

from __future__ import annotations

from collections.abc import Mapping as ReadOnlyDict
from typing import ClassVar, Protocol, Self, TypeAlias

from numpy.typing import ArrayLike

from teleoplab.validation import FloatArray


class Mapping(Protocol):
    """Human hand position(s) -> desired robot hand position(s), in metres."""

    @property
    def dims(self) -> int:
        """Coordinates per point: 2 for the planar shoulder frame."""
        ...

    def transform(self, xy: ArrayLike) -> FloatArray:
        """One point ``(dims,) -> (dims,)`` or many, ``(n, dims) -> (n, dims)``."""
        ...

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        """One point as floats, no array made (the 1 kHz path)."""
        ...

    def jacobian(self, xy: ArrayLike) -> FloatArray:
        """``d(robot)/d(human)``: ``(2,) -> (2, 2)``, ``(n, 2) -> (n, 2, 2)``."""
        ...


class MappingParams(Protocol):
    """A mapping's learned parameters: named numbers with units, in ``frame``."""

    @property
    def frame(self) -> str: ...

    @classmethod
    def units(cls) -> dict[str, str]:
        """The unit of every number, by name (``"1"``: dimensionless)."""
        ...

    def numbers(self) -> ReadOnlyDict[str, float | bool | tuple[float, ...]]:
        """The numbers by name (what a mapping file stores); a nonparametric model's
        centres are tuples of numbers."""
        ...


class SpatialMapping(Protocol):
    """Human hand position(s) -> desired robot hand position(s) in 3-D, in metres."""

    @property
    def dims(self) -> int:
        """Coordinates per point: 3 (the shoulder frame with z up)."""
        ...

    def transform(self, xy: ArrayLike) -> FloatArray:
        """One point ``(3,) -> (3,)`` or many, ``(n, 3) -> (n, 3)``."""
        ...

    def transform_point(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]:
        """One point as floats, no array made (the 1 kHz path)."""
        ...

    def jacobian(self, xy: ArrayLike) -> FloatArray:
        """``d(robot)/d(human)``: ``(3,) -> (3, 3)``, ``(n, 3) -> (n, 3, 3)``."""
        ...


class Estimator(Protocol):
    """The estimator contract of a mapping model, in any ``dims``: made unfitted from its
    settings, fitted from matched hand positions, saved and loaded with its parameters."""

    #: the model's name (the CLI's and a mapping file's)
    name: ClassVar[str]
    #: the record its learned parameters are kept in
    params_type: ClassVar[type[MappingParams]]
    #: the keyword arguments ``fit`` accepts besides the two point arrays
    fit_keywords: ClassVar[frozenset[str]]

    @property
    def dims(self) -> int: ...

    @property
    def params_(self) -> MappingParams: ...

    @property
    def is_fitted(self) -> bool: ...

    @classmethod
    def from_params(cls, params: MappingParams, **settings: object) -> Self:
        """A fitted model from known parameters of its ``params_type``."""
        ...

    def fit(self, human_xy_m: ArrayLike, robot_xy_m: ArrayLike, **kwargs: object) -> Self:
        """Fit from matched human and robot hand positions; returns the model."""
        ...

    def transform(self, xy: ArrayLike) -> FloatArray: ...

    def jacobian(self, xy: ArrayLike) -> FloatArray: ...

    def get_settings(self) -> dict[str, object]:
        """The settings the model was made with (saved with it)."""
        ...

    def to_dict(self) -> dict[str, object]:
        """The fitted model as a mapping file holds it (what a session log's ``mapping``
        metadata records; :func:`~teleoplab.mapping.serialization.mapping_from_dict` reads it)."""
        ...


class MappingModel(Mapping, Estimator, Protocol):
    """A planar mapping with the estimator contract (the four models of 2.4 and those of 6.2)."""


class SpatialMappingModel(SpatialMapping, Estimator, Protocol):
    """A 3-D mapping with the estimator contract (the four models of 2.4 in 3-D, 6.2)."""


#: a mapping model of either kind (what a mapping file of any ``dims`` holds)
AnyMappingModel: TypeAlias = MappingModel | SpatialMappingModel


__all__ = [
    "AnyMappingModel",
    "Estimator",
    "Mapping",
    "MappingModel",
    "MappingParams",
    "SpatialMapping",
    "SpatialMappingModel",
]
