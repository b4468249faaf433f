"""Pick-and-place scoring of one session log (§5.3.1, §5.4), from the log only.

* :func:`trial_table` — one row per trial: subject, group, condition factors, the ten
  sensor-based metrics of Table 5.1 and the experimenter's counted events of Table 5.2.
* :func:`survey_rows` — the presence ratings after each block.

The study-level tests are in :mod:`teleoplab.studies.pick_and_place.statistics`.

Metric definitions (sensor-based, from the ``gripper`` and ``platform`` streams):
both fingers in contact = both tared pad forces above 0.5 N. *Closing speed*: mean closing
rate of the robot aperture while it closes (< -2 mm/s) before both fingers touch. *Reaction
time*: from both-finger contact until the robot's commanded aperture stops closing (> -1 mm/s).
*Peak/average grip force*: sum of the two pad forces while holding (first to last both-finger
contact). *Average control error*: robot minus human aperture over the same span (negative =
the human closed more). *Platform lift force/acceleration*: peak tared load-cell magnitude and
peak platform acceleration (baseline removed, largest of the four axes) from first contact to
0.3 s after lift-off, for trials that start on the blue target. *Place force/acceleration*: the
same from the object's last 2 cm above the platform until the release, for trials that end on
it without a drop. *Trial time*: the holding span (§5.4.4).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from teleoplab.io.sessionlog import Session
from teleoplab.studies.pick_and_place.events import COUNTED_EVENTS

if TYPE_CHECKING:
    from teleoplab.runtime.session_config import JSONObject

METRICS = (
    "closing_speed_m_s",
    "platform_lift_force_n",
    "platform_lift_accel_m_s2",
    "reaction_time_s",
    "peak_grip_force_n",
    "average_grip_force_n",
    "average_control_error_m",
    "platform_place_force_n",
    "platform_place_accel_m_s2",
    "trial_time_s",
)
METRIC_TITLES = {
    "closing_speed_m_s": "Closing speed (m/s)",
    "platform_lift_force_n": "Platform lift force (N)",
    "platform_lift_accel_m_s2": "Platform lift acceleration (m/s²)",
    "reaction_time_s": "Reaction time (s)",
    "peak_grip_force_n": "Peak grip force (N)",
    "average_grip_force_n": "Average grip force (N)",
    "average_control_error_m": "Average control error (m)",
    "platform_place_force_n": "Platform place force (N)",
    "platform_place_accel_m_s2": "Platform place acceleration (m/s²)",
    "trial_time_s": "Trial time (s)",
}
EVENTS = COUNTED_EVENTS  # Table 5.2, as the protocol's experimenter tallies them
EVENT_TITLES = {
    "knocked_over": "Object knocked over",
    "failed_pickup": "Failed pickups",
    "small_deformation": "Small deformations",
    "crush": "Crushes",
    "unstable_grasp": "Unstable grasps",
    "drop": "Drops",
    "drop_on_placement": "Drops on placement",
    "hand_hits_table": "Robot's hand hits table",
}
FACTORS = ("grip", "contact", "vibration")
CONTACT_N = 0.5


def _slice(t: np.ndarray, t0: float, t1: float) -> slice:
    return slice(int(np.searchsorted(t, t0)), int(np.searchsorted(t, t1, side="right")))


def _peak_accel(acc: np.ndarray, base: np.ndarray) -> float:
    return float(np.abs(acc - base).max()) if len(acc) else float("nan")


def _trial_metrics(
    g: dict[str, np.ndarray],
    plat_t: np.ndarray,
    plat: np.ndarray,
    start: str,
    goal: str,
    dropped_on_place: bool,
) -> dict[str, float]:
    nan = float("nan")
    out = dict.fromkeys(METRICS, nan)
    t = g["t"]
    both = (g["pressure_index_n"] > CONTACT_N) & (g["pressure_thumb_n"] > CONTACT_N)
    if len(t) < 3 or not both.any():
        return out
    i0, i1 = int(np.argmax(both)), len(both) - 1 - int(np.argmax(both[::-1]))
    rate = np.gradient(g["robot_aperture_m"], t)
    closing = rate[:i0] < -0.002
    if closing.any():
        out["closing_speed_m_s"] = float(-rate[:i0][closing].mean())
    sp_rate = np.gradient(g["setpoint_m"], t)
    stopped = np.nonzero(sp_rate[i0:] > -0.001)[0]
    if len(stopped):
        out["reaction_time_s"] = float(t[i0 + stopped[0]] - t[i0])
    hold = slice(i0, i1 + 1)
    grip = g["grip_force_n"][hold]
    out["peak_grip_force_n"] = float(grip.max())
    out["average_grip_force_n"] = float(grip.mean())
    out["average_control_error_m"] = float(
        (g["robot_aperture_m"][hold] - g["human_aperture_m"][hold]).mean()
    )
    out["trial_time_s"] = float(t[i1] - t[i0])
    if len(plat_t):
        base = np.median(plat[: min(len(plat), 100), 1:], axis=0)
        if start == "blue":
            air = np.nonzero(g["object_lift_m"][i0:] > 0.01)[0]
            t_end = t[i0 + air[0]] + 0.3 if len(air) else t[i1]
            w = _slice(plat_t, t[i0], t_end)
            if w.stop > w.start:
                out["platform_lift_force_n"] = float(np.abs(plat[w, 0]).max())
                out["platform_lift_accel_m_s2"] = _peak_accel(plat[w, 1:], base)
        if goal == "blue" and not dropped_on_place:
            near = np.nonzero((g["object_lift_m"] < 0.02) & (np.arange(len(t)) > i0))[0]
            if len(near):
                w = _slice(plat_t, t[near[0]], t[i1] + 0.1)
                if w.stop > w.start:
                    out["platform_place_force_n"] = float(np.abs(plat[w, 0]).max())
                    out["platform_place_accel_m_s2"] = _peak_accel(plat[w, 1:], base)
    return out


def _blocks(session: Session) -> dict[int, JSONObject]:  # the block_start events' data
    return {int(e.data["block"]): dict(e.data) for e in session.events_of("block_start")}


def trial_table(session: Session) -> pd.DataFrame:
    """One row per trial of one subject's session log."""
    meta, blocks = session.metadata, _blocks(session)
    gs = session.streams["gripper"]
    gcols = {f: gs.values[:, i] for i, f in enumerate(gs.fields)}
    gt = gs.t_s
    ps = session.streams["platform"]
    starts = session.events_of("trial_start")
    ends = {(int(e.data["block"]), int(e.data["trial"])): e for e in session.events_of("trial_end")}
    rows = []
    for st in starts:
        key = (int(st.data["block"]), int(st.data["trial"]))
        end = ends.get(key)
        t1 = end.t_s if end is not None else float(gt[-1])
        kinds = [
            e.kind
            for e in session.events
            if e.data.get("block") == key[0] and e.data.get("trial") == key[1]
        ]
        counts = {k: kinds.count(k) for k in EVENTS}
        gsl = _slice(gt, st.t_s, t1)
        g = {"t": gt[gsl], **{k: v[gsl] for k, v in gcols.items()}}
        psl = _slice(ps.t_s, st.t_s, t1)
        block = blocks[key[0]]
        row = {
            "subject": meta["subject"],
            "group": meta["group"],
            "robot": _robot(meta),
            "block": key[0],
            "label": block["label"],
            "controller": block["controller"],
            **{f: bool(block[f]) for f in FACTORS},
            "trial": key[1],
            "from": st.data["from"],
            "to": st.data["to"],
            "physics_unstable": "physics_unstable" in kinds,
            "completed": bool(end.data.get("completed")) if end is not None else False,
        }
        row.update(
            _trial_metrics(
                g,
                ps.t_s[psl],
                ps.values[psl],
                st.data["from"],
                st.data["to"],
                counts["drop_on_placement"] > 0,
            )
        )
        row.update(counts)
        rows.append(row)
    table = pd.DataFrame(rows)
    table["condition"] = table.apply(_condition_name, axis=1)
    return table


def _robot(meta: JSONObject) -> str:
    """What carried the gripper (the subject's ``robot``, else the world recipe's; logs from
    before the arm: the slides)."""
    recipe = meta.get("renderer")
    if "robot" not in meta and isinstance(recipe, dict):
        return str(recipe.get("robot", "slides"))
    return str(meta.get("robot", "slides"))


def _condition_name(row: pd.Series) -> str:
    on = [n for n, f in (("G", "grip"), ("C", "contact"), ("A", "vibration")) if row[f]]
    name = "+".join(on) or "none"
    return name + (" (scheduling)" if row["controller"] == "scheduling" else "")


def survey_rows(session: Session) -> pd.DataFrame:
    blocks = _blocks(session)
    rows = []
    for e in session.events_of("survey"):
        b = blocks[int(e.data["block"])]
        rows.append(
            {
                "subject": session.metadata["subject"],
                "group": session.metadata["group"],
                "controller": b["controller"],
                **{f: bool(b[f]) for f in FACTORS},
                **{k: v for k, v in e.data.items() if k not in ("block", "label")},
            }
        )
    return pd.DataFrame(rows)
