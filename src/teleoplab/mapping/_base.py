"""The estimator contract shared by the motion mappings (chapter 2.4), planar and 3-D (6.2).

A mapping takes the human's hand position and returns the robot's desired hand position, both
in the shoulder frame (x to the right, y forward, metres; the 3-D models add z up, so the
plane of chapters 2-3 is z = 0). Every model follows the
scikit-learn contract: ``__init__`` stores and validates settings, ``fit(human_xy_m,
robot_xy_m, ...)`` returns ``self``, learned values end in ``_`` (``params_``), and use before
``fit`` raises :class:`~teleoplab.errors.NotFittedError`.

Subclasses implement four small hooks on their frozen parameter dataclass:
``_fit_params`` (arrays -> params), ``_transform_array`` ((n, d) -> (n, d)), ``_point``
(d floats -> d floats, the 1 kHz-loop path written with :mod:`math`) and
``_jacobian_array`` ((n, d) -> (n, d, d)). :class:`PointMappingBase` holds everything that
does not depend on ``d`` (``dims``); :class:`MotionMapping` (``d`` = 2) and
:class:`MotionMapping3D` (``d`` = 3) add only the typed one-point path. Every planar model is a
:class:`~teleoplab.mapping.protocol.MappingModel` (and so a
:class:`~teleoplab.mapping.protocol.Mapping`), the types the rest of teleoplab codes against.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar, Generic, Self, TypeGuard, TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import ConfigError, InputError, NotFittedError
from teleoplab.mapping._threads import single_blas_thread
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import (
    FloatArray,
    check_metres,
    check_moving,
    check_points,
    check_same_length,
)

P = TypeVar("P", bound=MappingParams)


class PointMappingBase(ABC, Generic[P]):
    """What every model shares, in any ``dims``: validation, fitting, dispatch between one
    point and arrays, description."""

    #: the model's name in the CLI and in saved files
    name: ClassVar[str]
    #: the dataclass holding the learned parameters
    params_type: ClassVar[type[MappingParams]]
    #: keyword arguments ``fit`` accepts besides the two point arrays
    fit_keywords: ClassVar[frozenset[str]] = frozenset()
    #: coordinates per point (2: the planar shoulder frame; 3: with z up)
    dims: ClassVar[int]
    #: numbers of the parameter record that are given or taken from the data, not fitted
    #: (what :meth:`n_fitted_params` leaves out)
    fixed_params: ClassVar[frozenset[str]] = frozenset()

    params_: P

    # ----------------------------------------------------------------- fitting
    def fit(self, human_xy_m: ArrayLike, robot_xy_m: ArrayLike, **kwargs: object) -> Self:
        """Fit the mapping from matched human and robot hand positions (shoulder frame, m)."""
        unknown = sorted(set(kwargs) - self.fit_keywords)
        if unknown:
            accepted = ", ".join(sorted(self.fit_keywords)) or "none"
            raise ConfigError(
                f"{type(self).__name__}.fit got unknown keyword(s) {', '.join(unknown)}; "
                f"it accepts: {accepted}"
            )
        human, robot = self._check_pair(human_xy_m, robot_xy_m)
        # one BLAS thread: small products run faster, and a fit's last bit does not depend on
        # how many BLAS threads another task in the process happens to be using
        with single_blas_thread():
            self.params_ = self._fit_params(human, robot, **kwargs)
        return self

    def _check_pair(self, human_xy_m: ArrayLike, robot_xy_m: ArrayLike) -> tuple[FloatArray, ...]:
        need = self.min_samples()
        human = check_points(human_xy_m, "human_xy_m", min_samples=need, dims=self.dims)
        robot = check_points(robot_xy_m, "robot_xy_m", min_samples=need, dims=self.dims)
        check_same_length(human_xy_m=human, robot_xy_m=robot)
        for arr, label in ((human, "human_xy_m"), (robot, "robot_xy_m")):
            check_metres(arr, label)
            check_moving(arr, label)
        return human, robot

    def min_samples(self) -> int:
        """Fewest matched samples this model (with its settings) can be fitted to."""
        return 3

    @abstractmethod
    def _fit_params(self, human: FloatArray, robot: FloatArray, **kwargs: Any) -> P:
        """The parameters fitted to checked arrays; ``kwargs`` are the model's own
        ``fit_keywords`` (each model types its own)."""

    @classmethod
    def from_params(cls, params: MappingParams, **settings: object) -> Self:
        """A fitted model made from known parameters (a preset, a saved file, a test); they
        must be of the model's ``params_type``."""
        if not isinstance(params, cls.params_type):
            raise InputError(
                f"{cls.__name__} needs {cls.params_type.__name__}, got {type(params).__name__}"
            )
        model = cls(**settings)
        model.params_ = cast(P, params)  # the type checked above
        return model

    # ----------------------------------------------------------------- using
    @property
    def is_fitted(self) -> bool:
        return hasattr(self, "params_")

    def _params(self) -> P:
        try:
            return self.params_
        except AttributeError:
            raise NotFittedError(
                f"this {type(self).__name__} is not fitted yet; call fit(human_xy_m, robot_xy_m) "
                "or load a saved mapping first"
            ) from None

    def transform(self, xy: ArrayLike) -> FloatArray:
        """Robot hand position(s) for human hand position(s) [m].

        One point ``(d,) -> (d,)`` (computed with :mod:`math`), or ``(n, d) -> (n, d)``; an
        array result may be Fortran-ordered (``np.ascontiguousarray`` if C order matters).
        """
        params = self._params()
        d = self.dims
        if (isinstance(xy, np.ndarray) and xy.shape == (d,)) or _is_point(xy, d):
            return np.array(self._one(params, self._coords(xy)))
        return self._transform_array(params, check_points(xy, "xy", dims=d))

    def jacobian(self, xy: ArrayLike) -> FloatArray:
        """Local Jacobian d(robot)/d(human): ``(d,) -> (d, d)``, ``(n, d) -> (n, d, d)``."""
        params = self._params()
        single = np.shape(xy) == (self.dims,)
        J = self._jacobian_array(params, check_points(xy, "xy", allow_single=True, dims=self.dims))
        return J[0] if single else J

    def _coords(self, xy: FloatArray | Sequence[float]) -> tuple[float, ...]:
        coords = tuple(float(xy[k]) for k in range(self.dims))
        if not all(math.isfinite(v) for v in coords):
            raise InputError(f"xy: non-finite hand position {coords}")
        return coords

    @abstractmethod
    def _one(self, params: P, coords: tuple[float, ...]) -> tuple[float, ...]:
        """One point through the model's :mod:`math` path (``_point``)."""

    @abstractmethod
    def _transform_array(self, params: P, xy: FloatArray) -> FloatArray: ...

    @abstractmethod
    def _jacobian_array(self, params: P, xy: FloatArray) -> FloatArray: ...

    # ----------------------------------------------------------------- description
    def n_fitted_params(self) -> int:
        """How many numbers the fit chose (an array field counts each of its entries)."""
        numbers = self._params().numbers()
        return sum(
            len(v) if isinstance(v, tuple) else 1
            for k, v in numbers.items()
            if k not in self.fixed_params
        )

    def get_settings(self) -> dict[str, object]:
        """The ``__init__`` settings, as saved with the mapping."""
        return {}

    def to_dict(self) -> dict[str, object]:
        """The fitted model as a mapping file holds it
        (:func:`~teleoplab.mapping.serialization.mapping_to_dict`)."""
        from teleoplab.mapping.serialization import mapping_to_dict  # (it imports the models)

        return mapping_to_dict(self)

    def __repr__(self) -> str:
        settings = ", ".join(f"{k}={v!r}" for k, v in self.get_settings().items())
        if self.is_fitted:
            params = {**self.params_.numbers(), "frame": self.params_.frame}
            return f"{type(self).__name__}({settings}) [params_={params}]"
        return f"{type(self).__name__}({settings}) [not fitted]"


class MotionMapping(PointMappingBase[P]):
    """Base of the planar models (the shoulder frame's x, y): the one-point path as two
    floats."""

    dims: ClassVar[int] = 2

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        """One point as two floats, with no array made: the path a 1 kHz loop should call."""
        if not (math.isfinite(x_m) and math.isfinite(y_m)):
            raise InputError(f"transform_point: non-finite hand position ({x_m}, {y_m})")
        return self._point(self._params(), x_m, y_m)

    def _one(self, params: P, coords: tuple[float, ...]) -> tuple[float, ...]:
        return self._point(params, coords[0], coords[1])

    @abstractmethod
    def _point(self, params: P, x: float, y: float) -> tuple[float, float]: ...


class MotionMapping3D(PointMappingBase[P]):
    """Base of the 3-D models (6.2: the shoulder frame with z up): the one-point path as
    three floats, the :class:`~teleoplab.runtime.seams.SpatialMapping` the chain calls."""

    dims: ClassVar[int] = 3

    def transform_point(self, x_m: float, y_m: float, z_m: float) -> tuple[float, float, float]:
        """One point as three floats, with no array made: the path a 1 kHz loop should call."""
        if not (math.isfinite(x_m) and math.isfinite(y_m) and math.isfinite(z_m)):
            raise InputError(f"transform_point: non-finite hand position ({x_m}, {y_m}, {z_m})")
        return self._point(self._params(), x_m, y_m, z_m)

    def _one(self, params: P, coords: tuple[float, ...]) -> tuple[float, ...]:
        return self._point(params, coords[0], coords[1], coords[2])

    @abstractmethod
    def _point(self, params: P, x: float, y: float, z: float) -> tuple[float, float, float]: ...


def _is_point(xy: object, dims: int) -> TypeGuard[tuple[float, ...] | list[float]]:
    """A tuple or list of ``dims`` scalars (one point), not a list of points."""
    return isinstance(xy, tuple | list) and len(xy) == dims and all(np.ndim(v) == 0 for v in xy)


def mean_rows(xy: FloatArray) -> FloatArray:
    """Column means of ``(n, d)`` points, one pass per column (see :func:`mean_xy`)."""
    return np.array([xy[:, k].mean() for k in range(xy.shape[1])])


def mean_xy(xy: FloatArray) -> FloatArray:
    """Column means of ``(n, 2)`` points: one pass per column. ``xy.mean(axis=0)`` reduces
    row by row over two-element rows, about 30x slower on 10^6 points."""
    return np.array([xy[:, 0].mean(), xy[:, 1].mean()])


def _linear_map(M: FloatArray, offset: tuple[float, ...], xy: FloatArray) -> FloatArray:
    """``xy @ M.T + offset`` written out for d = 2 or 3: a small product through BLAS is
    slower for 10^6 points (thread start-up on a loaded machine) than d² multiply-adds."""
    d = xy.shape[1]
    cols = [xy[:, k] for k in range(d)]
    out = np.empty_like(xy)
    for i in range(d):
        row = M[i, 0] * cols[0] + M[i, 1] * cols[1]
        if d == 3:
            row += M[i, 2] * cols[2]
        out[:, i] = row + offset[i]
    return out


__all__ = ["MotionMapping", "MotionMapping3D", "PointMappingBase", "mean_rows"]
