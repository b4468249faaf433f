"""Per-trial metric tables of a synthetic targeting study with effects planted on purpose."""

from __future__ import annotations

import numpy as np
import pandas as pd

from teleoplab.analysis.reach_score import METRIC_NAMES

MAPPINGS = ("cartesian", "population", "individual")


def trial_table(
    seed: int,
    *,
    n_subjects: int = 12,
    n_trials: int = 40,
    effect_sd: dict[str, float] | None = None,
) -> pd.DataFrame:
    """Each metric ~ N(subject offset, 1) per trial, plus ``effect_sd[metric]`` under cartesian.

    The planted shift is in units of the per-trial SD; subjects differ by N(0, 1) offsets.
    """
    rng = np.random.default_rng(seed)
    effect_sd = effect_sd or {}
    rows = []
    for s in range(n_subjects):
        offsets = rng.normal(0.0, 1.0, len(METRIC_NAMES))
        for mapping in MAPPINGS:
            values = offsets + rng.normal(0.0, 1.0, (n_trials, len(METRIC_NAMES)))
            if mapping == "cartesian":
                values += np.array([effect_sd.get(m, 0.0) for m in METRIC_NAMES])
            for i, v in enumerate(values):
                rows.append(
                    {
                        "subject": f"s{s:02d}",
                        "mapping": mapping,
                        "set": i // 14 + 1,
                        "index": i,
                        "target_x_m": 0.0,
                        "target_y_m": 0.5,
                        "start_x_m": 0.0,
                        "start_y_m": 0.4,
                        **dict(zip(METRIC_NAMES, v, strict=True)),
                        "threshold_m_s": 0.002,
                        "error": "",
                    }
                )
    return pd.DataFrame(rows)
