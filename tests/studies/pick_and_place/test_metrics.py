"""Pick-and-place analysis on synthetic session logs whose metrics are known by construction:
the metrics recover what was put in, outliers are blanked per metric, the three-factor rANOVA
finds a planted effect (and not a missing one), and events are summed as Table 5.2."""

from __future__ import annotations

import zlib
from itertools import product
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from teleoplab.io.sessionlog import SessionLogWriter, read_session
from teleoplab.studies.pick_and_place.metrics import FACTORS, METRICS, trial_table
from teleoplab.studies.pick_and_place.protocol import session_streams
from teleoplab.studies.pick_and_place.statistics import (
    event_table,
    remove_outliers,
    rm_anova_table,
)
from teleoplab.studies.pick_and_place.trial import GRIPPER_FIELDS

CLOSE_SPEED = 0.03  # m/s, robot closing before contact
CONTACT_T = 1.0  # s after the trial start: both pads above threshold
STOP_AFTER = 0.2  # s: commanded aperture stops closing this long after contact
HOLD_S = 3.0
GRIP_N = 8.0


def _gripper_rows(t0: float, grip_n: float) -> np.ndarray:
    t = np.arange(0.0, 5.0, 0.01)
    robot = np.where(t < CONTACT_T, 0.08 - CLOSE_SPEED * t, 0.08 - CLOSE_SPEED * CONTACT_T)
    setpoint = np.where(
        t < CONTACT_T + STOP_AFTER,
        0.08 - CLOSE_SPEED * t,
        0.08 - CLOSE_SPEED * (CONTACT_T + STOP_AFTER),
    )
    holding = (t >= CONTACT_T) & (t <= CONTACT_T + HOLD_S)
    pad = np.where(holding, grip_n / 2, 0.0)
    cols = {f: np.zeros_like(t) for f in GRIPPER_FIELDS}
    cols.update(
        robot_aperture_m=robot,
        human_aperture_m=robot - 0.004,
        setpoint_m=setpoint,
        pressure_index_n=pad,
        pressure_thumb_n=pad,
        grip_force_n=2 * pad,
        object_lift_m=np.where(t > CONTACT_T + 0.5, 0.05, 0.0),
    )
    return np.column_stack([t0 + t, *[cols[f] for f in GRIPPER_FIELDS]])


def _write(path: Path, subject: str, grip_effect_n: float, events: dict[str, int]) -> None:
    with SessionLogWriter(path, {"subject": subject, "group": "block"}) as log:
        for spec in session_streams(False):
            log.add_stream(spec)
        t = 0.0
        # crc32, not hash(): str hashes are salted per process (PYTHONHASHSEED), which made the
        # noise, and so which trials are outliers, change from run to run
        rng = np.random.default_rng(zlib.crc32(subject.encode()))
        for b, (g, c, v) in enumerate(product((False, True), repeat=3)):
            log.event(
                t,
                "block_start",
                {
                    "block": b,
                    "label": f"condition {b + 1}",
                    "grip": g,
                    "contact": c,
                    "vibration": v,
                    "controller": "switching",
                },
            )
            for i in range(2):
                grip = GRIP_N + (grip_effect_n if g else 0.0) + rng.normal(0, 0.2)
                rows = _gripper_rows(t, grip)
                log.event(t, "trial_start", {"block": b, "trial": i, "from": "white", "to": "blue"})
                log.write_block("gripper", rows[:, 0], rows[:, 1:])
                plat_t = t + np.arange(0, 5.0, 0.001)
                log.write_block("platform", plat_t, np.zeros((len(plat_t), 5)))
                for kind, n in events.items():
                    for _ in range(n if c else 0):
                        log.event(t + 2.0, kind, {"block": b, "trial": i})
                t += 5.0
                log.event(t, "trial_end", {"block": b, "trial": i, "completed": True})
            t += 1.0


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> pd.DataFrame:
    root = tmp_path_factory.mktemp("pp")
    tables = []
    for k in range(4):
        path = root / f"S{k}.mcap"
        _write(path, f"S{k}", grip_effect_n=-3.0, events={"drop": 1})
        tables.append(trial_table(read_session(path)))
    return pd.concat(tables, ignore_index=True)


def test_metrics_recover_what_was_built_in(study: pd.DataFrame) -> None:
    row = study.iloc[0]
    assert row["closing_speed_m_s"] == pytest.approx(CLOSE_SPEED, rel=0.02)
    assert row["reaction_time_s"] == pytest.approx(STOP_AFTER, abs=0.02)
    assert row["trial_time_s"] == pytest.approx(HOLD_S, abs=0.02)
    assert row["average_control_error_m"] == pytest.approx(0.004, abs=1e-6)
    off = study[~study["grip"]]["peak_grip_force_n"].mean()
    on = study[study["grip"]]["peak_grip_force_n"].mean()
    assert off == pytest.approx(GRIP_N, abs=0.3)
    assert on == pytest.approx(GRIP_N - 3.0, abs=0.3)


def test_rm_anova_finds_the_planted_effect_only(study: pd.DataFrame) -> None:
    table = rm_anova_table(study, values=("peak_grip_force_n",)).set_index("factor")
    assert table.loc["grip", "p"] < 1e-3
    assert table.loc["grip", "change_on_minus_off"] == pytest.approx(-3.0, abs=0.3)
    assert table.loc["contact", "p"] > 0.01
    assert table.loc["vibration", "p"] > 0.01


def test_every_p_has_its_greenhouse_geisser_p_and_effect_size(study: pd.DataFrame) -> None:
    import pingouin as pg

    from teleoplab.studies.pick_and_place.statistics import subject_means

    table = rm_anova_table(study, values=("peak_grip_force_n",)).set_index("factor")
    means = subject_means(study, "peak_grip_force_n")
    grip = means.groupby(["subject", "grip"], as_index=False)["peak_grip_force_n"].mean()
    holds, *_, p_mauchly = pg.sphericity(grip, dv="peak_grip_force_n", within="grip",
                                         subject="subject")  # fmt: skip
    eps = pg.epsilon(grip, dv="peak_grip_force_n", within="grip", subject="subject")
    assert holds and p_mauchly == 1.0 and eps == 1.0  # two levels: sphericity by construction
    assert (table["epsilon_gg"] == 1.0).all() and (table["p_gg"] == table["p"]).all()
    f, eta = table.loc["grip", "F"], table.loc["grip", "partial_eta_sq"]
    n = table.loc["grip", "subjects"]
    assert eta == pytest.approx(f / (f + (n - 1)), rel=1e-12) and 0.9 < eta < 1.0


def test_outliers_are_blanked_per_metric(study: pd.DataFrame) -> None:
    first = study[study["condition"] == study["condition"].iloc[0]]
    # plant in the trial whose grip force is nearest its condition's mean, so that metric is
    # surely not an outlier itself (whatever the noise drew)
    row = (first["peak_grip_force_n"] - first["peak_grip_force_n"].mean()).abs().idxmin()
    planted = study.copy()
    planted.loc[row, "trial_time_s"] = 100.0
    cleaned = remove_outliers(planted)
    assert np.isnan(cleaned.loc[row, "trial_time_s"])
    assert not np.isnan(cleaned.loc[row, "peak_grip_force_n"])
    # every other metric is cleaned exactly as without the planted value
    reference = remove_outliers(study)
    others = [m for m in METRICS if m != "trial_time_s"]
    pd.testing.assert_frame_equal(cleaned[others], reference[others])


def test_event_table_sums_on_and_off(study: pd.DataFrame) -> None:
    table = event_table(study).set_index("event")
    # one drop per trial with contact feedback: 4 subjects x 4 conditions x 2 trials
    assert table.loc["drop", "contact_on"] == 32
    assert table.loc["drop", "contact_off"] == 0
    for factor in FACTORS:
        total = table.loc["drop", f"{factor}_on"] + table.loc["drop", f"{factor}_off"]
        assert total == 32
