"""A rigid body's pose from its markers (5.2.3): a weighted Kabsch fit, frame by frame.

5.2.3: five markers on the wearable haptic device and a sixth on the wrist; "All six markers
were used to track the device's orientation" and the wrist marker gave "the X, Y, and Z
position of the user's hand". Any set of three or more non-collinear markers fixed to one body
(a marker triad, the handle pattern of 3.3.1) works the same way.

Conventions (docs/recording.md, "Rigid bodies"):

- the **body frame** is the markers' reference shape with its origin at ``origin`` (the wrist
  marker): given as ``reference_m`` (marker -> body-frame position [m]), or by default the
  first capture frame where every marker is seen, with the lab's axes, so the orientation is
  relative to the initial one, as 5.2.3's frame is centred at the hand's initial pose;
- a **pose** ``(R, p)`` maps body-frame points into the lab frame, ``x_lab = R x_body + p``;
  ``p`` is the origin marker's fitted position [m] (so an occluded wrist marker still has one);
- ``R`` as a **unit quaternion, scalar first** ``(w, x, y, z)`` (MuJoCo's convention, that of
  :class:`teleoplab.runtime.readings.HandSample`), ``w >= 0`` (scipy's canonical form).

The fit is the Kabsch/Umeyama least-squares rotation, the problem
:meth:`scipy.spatial.transform.Rotation.align_vectors` solves, here for all frames at once:
a frame's occluded markers get weight 0, so each frame uses the markers it sees. A frame whose
seen markers are fewer than three, or nearly collinear (spread off their best line below
``min_spread_m``), has no orientation (NaN).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.calibration.streams import MarkerStream
from teleoplab.errors import InputError
from teleoplab.validation import FloatArray

MIN_MARKERS = 3


@dataclass(frozen=True, eq=False)
class PoseStream:
    """A body's poses: ``t_s (n,)``, ``position_m (n, 3)`` and ``quat_wxyz (n, 4)`` in the
    lab frame, ``rms_m (n,)`` the fit's residual per marker; NaN rows where not fitted."""

    t_s: FloatArray
    position_m: FloatArray
    quat_wxyz: FloatArray
    rms_m: FloatArray

    def __len__(self) -> int:
        return len(self.t_s)


@dataclass(frozen=True)
class RigidBody:
    """Markers fixed on one body (``markers``, three or more), the one whose position is the
    body's (``origin``), and optionally their shape in the body frame (``reference_m`` [m]).

    ``min_spread_m``: the least RMS distance of the seen markers from their best-fit line for
    a frame's orientation to count as defined [m]; 5 mm is this module's choice (a device's
    markers span centimetres), not a published figure."""

    markers: tuple[str, ...]
    origin: str
    reference_m: Mapping[str, tuple[float, float, float]] | None = None
    min_spread_m: float = 0.005
    _shape: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = tuple(str(m) for m in self.markers)
        object.__setattr__(self, "markers", names)
        if len(set(names)) != len(names) or len(names) < MIN_MARKERS:
            raise InputError(
                f"a rigid body needs {MIN_MARKERS} or more distinct markers, got {list(names)}"
            )
        if self.origin not in names:
            raise InputError(f"the rigid body's origin {self.origin!r} is not one of {list(names)}")
        if not (np.isfinite(self.min_spread_m) and self.min_spread_m > 0):
            raise InputError(f"min_spread_m must be positive, got {self.min_spread_m!r}")
        if self.reference_m is not None:
            missing = [m for m in names if m not in self.reference_m]
            if missing:
                raise InputError(f"the rigid body's reference_m lacks markers {missing}")
            shape = np.array([self.reference_m[m] for m in names], dtype=np.float64)
            if shape.shape != (len(names), 3) or not np.isfinite(shape).all():
                raise InputError("the rigid body's reference_m must give each marker 3 numbers")
            self._check_spread(shape, "reference_m")
            object.__setattr__(self, "_shape", shape - shape[names.index(self.origin)])

    def _check_spread(self, points: FloatArray, where: str) -> None:
        centred = points - points.mean(axis=0)
        second = np.linalg.svd(centred, compute_uv=False)[1] / np.sqrt(len(points))
        if not second >= self.min_spread_m:
            raise InputError(
                f"the rigid body's markers {list(self.markers)} are collinear in {where} (spread "
                f"{second * 1e3:.1f} mm off their line, need {self.min_spread_m * 1e3:.1f} mm): "
                "an orientation needs three markers not on one line"
            )

    def shape_m(self, stream: MarkerStream) -> FloatArray:
        """The markers in the body frame ``(k, 3)`` [m]: ``reference_m``, or the first frame of
        ``stream`` that sees them all, with the lab's axes and the origin marker at 0."""
        if self.reference_m is not None:
            return self._shape
        seen = self._observed(stream)
        full = np.flatnonzero(np.isfinite(seen).all(axis=(1, 2)))
        if not len(full):
            raise InputError(
                f"the rigid body's markers {list(self.markers)} are never all seen in one frame; "
                "give their shape as rigid_body.reference_m"
            )
        first = seen[full[0]]
        self._check_spread(first, f"frame {full[0]}")
        return first - first[self.markers.index(self.origin)]

    def _observed(self, stream: MarkerStream) -> FloatArray:
        missing = [m for m in self.markers if m not in stream.positions_m]
        if missing:
            raise InputError(
                f"the rigid body's markers {missing} are not in the recording; found "
                f"{sorted(stream.positions_m)}"
            )
        return np.stack([stream.positions_m[m] for m in self.markers], axis=1)  # (n, k, 3)

    def poses(self, stream: MarkerStream) -> PoseStream:
        """The body's pose in every frame of ``stream`` (lab frame; NaN where undefined)."""
        shape = self.shape_m(stream)
        position, quat, rms = fit_poses(shape, self._observed(stream), self.min_spread_m)
        if not np.isfinite(quat).any():
            raise InputError(
                f"the rigid body's markers {list(self.markers)} never show three non-collinear "
                "markers in one frame: no orientation can be fitted"
            )
        return PoseStream(stream.t_s.copy(), position, quat, rms)


def fit_poses(
    shape_m: FloatArray, observed_m: FloatArray, min_spread_m: float = 0.005
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Least-squares rigid poses of a body-frame ``shape_m (k, 3)`` onto ``observed_m
    (n, k, 3)`` (NaN = not seen): the body origin's position ``(n, 3)``, ``quat_wxyz (n, 4)``
    and the RMS residual ``(n,)`` [m], NaN for frames with too few or collinear markers.

    Kabsch's SVD of the weighted cross-covariance with the reflection removed, frame by frame
    in one batched :func:`numpy.linalg.svd` (the solution of
    :meth:`scipy.spatial.transform.Rotation.align_vectors` for each frame's seen markers)."""
    seen = np.asarray(np.isfinite(observed_m).all(axis=2))  # (n, k)
    w: FloatArray = seen.astype(np.float64)
    count: FloatArray = w.sum(axis=1)
    obs: FloatArray = np.where(seen[..., None], observed_m, 0.0)
    safe = np.maximum(count, 1.0)[:, None]
    obs_c: FloatArray = obs.sum(axis=1) / safe  # (n, 3) centroids of the seen markers
    ref_c: FloatArray = (w @ shape_m) / safe
    a = (obs - obs_c[:, None]) * w[..., None]  # (n, k, 3), 0 for unseen markers
    b = (shape_m[None] - ref_c[:, None]) * w[..., None]
    h = np.einsum("nki,nkj->nij", a, b)  # sum over markers of obs (x) ref
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(u @ vt))
    d[d == 0] = 1.0
    u[:, :, 2] *= d[:, None]
    r = u @ vt  # (n, 3, 3): x_obs - obs_c = R (x_ref - ref_c)
    singular = np.asarray(np.linalg.svd(b, compute_uv=False), dtype=np.float64)  # (n, 3)
    spread = singular[:, 1] / np.sqrt(safe[:, 0])
    ok = (count >= MIN_MARKERS) & (spread >= min_spread_m)
    position = obs_c - np.einsum("nij,nj->ni", r, ref_c)  # where the body origin (0) goes
    resid = a - np.einsum("nij,nkj->nki", r, b)  # 0 for unseen markers (a, b are)
    rms = np.sqrt((resid**2).sum(axis=(1, 2)) / safe[:, 0])
    quat = np.full((len(r), 4), np.nan)
    if ok.any():
        quat[ok] = Rotation.from_matrix(r[ok]).as_quat(canonical=True, scalar_first=True)
    position[~ok] = np.nan
    rms[~ok] = np.nan
    return position, quat, rms


def rigid_body_from(doc: Mapping[str, Any] | None) -> RigidBody | None:
    """A :class:`RigidBody` from a recording's ``rigid_body`` metadata, as
    :class:`~teleoplab.calibration.recording_schema.RigidBodyDoc` checked it (None: no body)."""
    if not doc:
        return None
    ref = doc.get("reference_m")
    return RigidBody(
        markers=tuple(str(m) for m in doc["markers"]),
        origin=str(doc["origin"]),
        reference_m=ref if isinstance(ref, Mapping) else None,
        min_spread_m=float(doc.get("min_spread_m", 0.005)),
    )


__all__ = ["MIN_MARKERS", "PoseStream", "RigidBody", "fit_poses", "rigid_body_from"]
