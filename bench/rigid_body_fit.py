"""The hand's rigid-body fit (5.2.3, ``teleoplab.calibration.rigid_body``): how long importing a
recording's orientation takes.

Six markers (the device's five and the wrist marker) over 57,600 capture frames (8 min at
Vicon's 120 Hz), one marker in seven frames occluded, posed by random rotations: the batched
weighted Kabsch fit (``RigidBody.poses``), against scipy's ``Rotation.align_vectors`` called
frame by frame (what a per-frame loop would cost) on a tenth of the frames. No target: the
issue names none; the figures say whether a long recording imports in seconds.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from _harness import emit, parse_args
from teleoplab.calibration.rigid_body import RigidBody
from teleoplab.calibration.streams import MarkerStream

FRAMES = 57_600
SHAPE_M = np.array([[0.04, 0.02, 0.03], [0.07, -0.01, 0.04], [0.05, -0.03, 0.01],
                    [0.09, 0.02, 0.02], [0.06, 0.0, 0.06], [0.0, 0.0, 0.0]])  # fmt: skip
NAMES = ("DEV1", "DEV2", "DEV3", "DEV4", "DEV5", "RWRA")


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    rng = np.random.default_rng(0)
    rot = Rotation.random(FRAMES, random_state=1)
    where = rng.normal(0.0, 0.3, (FRAMES, 3))
    observed = np.einsum("nij,kj->nki", rot.as_matrix(), SHAPE_M) + where[:, None]
    observed[::7, 1] = np.nan
    per_marker = dict(zip(NAMES, observed.transpose(1, 0, 2), strict=True))
    stream = MarkerStream(np.arange(FRAMES) / 120.0, per_marker)
    body = RigidBody(NAMES, "RWRA", dict(zip(NAMES, map(tuple, SHAPE_M), strict=True)))
    start = time.perf_counter()
    poses = body.poses(stream)
    batched_s = time.perf_counter() - start
    error = np.abs(poses.quat_wxyz - rot.as_quat(canonical=True, scalar_first=True)).max()
    n_loop = FRAMES // 10
    start = time.perf_counter()
    for k in range(n_loop):
        seen = np.isfinite(observed[k]).all(axis=1)
        a, b = observed[k][seen], SHAPE_M[seen]
        Rotation.align_vectors(a - a.mean(0), b - b.mean(0))
    loop_s = (time.perf_counter() - start) * FRAMES / n_loop
    figures = {
        "fit_57600_frames_s": batched_s,
        "fit_per_frame_us": 1e6 * batched_s / FRAMES,
        "align_vectors_loop_57600_frames_s": loop_s,
        "max_quat_error": error,
    }
    emit("rigid-body fit: 6 markers, 57,600 frames", figures, as_json=args.json)


if __name__ == "__main__":
    main()
