"""Marker positions to the right-shoulder frame (2.3, 3.2.3).

2.3: "a right-handed reference frame with its origin at the center of rotation of the right
shoulder. The X-axis ... is directed from the left shoulder to the right shoulder, the Y-axis
points out from the chest, and the Z-axis points up." Per capture frame:

- origin: the right-shoulder marker (``RSHO``, over the acromion, close above the joint's
  centre; a vertical offset does not change the planar position, a horizontal one can be given
  as ``origin_offset_m`` in the shoulder frame);
- X: the horizontal part of ``RSHO - LSHO``, normalised;
- Z: the lab's vertical (``lab_up_axis``, Vicon's default ``+z``);
- Y: ``Z x X``, which points out of the chest for a person facing +Y.

The hand is the hand marker (2.2: "the marker on the wrist by the base of the thumb", Vicon
Plug-in Gait ``RWRA``; in chapter 3 the handle's marker pattern). A frame where any of the three
markers is occluded gives NaN.

With a rigid body on the hand (5.2.3, :mod:`teleoplab.calibration.rigid_body`) the hand also
has an orientation: the body's lab-frame rotation expressed in the shoulder frame of the same
capture frame, ``R_shoulder = A R_lab`` with ``A``'s rows the frame's X, Y, Z axes in lab
coordinates; a unit quaternion, scalar first ``(w, x, y, z)``, ``w >= 0``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplab.calibration.rigid_body import RigidBody
from teleoplab.calibration.streams import HandStream, MarkerStream
from teleoplab.errors import ConfigError, InputError
from teleoplab.validation import FloatArray

_AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0),
         "+z": (0, 0, 1), "-z": (0, 0, -1)}  # fmt: skip


@dataclass(frozen=True)
class MarkerNames:
    """Which markers define the shoulder frame and the hand (Vicon Plug-in Gait defaults)."""

    left_shoulder: str = "LSHO"
    right_shoulder: str = "RSHO"
    hand: str = "RWRA"

    @classmethod
    def from_dict(cls, d: Mapping[str, str] | None) -> MarkerNames:
        d = dict(d or {})
        unknown = set(d) - {"left_shoulder", "right_shoulder", "hand"}
        if unknown:
            raise ConfigError(f"unknown marker roles {sorted(unknown)}")
        return cls(**d)

    def to_dict(self) -> dict[str, str]:
        return {"left_shoulder": self.left_shoulder, "right_shoulder": self.right_shoulder,
                "hand": self.hand}  # fmt: skip


def up_vector(lab_up_axis: str) -> FloatArray:
    """Unit vector of the lab's vertical, from ``"+z"``, ``"+y"``, ... ."""
    try:
        return np.asarray(_AXES[lab_up_axis], dtype=np.float64)
    except KeyError:
        raise ConfigError(
            f"lab_up_axis must be one of {sorted(_AXES)}, got {lab_up_axis!r}"
        ) from None


def hand_in_shoulder_frame(
    markers: MarkerStream,
    names: MarkerNames = MarkerNames(),
    *,
    lab_up_axis: str = "+z",
    origin_offset_m: tuple[float, float] = (0.0, 0.0),
    rigid_body: RigidBody | None = None,
) -> HandStream:
    """The hand marker in the right-shoulder frame, frame by frame (NaN where occluded), and
    with ``rigid_body`` the hand's orientation in that frame (NaN where it cannot be fitted)."""
    markers.require(names.left_shoulder, names.right_shoulder, names.hand)
    up, rsho, x_axis, y_axis = _shoulder_axes(markers, names, lab_up_axis)
    rel = markers.positions_m[names.hand] - rsho
    xy = np.column_stack((np.sum(rel * x_axis, axis=1), np.sum(rel * y_axis, axis=1)))
    quat = None
    if rigid_body is not None:
        quat = _in_shoulder_frame(rigid_body.poses(markers).quat_wxyz, x_axis, y_axis, up)
    return HandStream(markers.t_s.copy(), xy - np.asarray(origin_offset_m), quat)


def _in_shoulder_frame(
    quat_lab: FloatArray, x_axis: FloatArray, y_axis: FloatArray, up: FloatArray
) -> FloatArray:
    """Lab-frame orientations ``(n, 4)`` in each frame's shoulder axes (NaN stays NaN)."""
    axes = np.stack((x_axis, y_axis, np.broadcast_to(up, x_axis.shape)), axis=1)  # rows
    ok = np.isfinite(quat_lab).all(axis=1) & np.isfinite(axes).all(axis=(1, 2))
    out = np.full_like(quat_lab, np.nan)
    if ok.any():
        lab = Rotation.from_quat(quat_lab[ok], scalar_first=True)
        out[ok] = (Rotation.from_matrix(axes[ok]) * lab).as_quat(canonical=True, scalar_first=True)
    return out


def _shoulder_axes(
    markers: MarkerStream, names: MarkerNames, lab_up_axis: str
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The lab's up, the right shoulder marker and the frame's X and Y axes, per frame."""
    up = up_vector(lab_up_axis)
    lsho, rsho = markers.positions_m[names.left_shoulder], markers.positions_m[names.right_shoulder]
    across = rsho - lsho
    across -= np.outer(across @ up, up)  # horizontal part
    width = np.linalg.norm(across, axis=1)
    ok = width > 0.05
    if not (ok | np.isnan(width)).all():
        raise InputError(
            f"shoulder markers {names.left_shoulder!r} and {names.right_shoulder!r} are less than "
            "5 cm apart horizontally in some frames; check the marker labels and lab_up_axis"
        )
    x_axis = across / np.where(ok, width, np.nan)[:, None]
    y_axis = np.cross(up, x_axis)
    return up, rsho, x_axis, y_axis


__all__ = ["MarkerNames", "hand_in_shoulder_frame", "up_vector"]
