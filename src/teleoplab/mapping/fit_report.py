"""Fit a model by name and report how well it fits (what ``teleoplab mapping fit`` prints).

For the variable similarity the report always shows both fitting methods, the dissertation's
segment-plane fit and its refinement (2.4.4), whichever one was selected, so their
difference is visible on every recording.
"""

from __future__ import annotations

import collections.abc
from dataclasses import asdict, dataclass, field
from typing import Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import FitError
from teleoplab.mapping import vs_field
from teleoplab.mapping._threads import single_blas_thread
from teleoplab.mapping.bijectivity import check_bijective
from teleoplab.mapping.evaluation import mapping_error_m
from teleoplab.mapping.params import VariableSimilarityParams
from teleoplab.mapping.protocol import AnyMappingModel, Mapping, MappingModel, SpatialMapping
from teleoplab.mapping.registry import make_model
from teleoplab.mapping.variable_similarity import VariableSimilarity
from teleoplab.mapping.vs_refine import Refinement, refine, rms_distance_m


@dataclass(frozen=True)
class MethodSummary:
    """One way of fitting: its error (2.5 metric), RMS distance and whether it folds."""

    mapping_error_m: float
    rms_m: float
    bijective: bool
    params: dict[str, float | bool | tuple[float, ...]]
    #: standard errors of the least-squares parameters, from σ̂²(JᵀJ)⁻¹ (refined only): large
    #: ones flag numbers the data do not determine (see docs/mapping.md, identifiability)
    param_stderr: dict[str, float] | None = None
    #: refined only: the scale at the motion's centre ended on its bound (docs/mapping.md,
    #: "The limit at infinity"), and why the fit kept the segment planes instead ("": it did not)
    scale_at_bound: bool | None = None
    rejected: str = ""


@dataclass(frozen=True)
class FitReport:
    model: str
    n_samples: int
    mapping_error_m: float
    rms_m: float
    params: dict[str, float | bool | tuple[float, ...]]
    settings: dict[str, object]
    methods: dict[str, MethodSummary] = field(default_factory=dict)
    #: how a nonparametric model chose its settings (the warp: cross-validated smoothing,
    #: raises of it for bijectivity); empty for the parametric models
    details: dict[str, object] = field(default_factory=dict)

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@overload
def fit_with_report(
    model_name: str,
    human_xy_m: ArrayLike,
    robot_xy_m: ArrayLike,
    *,
    settings: collections.abc.Mapping[str, object] | None = None,
    dims: Literal[2] = 2,
    **fit_kwargs: object,
) -> tuple[MappingModel, FitReport]: ...
@overload
def fit_with_report(
    model_name: str,
    human_xy_m: ArrayLike,
    robot_xy_m: ArrayLike,
    *,
    settings: collections.abc.Mapping[str, object] | None = None,
    dims: int,
    **fit_kwargs: object,
) -> tuple[AnyMappingModel, FitReport]: ...
def fit_with_report(
    model_name: str,
    human_xy_m: ArrayLike,
    robot_xy_m: ArrayLike,
    *,
    settings: collections.abc.Mapping[str, object] | None = None,
    dims: int = 2,
    **fit_kwargs: object,
) -> tuple[AnyMappingModel, FitReport]:
    """Fit ``model_name`` (in ``dims``: 2 planar, 3 for the 3-D models of 6.2) and describe
    the fit; the mapping follows the selected settings."""
    model = make_model(model_name, dims, **dict(settings or {}))
    model.fit(human_xy_m, robot_xy_m, **fit_kwargs)
    human, robot = np.asarray(human_xy_m, float), np.asarray(robot_xy_m, float)
    methods = _both_methods(model, human, robot) if isinstance(model, VariableSimilarity) else {}
    report = FitReport(
        model=model.name,
        n_samples=len(human),
        mapping_error_m=mapping_error_m(model, human, robot),
        rms_m=_rms(model, human, robot),
        params=dict(model.params_.numbers()),
        settings=model.get_settings(),
        methods=methods,
        details=_details(model),
    )
    return model, report


def _details(model: AnyMappingModel) -> dict[str, object]:
    describe = getattr(model, "details", None)
    return dict(describe()) if callable(describe) else {}


def _rms(model: Mapping | SpatialMapping, human: np.ndarray, robot: np.ndarray) -> float:
    return float(np.sqrt(((model.transform(human) - robot) ** 2).sum(axis=1).mean()))


def _both_methods(
    model: VariableSimilarity, human: np.ndarray, robot: np.ndarray
) -> dict[str, MethodSummary]:
    segments = model.segment_params_
    refined: VariableSimilarityParams | None = model.params_
    refinement: Refinement | None = getattr(model, "refinement_", None)
    if model.method == "segments":  # refine only to report it; the saved mapping stays as is
        try:
            with single_blas_thread():
                refinement = refine(human, robot, np.asarray(segments.as_vector()))
            refined = VariableSimilarityParams.from_vector(refinement.params)
        except FitError:  # a report must not lose the fit the user asked for
            refined, refinement = None, None
    elif refinement is not None and refinement.rejected:  # show what was refused, and why
        refined = VariableSimilarityParams.from_vector(refinement.params)
    radius = model.workspace_radius_m or float(np.max(np.hypot(human[:, 0], human[:, 1])))
    out = {}
    for name, params in (("segments", segments), ("refined", refined)):
        if params is None:
            continue
        m = VariableSimilarity.from_params(params)
        out[name] = MethodSummary(
            mapping_error_m=mapping_error_m(m, human, robot),
            rms_m=rms_distance_m(np.asarray(params.as_vector()), human, robot),
            bijective=check_bijective(m, radius).bijective,
            params=dict(params.numbers()),
            param_stderr=_stderr(params, human, robot) if name == "refined" else None,
            scale_at_bound=refinement.scale_at_bound if name == "refined" and refinement else None,
            rejected=refinement.rejected if name == "refined" and refinement else "",
        )
    return out


def _stderr(
    params: VariableSimilarityParams, human: np.ndarray, robot: np.ndarray
) -> dict[str, float]:
    """Asymptotic standard errors of a least-squares fit: σ̂² (JᵀJ)⁻¹ at the optimum."""
    p = np.asarray(params.as_vector())
    J = vs_field.jacobian_params(p, human)
    dof = max(J.shape[0] - J.shape[1], 1)
    gap = vs_field.field(p, human) - robot
    sigma2 = float((gap**2).sum()) / dof
    cov = sigma2 * np.linalg.pinv(J.T @ J)
    return dict(
        zip(params.numbers(), np.sqrt(np.clip(np.diag(cov), 0, None)).tolist(), strict=True)
    )


__all__ = ["FitReport", "MethodSummary", "fit_with_report"]
