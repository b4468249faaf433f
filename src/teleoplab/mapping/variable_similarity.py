"""Variable similarity (2.4.4, eq. 2.4.6–2.4.12): ``x_r = s(x_h) T(θ(x_h)) x_h + γ(x_h)``.

Each of s, θ, γx, γy is a plane in the hand position, because the directional errors of
blind reaching vary about linearly with hand position (Ghez et al., cited in 2.4.4).
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import ConfigError, FileFormatError, FitError
from teleoplab.mapping import vs_field, vs_refine, vs_segments
from teleoplab.mapping._base import MotionMapping
from teleoplab.mapping._threads import single_blas_thread
from teleoplab.mapping.bijectivity import FoldCheck, check_bijective
from teleoplab.mapping.params import VariableSimilarityParams
from teleoplab.mapping.protocol import MappingParams
from teleoplab.validation import FloatArray, check_positive

METHODS = ("refined", "segments")


class VariableSimilaritySettings:
    """The settings the planar and the 3-D variable similarity share (see
    :class:`VariableSimilarity` for their meaning)."""

    name: ClassVar[str] = "variable-similarity"
    params_type: ClassVar[type[MappingParams]]  # the planar or the 3-D numbers
    fit_keywords: ClassVar[frozenset[str]] = frozenset({"recording_ids"})

    def __init__(
        self,
        method: str = "refined",
        *,
        rate_hz: float = 120.0,
        segment_s: float = 0.5,
        allow_fold: bool = False,
        workspace_radius_m: float | None = None,
    ) -> None:
        if method not in METHODS:
            raise ConfigError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
        self.method = method
        self.rate_hz = check_positive(rate_hz, "rate_hz")
        self.segment_s = check_positive(segment_s, "segment_s")
        if self.samples_per_segment < 3:
            raise ConfigError(
                f"a {segment_s} s segment at {rate_hz} Hz has fewer than 3 samples; "
                "lengthen segment_s"
            )
        self.allow_fold = bool(allow_fold)
        self.workspace_radius_m = (
            None if workspace_radius_m is None else check_positive(workspace_radius_m, "radius")
        )

    @property
    def samples_per_segment(self) -> int:
        return round(self.segment_s * self.rate_hz)

    def get_settings(self) -> dict[str, object]:
        return {
            "method": self.method,
            "rate_hz": self.rate_hz,
            "segment_s": self.segment_s,
            "allow_fold": self.allow_fold,
            "workspace_radius_m": self.workspace_radius_m,
        }

    def min_samples(self) -> int:
        return 3 * self.samples_per_segment

    @property
    def thinning_step(self) -> int:
        """The refinement first fits the rotation field on every n-th sample
        (``THINNED_RATE_HZ``)."""
        return max(1, int(self.rate_hz // vs_refine.THINNED_RATE_HZ))

    def accepted(
        self, start: FloatArray, refinement: vs_refine.Refinement | None
    ) -> tuple[FloatArray, vs_refine.Refinement | None]:
        """The numbers the fit keeps: the refinement's, unless they cannot be right.

        Eq. 2.4.6 has a limit it reaches only at infinity (a flat rotation field with the
        scale and the offset slopes growing together; docs/mapping.md, "The limit at
        infinity"). The refinement keeps the scale at the motion's centre within ten times
        the data's gain (:class:`~teleoplab.mapping.vs_refine.ScaleBound`), so it no longer
        walks there; this guard stays behind it so that every fit is one its own file
        accepts (:func:`~teleoplab.mapping.file_schema.check_plausible`) whatever the
        optimiser returns: at a gain above 10 the bound itself lies beyond the file's 100x
        scale. Refused numbers keep the segment-plane start (§2.4.4's own fit), and
        ``refinement_.rejected`` says why. A start that cannot be right either is a
        :class:`FitError`.
        """
        from teleoplab.mapping.file_schema import check_plausible

        def wrong(p: FloatArray) -> str:
            numbers = dict(zip(self.params_type.units(), map(float, p), strict=True))
            try:
                check_plausible(self.name, numbers)
            except FileFormatError as e:
                return str(e)
            return ""

        if refinement is not None and (why := wrong(refinement.params)):
            refinement = dataclasses.replace(refinement, rejected=why)
        if refinement is not None and not refinement.rejected:
            return refinement.params, refinement
        if why := wrong(start):
            raise FitError(f"the recordings do not determine a variable similarity: {why}")
        return start, refinement

    @staticmethod
    def recording_labels(recording_ids: ArrayLike | None, n: int) -> FloatArray | None:
        ids = None if recording_ids is None else np.asarray(recording_ids)
        if ids is not None and len(ids) != n:
            raise FitError(f"recording_ids has {len(ids)} labels for {n} samples")
        return ids


class VariableSimilarity(VariableSimilaritySettings, MotionMapping[VariableSimilarityParams]):
    """Position-dependent scale, rotation and offset, twelve parameters (2.4.4).

    Parameters
    ----------
    method:
        ``"refined"`` (default): the segment-plane fit, then nonlinear least squares of all
        twelve parameters on all samples. ``"segments"``: the dissertation's fit as written
        (biased when the field varies strongly; see :mod:`teleoplab.mapping.bias`).
    rate_hz:
        Sampling rate of the matched streams in [Hz] (120 Hz motion capture, 3.2.2).
    segment_s:
        Segment length in [s] (half a second, 2.4.4).
    allow_fold:
        Accept a fit that folds the human workspace (not one-to-one). Refused by default: it
        would send the robot somewhere the operator cannot undo.
    workspace_radius_m:
        Radius of the semicircle on which folding is checked, in [m] (the human's arm
        length); by default the farthest human sample from the shoulder.
    """

    params_type: ClassVar[type[MappingParams]] = VariableSimilarityParams
    _fold_check: FoldCheck | None = None  # made on first use
    _fold_inputs: tuple[VariableSimilarityParams, float] | None = None  # (field, radius m)

    def _fit_params(
        self,
        human: FloatArray,
        robot: FloatArray,
        *,
        recording_ids: ArrayLike | None = None,
        **_: object,
    ) -> VariableSimilarityParams:
        ids = self.recording_labels(recording_ids, len(human))
        with single_blas_thread():
            start = vs_segments.fit_segments(human, robot, self.samples_per_segment, ids)
            refinement = (
                vs_refine.refine(human, robot, start, max_step=self.thinning_step)
                if self.method == "refined"
                else None
            )
            p, refinement = self.accepted(start, refinement)
            params = VariableSimilarityParams.from_vector(p)
            self._refuse_fold(params, human)
        # only a fit that is accepted replaces what the model learned before
        self.segment_params_ = VariableSimilarityParams.from_vector(start)
        if refinement is not None:
            self.refinement_ = refinement
        else:
            self.__dict__.pop("refinement_", None)
        return params

    @property
    def fold_check_(self) -> FoldCheck:
        """The fold check of the fitted field (computed on first use when folds are allowed)."""
        check = self._fold_check
        if check is None:
            if self._fold_inputs is None:
                raise AttributeError("fold_check_: the model was not fitted here")
            params, radius = self._fold_inputs
            check = check_bijective(VariableSimilarity.from_params(params), radius)
            self._fold_check = check
        return check

    def _refuse_fold(self, params: VariableSimilarityParams, human: FloatArray) -> None:
        radius = self.workspace_radius_m or float(np.max(np.hypot(human[:, 0], human[:, 1])))
        self._fold_inputs = (params, radius)
        self._fold_check = None
        if self.allow_fold:
            return  # nothing to refuse; the check is made only if someone reads it
        if not self.fold_check_.bijective:
            raise FitError(
                f"the fitted variable similarity folds the {radius:.2f} m workspace "
                f"({self.fold_check_.reason()}), so the robot could go where the operator "
                "cannot undo; record more varied motion, or pass allow_fold=True "
                "(--allow-fold) to accept it"
            )

    def _transform_array(self, p: VariableSimilarityParams, xy: FloatArray) -> FloatArray:
        return vs_field.field(np.asarray(p.as_vector()), xy)

    def _point(self, p: VariableSimilarityParams, x: float, y: float) -> tuple[float, float]:
        s = p.a_s_per_m * x + p.b_s_per_m * y + p.c_s
        theta = p.a_theta_rad_per_m * x + p.b_theta_rad_per_m * y + p.c_theta_rad
        c, sn = math.cos(theta), math.sin(theta)
        return (
            s * (c * x - sn * y) + p.a_gx * x + p.b_gx * y + p.c_gx_m,
            s * (sn * x + c * y) + p.a_gy * x + p.b_gy * y + p.c_gy_m,
        )

    def _jacobian_array(self, p: VariableSimilarityParams, xy: FloatArray) -> FloatArray:
        return vs_field.jacobian_xy(np.asarray(p.as_vector()), xy)


__all__ = ["METHODS", "VariableSimilarity", "VariableSimilaritySettings"]
