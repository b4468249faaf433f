"""A mimicry recording, stored as a session log (the one recording format, ``docs/recording.md``).

This module only names what a mimicry session log holds; storage is
:mod:`teleoplab.io.sessionlog`. A recording (2.3, 3.3.1) has:

================  ==========================================================  ======  ========
stream            fields                                                      frame   rate
================  ==========================================================  ======  ========
``robot``         ``shoulder_rad, elbow_rad, hand_x_m, hand_y_m``             shoulder  ~1 kHz,
                                                                                      irregular
``markers``       ``<marker>_x, <marker>_y, <marker>_z`` per marker [m],       lab     120 Hz
                  NaN while occluded (marker names in lower case)
``hand``          ``x_m, y_m``: the human hand in the right-shoulder frame    shoulder  120 Hz
                  [, ``qw, qx, qy, qz``: its orientation, unit quaternion,
                  scalar first, same frame; NaN where unknown]
================  ==========================================================  ======  ========

``markers`` is optional (a CSV may carry only the derived hand). Session metadata keys:
``recording`` = ``"mimicry"``, ``mimicry_format_version``, ``subject``, ``protocol``
(``mimicry-ch2``, ``calibration-ch3``, ``washout-ch3``), ``motion`` (``ch2/3`` ...), ``trial``,
``human_arm_length_m``, ``robot_arm_length_m``, ``robot``, ``source``, ``marker_names``
(roles -> names as in the file), ``lab_up_axis``, ``extra`` (anything else) and
``marker_stream_names`` (the markers of the ``markers`` stream, in field order) and
``rigid_body`` (the hand's markers whose fit gives the orientation, 5.2.3; absent: none).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from teleoplab.arm import PR2_RIGHT_ARM
from teleoplab.calibration.frames import MarkerNames, hand_in_shoulder_frame
from teleoplab.calibration.rigid_body import rigid_body_from
from teleoplab.calibration.streams import HandStream, MarkerStream, RobotStream
from teleoplab.errors import FileFormatError, InputError, TeleoplabError
from teleoplab.validation import parse_document

MIMICRY_FORMAT_VERSION = 1
ROBOT_STREAM = "robot"
MARKER_STREAM = "markers"
HAND_STREAM = "hand"
ROBOT_FIELDS = ("shoulder_rad", "elbow_rad", "hand_x_m", "hand_y_m")
ROBOT_UNITS = ("rad", "rad", "m", "m")
HAND_FIELDS = ("x_m", "y_m")
HAND_QUAT_FIELDS = ("qw", "qx", "qy", "qz")  # unit quaternion, scalar first (w, x, y, z)
MARKER_NAMES_KEY = "marker_stream_names"  # session metadata: marker names, in field order
PROTOCOLS = ("mimicry-ch2", "calibration-ch3", "washout-ch3")
_AXIS = ("x", "y", "z")


@dataclass(frozen=True)
class RecordingMetadata:
    """Who, what and how of one mimicry recording (2.3, 3.3.1).

    Attributes:
        subject: subject id (``"s01"``).
        protocol: ``mimicry-ch2``, ``calibration-ch3`` or ``washout-ch3``.
        motion: the motion's name (:func:`teleoplab.calibration.trajectories.get_motion`).
        trial: index of this viewing within the subject's session (0 may be the practice).
        human_arm_length_m: shoulder marker to hand marker, arm straight (3.3.1) [m].
        robot_arm_length_m: the robot's reach [m] (Cartesian scaling's numerator, 2.4.1).
        robot: the robot's name.
        source: ``"simulated"`` or the file it was imported from.
        marker_names: roles (``left_shoulder``, ``right_shoulder``, ``hand``) -> marker names.
        lab_up_axis: the mocap lab's vertical (``"+z"`` for Vicon).
        extra: anything else (JSON-serialisable).
        import_warnings: what the importer assumed (e.g. a C3D without ``POINT:UNITS`` read
            as mm); the calibration report prints them.
        rigid_body: the hand's rigid body (``RigidBodyDoc`` fields: ``markers``, ``origin``,
            ``reference_m``, ``min_spread_m``), whose fit gives the hand's orientation (5.2.3);
            None: position only.
    """

    subject: str
    protocol: str
    motion: str
    trial: int
    human_arm_length_m: float
    robot_arm_length_m: float = PR2_RIGHT_ARM.reach_m
    robot: str = PR2_RIGHT_ARM.name
    source: str = "simulated"
    marker_names: dict[str, str] = field(default_factory=lambda: MarkerNames().to_dict())
    lab_up_axis: str = "+z"
    extra: dict[str, Any] = field(default_factory=dict)
    import_warnings: tuple[str, ...] = ()
    rigid_body: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        if self.protocol not in PROTOCOLS:
            raise InputError(f"protocol must be one of {PROTOCOLS}, got {self.protocol!r}")
        for name in ("human_arm_length_m", "robot_arm_length_m"):
            value = getattr(self, name)
            if not (np.isfinite(value) and 0.2 < value < 2.0):
                raise InputError(f"{name} = {value!r} is not an arm length in metres (0.2-2 m)")

    def to_json(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["trial"] = int(d["trial"])
        d["import_warnings"] = list(self.import_warnings)
        if self.rigid_body is None:  # a position-only recording's metadata stays as it was
            del d["rigid_body"]
        return {"recording": "mimicry", "mimicry_format_version": MIMICRY_FORMAT_VERSION, **d}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> RecordingMetadata:
        if d.get("recording") != "mimicry":
            raise FileFormatError(
                f"not a mimicry recording (metadata 'recording' = {d.get('recording')!r})"
            )
        version = d.get("mimicry_format_version")
        if version != MIMICRY_FORMAT_VERSION:
            raise FileFormatError(
                f"mimicry format version {version!r}; this teleoplab reads "
                f"{MIMICRY_FORMAT_VERSION}: upgrade teleoplab"
            )
        return cls.parse(d, "mimicry recording metadata", error=FileFormatError)

    @classmethod
    def parse(
        cls, doc: object, where: str, *, error: type[TeleoplabError] = InputError
    ) -> RecordingMetadata:
        """Metadata from a document of a file, checked by :class:`MetadataDoc` (the one
        schema of recording metadata): ``error`` names each field that is wrong."""
        from teleoplab.calibration.recording_schema import MetadataDoc

        checked = parse_document(MetadataDoc, doc, where, error=error)
        fields = checked.model_dump(exclude_unset=True)
        return cls(**{k: v for k, v in fields.items() if k in cls.__dataclass_fields__})


@dataclass(frozen=True, eq=False)
class Recording:
    """One mimicry recording: metadata, the robot stream, the hand and (optionally) markers."""

    metadata: RecordingMetadata
    robot: RobotStream
    hand: HandStream
    markers: MarkerStream | None = None

    @classmethod
    def from_markers(
        cls, metadata: RecordingMetadata, robot: RobotStream, markers: MarkerStream
    ) -> Recording:
        """Derive the hand in the right-shoulder frame from the markers (2.3), and its
        orientation when the metadata names a rigid body (5.2.3)."""
        names = MarkerNames.from_dict(metadata.marker_names)
        body = rigid_body_from(metadata.rigid_body)
        hand = hand_in_shoulder_frame(
            markers, names, lab_up_axis=metadata.lab_up_axis, rigid_body=body
        )
        return cls(metadata, robot, hand, markers)

    def with_metadata(self, **changes: Any) -> Recording:
        return replace(self, metadata=replace(self.metadata, **changes))


def write_recording(path: str | Path, rec: Recording) -> Path:
    """Write ``rec`` as a session log at ``path`` (MCAP) and return the path."""
    from teleoplab.io.sessionlog import SessionLogWriter

    path = Path(path)
    with SessionLogWriter(path, rec.metadata.to_json()) as log:
        for spec, t_s, values in _stream_blocks(rec):
            log.add_stream(spec)
            log.write_block(spec.name, t_s, values)
        if rec.markers is not None:
            log.update_metadata({MARKER_NAMES_KEY: list(rec.markers.positions_m)})
    return path


def _stream_blocks(rec: Recording) -> list[tuple[Any, np.ndarray, np.ndarray]]:
    from teleoplab.io.sessionlog import StreamSpec

    robot = StreamSpec(
        ROBOT_STREAM, ROBOT_FIELDS, ROBOT_UNITS, frame="shoulder", rate_hz=0.0,
        description="robot joints (elbow-out) and hand; irregular ~1 kHz (2.3)",
    )  # fmt: skip
    quat = rec.hand.quat_wxyz
    hand = StreamSpec(
        HAND_STREAM, HAND_FIELDS if quat is None else (*HAND_FIELDS, *HAND_QUAT_FIELDS),
        ("m", "m") if quat is None else ("m", "m", "1", "1", "1", "1"), frame="shoulder",
        rate_hz=_nominal_rate(rec.hand.t_s),
        description="human hand in the right-shoulder frame (2.3); NaN = gap"
        + ("" if quat is None else "; qw..qz: its orientation in that frame, unit quaternion "
           "scalar first (w, x, y, z), from the rigid body's fit (5.2.3)"),
    )  # fmt: skip
    hand_values = rec.hand.xy_m if quat is None else np.hstack((rec.hand.xy_m, quat))
    blocks = [
        (robot, rec.robot.t_s, np.hstack((rec.robot.q_rad, rec.robot.hand_xy_m))),
        (hand, rec.hand.t_s, hand_values),
    ]
    if rec.markers is not None and rec.markers.positions_m:
        names = list(rec.markers.positions_m)
        markers = StreamSpec(
            MARKER_STREAM, tuple(f"{_field_name(n)}_{a}" for n in names for a in _AXIS), "m",
            frame="lab", rate_hz=_nominal_rate(rec.markers.t_s),
            description="mocap markers in the lab frame; NaN = occluded",
        )  # fmt: skip
        values = np.hstack([rec.markers.positions_m[n] for n in names])
        blocks.append((markers, rec.markers.t_s, values))
    return blocks


def read_recording(path: str | Path) -> Recording:
    """Read a mimicry recording written by :func:`write_recording` (or a simulated study)."""
    from teleoplab.io.sessionlog import read_session

    session = read_session(Path(path))
    meta = RecordingMetadata.from_json(session.metadata)
    for name in (ROBOT_STREAM, HAND_STREAM):
        if name not in session.streams:
            raise FileFormatError(
                f"{path}: mimicry recording without a {name!r} stream; found "
                f"{sorted(session.streams)}"
            )
    r = session.streams[ROBOT_STREAM]
    robot = RobotStream(r.t_s, _cols(r, ROBOT_FIELDS[:2]), _cols(r, ROBOT_FIELDS[2:]))
    h = session.streams[HAND_STREAM]
    quat = _cols(h, HAND_QUAT_FIELDS) if HAND_QUAT_FIELDS[0] in h.fields else None
    hand = HandStream(h.t_s, _cols(h, HAND_FIELDS), quat)
    markers = None
    if MARKER_STREAM in session.streams:
        m = session.streams[MARKER_STREAM]
        names = session.metadata.get(MARKER_NAMES_KEY, [])
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise FileFormatError(
                f"{path}: metadata {MARKER_NAMES_KEY!r} must be a list of marker names, got "
                f"{str(names)[:60]}"
            )
        positions = {n: _cols(m, tuple(f"{_field_name(n)}_{a}" for a in _AXIS)) for n in names}
        markers = MarkerStream(m.t_s, positions)
    return Recording(meta, robot, hand, markers)


def _cols(stream: Any, fields: tuple[str, ...]) -> np.ndarray:
    try:
        idx = [stream.fields.index(f) for f in fields]
    except ValueError:
        raise FileFormatError(
            f"stream {stream.name!r} lacks fields {fields}; it has {stream.fields}"
        ) from None
    return np.asarray(stream.values[:, idx], dtype=np.float64)


def _field_name(marker: str) -> str:
    """A marker name as a session-log field prefix (lower case, [a-z0-9_])."""
    clean = "".join(c if c.isalnum() else "_" for c in marker.lower())
    return clean if clean[:1].isalpha() else f"m_{clean}"


def _nominal_rate(t_s: np.ndarray) -> float:
    dt = np.diff(t_s)
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(np.round(1.0 / np.median(dt), 3)) if len(dt) else 0.0


__all__ = [
    "HAND_FIELDS",
    "HAND_QUAT_FIELDS",
    "HAND_STREAM",
    "MARKER_STREAM",
    "MIMICRY_FORMAT_VERSION",
    "PROTOCOLS",
    "ROBOT_FIELDS",
    "ROBOT_STREAM",
    "Recording",
    "RecordingMetadata",
    "read_recording",
    "write_recording",
]
