"""The session in Foxglove's 3-D panel: transforms, a scene and plots from the streams.

Beside the columnar streams (exact, full rate) a session log carries the well-known Foxglove
schemas, derived from the blocks of the streams as they are written:

* ``/tf`` — ``foxglove.FrameTransforms``: the planar arm's links from forward kinematics of
  the joint angles logged in ``robot_hand`` (3.2.1; ``teleoplab.arm.planar``), or a Cartesian
  hand's position; the gripper's two fingers from the aperture; the tracked human hand (and,
  for the planar arm, the mapped hand in the robot's frame); a pick-and-place object's pose.
* ``/scene`` — ``foxglove.SceneUpdate``: the static scene of :class:`ViewSpec` (table, targets,
  workspace outline) and the shapes that ride on the moving frames (links, fingers, object).
* ``/plot/<stream>`` — JSON messages of the haptic channels (gripper, coil commands, grip
  force, fingertip pressure per finger), one per sample at ``plot_rate_hz``.

Transforms and plots are decimated to ``transform_rate_hz`` and ``plot_rate_hz`` (60 and
100 Hz by default: a display's rate, not the loop's; the 1 kHz values stay in the streams).
Messages are built and encoded by the Foxglove SDK. The cost is per block and per decimated
sample (``bench/foxglove_view.py``, docs/benchmarks.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.io.foxglove_sink import JSON, PROTOBUF, Fanout, LiveSink, McapSink, Sink, json_bytes
from teleoplab.io.sessionlog_format import StreamSpec
from teleoplab.validation import FloatArray

if TYPE_CHECKING:
    from teleoplab.io.sessionlog_writer import SessionLogWriter

TF_TOPIC = "/tf"
VIEW_METADATA = "view3d"  # session metadata key holding the ViewSpec
SCENE_TOPIC = "/scene"
PLOT_PREFIX = "/plot/"
#: the streams plotted, and which of their fields (None: all); ``pressure`` is summed per finger
PLOT_STREAMS: dict[str, tuple[str, ...] | None] = {
    "gripper_state": (
        "aperture_m",
        "velocity_m_s",
        "effort_n",
        "a2_x_m_s2",
        "a2_y_m_s2",
        "a2_z_m_s2",
    ),
    "gripper_command": None,
    "haptic_command": None,
    "gripper": None,
    "pressure": (),
}


@dataclass(frozen=True)
class ViewSpec:
    """What the 3-D view shows. ``dims``: 2 (planar arm, frames ``shoulder`` and
    ``robot_shoulder``) or 3 (Cartesian hand, frame ``table``). ``links_m``: the planar
    arm's upper arm and forearm (m). ``entities``: scene shapes as JSON documents
    (:func:`entity`)."""

    dims: int
    links_m: tuple[float, float] = (0.5, 0.501)
    entities: tuple[dict[str, Any], ...] = ()
    transform_rate_hz: float = 60.0
    plot_rate_hz: float = 100.0
    finger_axis: int = 1  # the fingers open along this axis of the hand frame (y)

    def __post_init__(self) -> None:
        if self.dims not in (2, 3):
            raise ConfigError(f"a 3-D view needs dims 2 or 3, got {self.dims}")
        if not (self.transform_rate_hz > 0 and self.plot_rate_hz > 0):
            raise ConfigError("transform_rate_hz and plot_rate_hz must be positive")

    def to_json(self) -> dict[str, Any]:
        return {
            "dims": self.dims,
            "links_m": list(self.links_m),
            "entities": list(self.entities),
            "transform_rate_hz": self.transform_rate_hz,
            "plot_rate_hz": self.plot_rate_hz,
            "finger_axis": self.finger_axis,
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> ViewSpec:
        return cls(
            dims=int(d["dims"]),
            links_m=(float(d["links_m"][0]), float(d["links_m"][1])),
            entities=tuple(d.get("entities", ())),
            transform_rate_hz=float(d.get("transform_rate_hz", 60.0)),
            plot_rate_hz=float(d.get("plot_rate_hz", 100.0)),
            finger_axis=int(d.get("finger_axis", 1)),
        )

    @property
    def root(self) -> str:
        return "table" if self.dims == 3 else "world"


def entity(
    id: str,
    frame: str,
    kind: str,
    *,
    xyz_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
    size_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0),
    points_m: list[tuple[float, float, float]] | None = None,
) -> dict[str, Any]:
    """A scene shape: ``kind`` ``cube`` or ``cylinder`` (centre ``xyz_m``, ``size_m``) or
    ``line`` (a closed polyline through ``points_m``), in ``frame``."""
    if kind not in ("cube", "cylinder", "line"):
        raise ConfigError(f"scene entity {id!r}: kind must be cube, cylinder or line")
    doc: dict[str, Any] = {"id": id, "frame": frame, "kind": kind, "rgba": list(rgba)}
    if kind == "line":
        doc["points_m"] = [list(p) for p in points_m or ()]
    else:
        doc["xyz_m"], doc["size_m"] = list(xyz_m), list(size_m)
    return doc


@dataclass
class _Decimator:
    period_s: float
    next_t_s: float = -math.inf

    def pick(self, t_s: FloatArray) -> np.ndarray:
        """Indices of the block's samples at the view's rate (the first at or after each
        grid time; a gap in time restarts the grid)."""
        if len(t_s) == 0 or t_s[-1] < self.next_t_s:
            return np.empty(0, dtype=np.intp)
        start = max(self.next_t_s, float(t_s[0]))
        grid = start + self.period_s * np.arange(int((t_s[-1] - start) // self.period_s) + 1)
        idx = np.unique(np.searchsorted(t_s, grid))
        self.next_t_s = float(grid[-1]) + self.period_s
        return idx[idx < len(t_s)]


@dataclass
class FoxgloveView:
    """Derives the Foxglove messages from stream blocks and writes them to ``sink``.

    Give it every block (``view.block`` is a :meth:`SessionLogWriter.add_block_listener`
    listener) after :meth:`start` wrote the scene.
    """

    spec: ViewSpec
    sink: Sink
    _tf: int = field(init=False)
    _decimators: dict[str, _Decimator] = field(default_factory=dict, init=False)
    _plots: dict[str, int] = field(default_factory=dict, init=False)
    live: LiveSink | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        from foxglove.messages import FrameTransforms, SceneUpdate

        self._tf = self.sink.channel(TF_TOPIC, FrameTransforms.get_schema(), PROTOBUF)
        self._scene = self.sink.channel(SCENE_TOPIC, SceneUpdate.get_schema(), PROTOBUF)

    def start(self, t_s: float = 0.0) -> None:
        """The scene and the fixed frames, once at the session's start."""
        from teleoplab.io import foxglove_messages as fm

        self.sink.write(self._scene, _ns(t_s), fm.scene_update(t_s, self.spec.entities))
        if self.spec.dims == 2:  # the human's and the robot's shoulders, side by side
            fixed = [("world", "shoulder", (0.0, 0.0, 0.0), 0.0)]
            fixed.append(("world", "robot_shoulder", (0.0, 0.0, 0.0), 0.0))
            self.sink.write(self._tf, _ns(t_s), fm.transforms(t_s, fixed))

    @classmethod
    def on_writer(
        cls, log: SessionLogWriter, spec: ViewSpec, live: tuple[str, int] | None = None
    ) -> FoxgloveView:
        """A view writing into ``log`` beside its streams (and, with ``live`` ``(host,
        port)``, to a Foxglove WebSocket server), fed by ``log``'s blocks, scene written."""
        sinks: list[Sink] = [McapSink(log)]
        if live is not None:
            sinks.append(LiveSink(*live))
        view = cls(spec, sinks[0] if len(sinks) == 1 else Fanout(sinks))
        view.live = sinks[1] if live is not None else None  # type: ignore[assignment]
        log.update_metadata({VIEW_METADATA: spec.to_json()})  # what the view shows
        log.add_block_listener(view.block)
        view.start()
        return view

    @property
    def port(self) -> int | None:
        """The live server's port, if there is one."""
        return None if self.live is None else self.live.port

    def close(self) -> None:
        """Stop the live server (the file's channels close with the log)."""
        if self.live is not None:
            self.live.close()
            self.live = None

    def block(self, spec: StreamSpec, t_s: FloatArray, values: FloatArray) -> None:
        name = spec.name
        if name in ("robot_hand", "hand", "gripper_state", "gripper"):
            self._transforms(spec, t_s, values)
        if name in PLOT_STREAMS:
            self._plot(spec, t_s, values)

    # -- transforms ------------------------------------------------------------------------
    def _transforms(self, spec: StreamSpec, t_s: FloatArray, values: FloatArray) -> None:
        from teleoplab.io import foxglove_messages as fm

        dec = self._decimators.setdefault(
            "tf:" + spec.name, _Decimator(1.0 / self.spec.transform_rate_hz)
        )
        fields = spec.fields
        frames_of = FRAMES_OF[spec.name]
        for i in dec.pick(t_s):
            row = dict(zip(fields, values[i].tolist(), strict=True))
            frames = frames_of(self.spec, row)
            if frames:
                t = float(t_s[i])
                self.sink.write(self._tf, _ns(t), fm.transforms(t, frames))

    # -- plots -----------------------------------------------------------------------------
    def _plot(self, spec: StreamSpec, t_s: FloatArray, values: FloatArray) -> None:
        dec = self._decimators.setdefault(
            "plot:" + spec.name, _Decimator(1.0 / self.spec.plot_rate_hz)
        )
        idx = dec.pick(t_s)
        if len(idx) == 0:
            return
        if spec.name not in self._plots:
            self._plots[spec.name] = self.sink.channel(PLOT_PREFIX + spec.name, None, JSON)
        channel = self._plots[spec.name]
        wanted = PLOT_STREAMS[spec.name]
        if spec.name == "pressure":
            left = [j for j, f in enumerate(spec.fields) if f.startswith("l")]
            right = [j for j, f in enumerate(spec.fields) if f.startswith("r")]
            rows = [
                {"left_n": float(values[i, left].sum()), "right_n": float(values[i, right].sum())}
                for i in idx
            ]
        else:
            cols = [spec.fields.index(f) for f in (wanted or spec.fields) if f in spec.fields]
            names = [spec.fields[c] for c in cols]
            rows = [dict(zip(names, values[i, cols].tolist(), strict=True)) for i in idx]
        for i, doc in zip(idx, rows, strict=True):
            self.sink.write(channel, _ns(float(t_s[i])), json_bytes(doc))


Frame = tuple[str, str, tuple[float, float, float], float]  # parent, child, xyz (m), yaw (rad)


def _robot_frames(view: ViewSpec, r: dict[str, float]) -> list[Frame]:
    if view.dims == 3:
        xyz = (r["x_m"], r["y_m"], r["z_m"])
        return [("table", "robot_hand", xyz, 0.0)] if _finite(xyz) else []
    q0, q1 = r["q0_rad"], r["q1_rad"]
    if not _finite((q0, q1)):
        return []
    l1, l2 = view.links_m
    return [
        ("robot_shoulder", "upper_arm", (0.0, 0.0, 0.0), q0),
        ("upper_arm", "forearm", (l1, 0.0, 0.0), q1),
        ("forearm", "robot_hand", (l2, 0.0, 0.0), 0.0),
    ]


def _hand_frames(view: ViewSpec, r: dict[str, float]) -> list[Frame]:
    frames: list[Frame] = []
    if view.dims == 3:
        xyz = (r["x_m"], r["y_m"], r["z_m"])
        if _finite(xyz):
            frames.append(("table", "tracked_hand", xyz, 0.0))
        return frames
    xyz = (r["x_m"], r["y_m"], 0.0)
    if _finite(xyz):
        frames.append(("shoulder", "tracked_hand", xyz, 0.0))
    mapped = (r["mapped_x_m"], r["mapped_y_m"], 0.0)
    if _finite(mapped):
        frames.append(("robot_shoulder", "mapped_hand", mapped, 0.0))
    return frames


def _finger_frames(view: ViewSpec, aperture_m: float) -> list[Frame]:
    if not math.isfinite(aperture_m):
        return []
    left, right = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    left[view.finger_axis], right[view.finger_axis] = aperture_m / 2, -aperture_m / 2
    return [
        ("robot_hand", "finger_left", (left[0], left[1], left[2]), 0.0),
        ("robot_hand", "finger_right", (right[0], right[1], right[2]), 0.0),
    ]


def _gripper_state_frames(view: ViewSpec, r: dict[str, float]) -> list[Frame]:
    return _finger_frames(view, r["aperture_m"])


def _study_gripper_frames(view: ViewSpec, r: dict[str, float]) -> list[Frame]:
    """The pick-and-place study's ``gripper`` stream: the object's position (table frame)."""
    xyz = (r["object_x_m"], r["object_y_m"], r["object_z_m"])
    return [("table", "object", xyz, 0.0)] if _finite(xyz) else []


FRAMES_OF = {
    "robot_hand": _robot_frames,
    "hand": _hand_frames,
    "gripper_state": _gripper_state_frames,
    "gripper": _study_gripper_frames,
}


def _finite(values: tuple[float, ...]) -> bool:
    return all(math.isfinite(v) for v in values)


def _ns(t_s: float) -> int:
    return max(0, round(t_s * 1e9))


__all__ = ["PLOT_STREAMS", "SCENE_TOPIC", "TF_TOPIC", "FoxgloveView", "ViewSpec", "entity"]
