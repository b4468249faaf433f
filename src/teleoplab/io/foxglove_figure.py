"""A top view of a session's 3-D view, for docs and reports where Foxglove is not at hand.

It draws what Foxglove's 3-D panel shows, seen from above: the scene shapes of the log's
:class:`~teleoplab.io.foxglove_view.ViewSpec` on the frames that carry them, at a few
instants, with the robot hand's and tracked hand's paths. The frames are computed by the same
functions that write ``/tf`` (:data:`teleoplab.io.foxglove_view.FRAMES_OF`), from the log's
streams.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.errors import InputError
from teleoplab.io.foxglove_view import FRAMES_OF, VIEW_METADATA, Frame, ViewSpec
from teleoplab.io.sessionlog import Session


def frames_at(session: Session, spec: ViewSpec, t_s: float) -> dict[str, Frame]:
    """child frame -> its transform at ``t_s`` (each stream's latest sample)."""
    found: dict[str, Frame] = {}
    if spec.dims == 2:
        for child in ("shoulder", "robot_shoulder"):
            found[child] = ("world", child, (0.0, 0.0, 0.0), 0.0)
    for name, frames_of in FRAMES_OF.items():
        stream = session.streams.get(name)
        if stream is None or len(stream) == 0:
            continue
        i = max(int(np.searchsorted(stream.t_s, t_s, "right")) - 1, 0)
        row = dict(zip(stream.fields, stream.values[i].tolist(), strict=True))
        for frame in frames_of(spec, row):
            found[frame[1]] = frame
    return found


def pose_in_root(frames: dict[str, Frame], frame: str) -> tuple[np.ndarray, float] | None:
    """A frame's origin (m) and heading (rad) in the view's root frame."""
    if frame in ("world", "table"):
        return np.zeros(3), 0.0
    if frame not in frames:
        return None
    parent, _, xyz, yaw = frames[frame]
    up = pose_in_root(frames, parent)
    if up is None:
        return None
    p, heading = up
    c, s = math.cos(heading), math.sin(heading)
    offset = np.array([c * xyz[0] - s * xyz[1], s * xyz[0] + c * xyz[1], xyz[2]])
    return p + offset, heading + yaw


def _draw_entity(ax: Any, doc: dict[str, Any], frames: dict[str, Frame], alpha: float) -> None:
    from matplotlib.patches import Circle, Polygon

    pose = pose_in_root(frames, doc["frame"])
    if pose is None:
        return
    origin, heading = pose
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, -s], [s, c]])
    color = tuple(doc["rgba"][:3])
    if doc["kind"] == "line":
        pts = np.array(doc["points_m"])[:, :2] @ rot.T + origin[:2]
        ax.add_patch(Polygon(pts, closed=True, fill=False, ec=color, lw=1.2, alpha=alpha))
        return
    centre = rot @ np.array(doc["xyz_m"][:2]) + origin[:2]
    sx, sy = doc["size_m"][0] / 2, doc["size_m"][1] / 2
    if doc["kind"] == "cylinder":
        ax.add_patch(Circle(tuple(centre), sx, fc=color, ec="k", lw=0.4, alpha=alpha))
        return
    corners = np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) @ rot.T + centre
    ax.add_patch(Polygon(corners, closed=True, fc=color, ec="k", lw=0.4, alpha=alpha))


def save_top_view(
    session: Session, path: str | Path, spec: ViewSpec | None = None, instants: int = 4
) -> Path:
    """The top view at ``instants`` evenly spaced times, and the hands' paths, as a PNG;
    ``spec`` defaults to the view the log was written with (its ``view3d`` metadata)."""
    import matplotlib.pyplot as plt

    if spec is None:
        if VIEW_METADATA not in session.metadata:
            raise InputError("this log has no 3-D view (no view3d metadata); pass a ViewSpec")
        spec = ViewSpec.from_json(session.metadata[VIEW_METADATA])

    robot = session.streams["robot_hand"]
    times = np.linspace(robot.t_s[0], robot.t_s[-1], instants)
    fig, ax = plt.subplots(figsize=(6, 6))
    fixed = {spec.root, "shoulder", "robot_shoulder"}  # frames that never move
    start = frames_at(session, spec, float(times[0]))
    for doc in spec.entities:  # the fixed scene once, underneath
        if doc["frame"] in fixed:
            _draw_entity(ax, doc, start, 1.0)
    for k, t in enumerate(times):
        frames = frames_at(session, spec, float(t))
        alpha = 0.25 + 0.75 * (k + 1) / instants
        for doc in spec.entities:
            if doc["frame"] not in fixed:
                _draw_entity(ax, doc, frames, alpha)
    paths = (("hand", "tracked hand", "C1", "-"), ("robot_hand", "robot hand", "k", ":"))
    for name, label, color, style in paths:
        stream = session.streams[name]
        path_xy = np.array(
            [p[0][:2] for t in stream.t_s[:: max(1, len(stream) // 400)]
             if (p := pose_in_root(frames_at(session, spec, float(t)), _FRAME[name]))]
        )  # fmt: skip
        if len(path_xy):
            ax.plot(path_xy[:, 0], path_xy[:, 1], style, color=color, lw=1.2, label=f"{label} path")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel(f"x (m, frame {spec.root})")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"3-D view from above at {instants} instants (later: darker)", fontsize=9)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return out


_FRAME = {"robot_hand": "robot_hand", "hand": "tracked_hand"}

__all__ = ["frames_at", "pose_in_root", "save_top_view"]
