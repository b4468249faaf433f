"""3-D motion-mapping benchmarks (issue 17, item 6: mappings beyond the dissertation, 6.2).

- fitting each 3-D model on 8 recordings × 60 s × 120 Hz = 57,600 matched samples (hand loops
  in 3-D, robot = a known 3-D variable similarity + 5 mm white noise: the planar bench's data
  with a z axis, ``teleoplab.mapping.synthetic``);
- one 3-D point through the variable similarity: per point of a batched ``transform`` of
  10^4 and 10^6 points (the numpy path), and one ``transform_point(x, y, z)`` (the math path);
- the fold check and the geometry of the fitted field over a 0.65 m arm's half-ball.

Wall-clock figures are medians; the ``_cpu_`` ones are process CPU time, what the code costs
on a machine shared with other jobs. Run: ``python bench/mapping3d.py [--json]``.
"""

from __future__ import annotations

import os

import numpy as np

from _harness import emit, parse_args
from mapping import _median_s, _per_call_us  # the planar bench's timers
from teleoplab.mapping import (
    VariableSimilarity3D,
    VariableSimilarity3DParams,
    make_model,
    population_mapping,
)
from teleoplab.mapping.geometry3d import analyze3d
from teleoplab.mapping.synthetic import synthetic_recordings


def true_field() -> VariableSimilarity3D:
    """Table 3.1's planar field lifted to 3-D, with z slopes, tilts and a vertical offset."""
    p = np.array(VariableSimilarity3DParams.from_planar(population_mapping().params_).as_vector())
    p[[2, 6, 7, 8, 14, 19, 24, 26, 27]] += [0.2, 0.3, 0.05, 0.1, 0.1, -0.05, 0.1, 0.9, 0.02]
    return VariableSimilarity3D.from_params(VariableSimilarity3DParams.from_vector(p))


def main() -> None:
    args = parse_args(__doc__ or "")
    rec = synthetic_recordings(true_field(), n_recordings=8, duration_s=60, seed=0)
    h, r, ids = rec.human_xy_m, rec.robot_xy_m, rec.recording_ids
    figures: dict[str, float] = {"samples": float(len(h)), "load_average_1min": os.getloadavg()[0]}
    fitted = {}
    for name, settings, kwargs in (
        ("cartesian", {}, {"arm_lengths_m": (0.65, 1.0)}),
        ("similarity", {}, {}),
        ("affine", {}, {}),
        ("variable-similarity", {"method": "segments"}, {"recording_ids": ids}),
        ("variable-similarity", {}, {"recording_ids": ids}),
    ):
        label = name if settings.get("method") != "segments" else "variable-similarity-segments"
        model = make_model(name, 3, **settings)
        model.fit(h, r, **kwargs)  # warm-up
        wall, cpu = _median_s(lambda m=model, kw=kwargs: m.fit(h, r, **kw), repeats=7)
        key = label.replace("-", "_")
        figures[f"fit_3d_{key}_ms"] = 1e3 * wall
        figures[f"fit_3d_{key}_cpu_ms"] = 1e3 * cpu
        fitted[label] = model
    vs = fitted["variable-similarity"]
    truth = true_field()
    figures["fit_3d_variable_similarity_rms_error_mm"] = 1e3 * float(
        np.sqrt(((vs.transform(h) - truth.transform(h)) ** 2).sum(axis=1).mean())
    )
    figures["fit_3d_variable_similarity_evaluations"] = float(vs.refinement_.evaluations)
    rng = np.random.default_rng(0)
    for n, label in ((10_000, "1e4"), (1_000_000, "1e6")):
        batch = rng.uniform([-0.6, 0.0, -0.3], [0.6, 0.6, 0.3], size=(n, 3))
        vs.transform(batch)
        wall, cpu = _median_s(lambda b=batch: vs.transform(b), 7 if n < 10**6 else 5)
        figures[f"batch_{label}_per_point_us"] = 1e6 * wall / n
        figures[f"batch_{label}_per_point_cpu_us"] = 1e6 * cpu / n
    figures["transform_point_3d_variable_similarity_us"] = _per_call_us(
        lambda: vs.transform_point(0.1, 0.4, 0.05)
    )
    figures["transform_point_3d_similarity_us"] = _per_call_us(
        lambda: fitted["similarity"].transform_point(0.1, 0.4, 0.05)
    )
    wall, cpu = _median_s(lambda: analyze3d(vs, 0.65), 5)
    figures["geometry_3d_ms"] = 1e3 * wall
    figures["geometry_3d_cpu_ms"] = 1e3 * cpu
    targets = {
        "fit_3d_variable_similarity_ms": "<= 100",
        "fit_3d_variable_similarity_cpu_ms": "<= 100",
        "batch_1e4_per_point_us": "<= 2",
        "batch_1e6_per_point_us": "<= 2",
        "batch_1e6_per_point_cpu_us": "<= 2",
    }
    emit("3-D motion mappings (issue 17)", figures, targets, as_json=args.json)


if __name__ == "__main__":
    main()
