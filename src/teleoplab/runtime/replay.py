"""Replaying a session log through the runtime and checking that its commands reproduce.

The log's inputs (hand samples and operator inputs, gripper sensors, device encoder) are
played back at the ticks that read them (every tick has a ``robot_command`` row; the virtual
clock's coasted ticks have no ``timing`` row), under the log's own mapping, safety limits and
haptic modalities, with the simulated robot arm. Every command stream is then compared with
the original bit for bit: a difference means the software chain is not the one that ran.

A Cartesian (3-D) session (robot ``cartesian``: a hand position in the table frame, the
pick-and-place scene's servos) replays on the ``replay`` arm (its logged hand and its servo
box, the log's ``arm`` metadata) under its 3-D mapping (:class:`~.cartesian.TableMapping`).
A session whose protocol ran its own :class:`~teleoplab.haptics.HapticRenderer`, one whose
state it prepared (the pick-and-place world's, settled over the tare window), writes a
recipe in the log's ``renderer`` metadata, ``{"builder": NAME, "module": MODULE, ...}``;
MODULE (a ``teleoplab.`` module) registers the builder with
:func:`register_replay_renderer`, and the replay runs the renderer it rebuilds.
"""

from __future__ import annotations

import importlib
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from teleoplab.errors import ConfigError, FileFormatError
from teleoplab.io.sessionlog import Session, read_session
from teleoplab.runtime.session import SessionConfig, run_session
from teleoplab.runtime.session_config import NONE, JSONObject

if TYPE_CHECKING:
    from teleoplab.haptics import HapticRenderer
    from teleoplab.runtime.seams import PointMapping

COMMAND_STREAMS = ("robot_command", "gripper_command", "haptic_command")

RendererBuilder = Callable[[JSONObject], "HapticRenderer"]
_RENDERER_BUILDERS: dict[str, RendererBuilder] = {}


def register_replay_renderer(name: str, builder: RendererBuilder) -> None:
    """Register ``builder(recipe) -> HapticRenderer``: rebuilds, in the state the session
    started with, the renderer of a log whose ``renderer`` metadata names ``name``."""
    _RENDERER_BUILDERS[name] = builder


@dataclass
class StreamComparison:
    name: str
    samples: int
    mismatched: int
    max_abs_diff: float
    first_mismatch_t_s: float | None = None


@dataclass
class ReplayReport:
    original: Path
    replayed: Path | None  # None: the replay was not kept (no ``out``)
    comparisons: list[StreamComparison] = field(default_factory=list)

    @property
    def reproduced(self) -> bool:
        return bool(self.comparisons) and all(c.mismatched == 0 for c in self.comparisons)


def replay_log(path: str | Path, out: str | Path | None = None) -> ReplayReport:
    """Re-run the session in ``path``; write the replay to ``out``, or, if None, to a scratch
    file that is removed once it has been read (``ReplayReport.replayed`` is then None)."""
    path = Path(path)
    original = read_session(path)
    start = [e for e in original.events if e.kind == "start"]
    if "robot_command" not in original.streams or not start:
        raise FileFormatError(
            f"{path}: not a runtime session log (no robot_command stream, or no start)"
        )
    if "configuration" not in original.metadata:
        raise FileFormatError(f"{path}: the log records no runtime configuration to replay")
    dims = session_dims(original)
    config = _replay_config(original, dims)
    mapping = replay_mapping(original, dims)
    renderer = replay_renderer(original)
    recipe = original.metadata.get("renderer")  # a protocol's finger assignment (4.3.2)
    index_is_left = bool(recipe.get("index_is_left", True)) if isinstance(recipe, dict) else True
    with tempfile.TemporaryDirectory(prefix="teleoplab-replay-") as scratch:
        out_path = Path(out) if out is not None else Path(scratch) / "replay.mcap"
        run_session(
            config,
            out_path,
            mapping=mapping,
            tick_times_s=original.streams["robot_command"].t_s,  # a row every tick
            start_xy_m=_start_point(start[0].data, dims),
            renderer=renderer,
            index_is_left=index_is_left,
        )
        replayed = read_session(out_path)  # the scratch copy is removed on the way out
    names = [n for n in COMMAND_STREAMS if n in original.streams and len(original.streams[n])]
    kept = Path(out) if out is not None else None
    return ReplayReport(path, kept, [_compare(original, replayed, n) for n in names])


def session_dims(session: Session) -> int:
    """2 for a planar session, 3 for a Cartesian one (its commands have ``z_m``)."""
    return 3 if "z_m" in session.streams["robot_command"].fields else 2


def replay_mapping(session: Session, dims: int) -> PointMapping:
    """The motion mapping the log's ``mapping`` metadata records (a fitted 2-D mapping, or
    the table-frame identity of a 3-D session)."""
    from teleoplab.mapping.blend import BLEND_FORMAT, blend_from_dict
    from teleoplab.mapping.serialization import mapping_from_dict
    from teleoplab.runtime.cartesian import TableMapping

    doc = session.metadata.get("mapping")
    if doc is None:
        kind = "Cartesian (3-D)" if dims == 3 else "planar"
        raise FileFormatError(f"the {kind} session log records no mapping; it cannot be replayed")
    if dims == 3:
        return TableMapping.from_dict(doc)
    if isinstance(doc, dict) and doc.get("format") == BLEND_FORMAT:
        return blend_from_dict(doc)  # blended assistance: both mappings and the α schedule
    return mapping_from_dict(doc)


def replay_renderer(session: Session) -> HapticRenderer | None:
    """The renderer the session ran, rebuilt from its recipe; None for the runtime's own
    (built from the configuration's modalities)."""
    recipe = session.metadata.get("renderer")
    if recipe is None:
        return None
    name = recipe.get("builder") if isinstance(recipe, dict) else None
    if name is None:
        raise FileFormatError(
            f"the session ran a renderer its protocol built ({recipe!r}) and the log records no "
            "recipe to rebuild it, so its haptic commands cannot be replayed exactly"
        )
    module = str(recipe.get("module", ""))
    if name not in _RENDERER_BUILDERS and module.startswith("teleoplab."):
        importlib.import_module(module)  # registers its builder
    builder = _RENDERER_BUILDERS.get(name)
    if builder is None:
        raise ConfigError(
            f"no replay renderer named {name!r} (the log's recipe names module {module!r}); "
            f"registered: {sorted(_RENDERER_BUILDERS)}"
        )
    return builder(recipe)


def _start_point(data: JSONObject, dims: int) -> tuple[float, ...]:
    point = tuple(float(v) for v in data.get("robot_xy_m", ()))
    if len(point) != dims:
        raise FileFormatError(
            f"the start event's robot position has {len(point)} coordinates, the session's "
            f"commands {dims}"
        )
    return point


def _replay_config(session: Session, dims: int) -> SessionConfig:
    """The log's configuration on the replay backends, in simulated time: the planar arm's
    commands are its IK's, so a planar session replays on the ``sim`` arm; a Cartesian one on
    the ``replay`` arm (its logged hand, its servo box)."""
    device = session.streams.get("device_state")
    haptics = device is not None and len(device) > 0
    backends = {
        "tracker": "replay",
        "robot": "replay" if dims == 3 else "sim",
        "gripper": "replay" if haptics else NONE,
        "haptic": "replay" if haptics else NONE,
    }
    stored = session.metadata["configuration"]
    replay_of = str(session.metadata.get("created_utc"))
    return SessionConfig.from_json(
        stored,
        **backends,
        clock="sim",
        publish_lsl=False,
        rt_priority=None,
        log_process=None,
        faults=(),  # the log holds the faulted samples: replay them, do not fault them again
        options={kind: {"log": session} for kind, name in backends.items() if name == "replay"},
        metadata={**stored.get("metadata", {}), "replay_of": replay_of},
    )


def _compare(a: Session, b: Session, name: str) -> StreamComparison:
    sa, sb = a.streams[name], b.streams.get(name)
    if sb is None or sa.values.shape != sb.values.shape or not np.array_equal(sa.t_s, sb.t_s):
        n = len(sa)
        return StreamComparison(name, n, n, float("inf"), float(sa.t_s[0]) if n else None)
    same = (sa.values == sb.values) | (np.isnan(sa.values) & np.isnan(sb.values))
    bad_rows = np.flatnonzero(~same.all(axis=1))
    diff = np.abs(np.nan_to_num(sa.values - sb.values))
    return StreamComparison(
        name,
        len(sa),
        len(bad_rows),
        float(diff.max()) if diff.size else 0.0,
        float(sa.t_s[bad_rows[0]]) if len(bad_rows) else None,
    )


__all__ = [
    "COMMAND_STREAMS",
    "ReplayReport",
    "StreamComparison",
    "register_replay_renderer",
    "replay_log",
    "replay_mapping",
    "replay_renderer",
    "session_dims",
]
