"""Thin-plate warp benchmarks (issue 20, item 6).

- fitting the warp, with its 5-fold cross-validation of the smoothing over segments, on
  8 recordings × 60 s × 120 Hz = 57,600 matched samples (target ≤ 2 s);
- one point through it, ``transform_point(x, y)`` (the tabulated bilinear grid; ≤ 5 µs);
- the two theory-based mappings' fits on the same samples, for comparison;
- the grid's stated interpolation error bound and the largest error measured against the
  untabulated spline on 20,000 random workspace points.

Run: ``python bench/warp.py [--json]``.
"""

from __future__ import annotations

import os

import numpy as np

from _harness import emit, parse_args
from mapping import _median_s, _per_call_us
from teleoplab.mapping import make_model, population_mapping
from teleoplab.mapping.synthetic import synthetic_recordings


def main() -> None:
    args = parse_args(__doc__ or "")
    rec = synthetic_recordings(population_mapping(), n_recordings=8, duration_s=60, seed=0)
    h, r, ids = rec.human_xy_m, rec.robot_xy_m, rec.recording_ids
    figures: dict[str, float] = {"samples": float(len(h)), "load_average_1min": os.getloadavg()[0]}
    warp = make_model("warp").fit(h, r, recording_ids=ids)  # warm-up
    wall, cpu = _median_s(lambda: warp.fit(h, r, recording_ids=ids), repeats=5)
    figures["fit_warp_cv_s"] = wall
    figures["fit_warp_cv_cpu_s"] = cpu
    details = warp.details()
    figures["warp_centres"] = float(details["n_centres"])
    figures["warp_smoothing"] = float(details["smoothing"])
    figures["transform_point_warp_us"] = _per_call_us(lambda: warp.transform_point(0.1, 0.4))
    pts = np.random.default_rng(1).uniform([-0.3, 0.15], [0.3, 0.55], size=(20_000, 2))
    figures["grid_error_bound_mm"] = 1e3 * warp.grid().error_bound_m()
    figures["grid_error_max_mm"] = 1e3 * float(np.abs(warp.transform(pts) - warp.exact(pts)).max())
    for name in ("distance-underestimation", "inertia-anisotropy"):
        model = make_model(name)
        wall, cpu = _median_s(lambda m=model: m.fit(h, r), repeats=3)
        figures[f"fit_{name.replace('-', '_')}_ms"] = 1e3 * wall
    targets = {"fit_warp_cv_s": "<= 2", "transform_point_warp_us": "<= 5"}
    emit("thin-plate warp (issue 20)", figures, targets, as_json=args.json)


if __name__ == "__main__":
    main()
