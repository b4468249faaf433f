"""The hand's orientation as the runtime carries it: a unit quaternion, scalar first.

:class:`teleoplab.runtime.readings.HandSample` holds ``quat_wxyz = (w, x, y, z)``, MuJoCo's
order (scipy's ``scalar_first=True``), in the frame of the sample's position; None for a
position-only tracker. A tracker reads four numbers off a wire or a file; this is where they
become that tuple, or are refused as not an orientation.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

Quaternion = tuple[float, float, float, float]
#: its fields in session logs, files and LSL channel labels, in this order
QUAT_FIELDS = ("qw", "qx", "qy", "qz")

#: how far from 1 a received quaternion's norm may be (float32 transport, a few printed
#: digits) before it is taken for a broken sample rather than rounding
NORM_TOLERANCE = 1e-3


def unit_quaternion(values: Iterable[float]) -> Quaternion | None:
    """``(w, x, y, z)`` renormalised, or None if it is not finite or its norm is not 1 within
    :data:`NORM_TOLERANCE` (a lost rigid body, a wrong channel)."""
    w, x, y, z = (float(v) for v in values)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if not (math.isfinite(norm) and abs(norm - 1.0) < NORM_TOLERANCE):
        return None
    return (w / norm, x / norm, y / norm, z / norm)


def yaw_quaternion(yaw_rad: float) -> Quaternion:
    """The rotation by ``yaw_rad`` about the frame's vertical (+z), scalar first."""
    half = 0.5 * yaw_rad
    return (math.cos(half), 0.0, 0.0, math.sin(half))


__all__ = ["NORM_TOLERANCE", "QUAT_FIELDS", "Quaternion", "unit_quaternion", "yaw_quaternion"]
