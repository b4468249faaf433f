"""Load a mimicry recording from any supported file: one entry point, a registry of readers.

``load_recording(path)`` picks the reader by suffix: ``.mcap`` (a session log, the native
format), ``.csv`` (:mod:`.csv_format`), ``.c3d`` (:mod:`.c3d_format`, ezc3d), ``.xdf``
(:mod:`.xdf_format`, pyxdf) and ``.bag`` (:mod:`.rosbag_format`, ROS 1's rosbag). Every
reader returns the same :class:`~.recording.Recording`.
``overrides`` fill or replace metadata the file lacks (subject, arm length, motion, ...).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from teleoplab.calibration.recording import Recording, RecordingMetadata
from teleoplab.errors import FileFormatError, InputError


def with_warnings(meta: dict[str, Any], warnings: list[str]) -> dict[str, Any]:
    """``meta`` with ``warnings`` added to its ``import_warnings`` (the import report)."""
    if not warnings:
        return meta
    prior = meta.get("import_warnings")
    return {**meta, "import_warnings": [*(prior if isinstance(prior, list) else []), *warnings]}


def metadata_from(
    doc: dict[str, Any],
    overrides: dict[str, Any] | None,
    source: Path,
    defaults: dict[str, Any] | None = None,
) -> RecordingMetadata:
    """Metadata: ``defaults``, then the file's own fields, then ``overrides`` (``None`` = unset).

    Says which required keys are still missing.
    """
    if not isinstance(doc, dict):
        raise FileFormatError(
            f"{source}: the recording's metadata is a JSON {type(doc).__name__}, not an object"
        )
    layers = (defaults or {}, doc, overrides or {})
    merged = {k: v for layer in layers for k, v in layer.items() if v is not None}
    merged.setdefault("source", str(source))
    required = ("subject", "protocol", "motion", "trial", "human_arm_length_m")
    missing = [k for k in required if k not in merged]
    if missing:
        raise InputError(
            f"{source}: the recording does not say its {', '.join(missing)}; pass them "
            "(e.g. --subject s01 --motion ch2/3 --arm-length-m 0.62 "
            "--protocol mimicry-ch2)"
        )
    return RecordingMetadata.parse(merged, f"{source}: metadata", error=InputError)


def _read_mcap(
    path: Path, overrides: dict[str, Any] | None, defaults: dict[str, Any], **_: Any
) -> Recording:
    from teleoplab.calibration.recording import read_recording

    rec = read_recording(path)  # a session log always has complete metadata: no defaults
    changes = {k: v for k, v in (overrides or {}).items() if v is not None}
    return rec.with_metadata(**changes) if changes else rec


def _read_csv(
    path: Path, overrides: dict[str, Any] | None, defaults: dict[str, Any], **kw: Any
) -> Recording:
    from teleoplab.calibration.csv_format import read_csv

    return read_csv(path, overrides=overrides, defaults=defaults, **kw)


def _read_c3d(
    path: Path, overrides: dict[str, Any] | None, defaults: dict[str, Any], **kw: Any
) -> Recording:
    from teleoplab.calibration.c3d_format import read_c3d

    return read_c3d(path, overrides=overrides, defaults=defaults, **kw)


def _read_xdf(
    path: Path, overrides: dict[str, Any] | None, defaults: dict[str, Any], **kw: Any
) -> Recording:
    from teleoplab.calibration.xdf_format import read_xdf

    return read_xdf(path, overrides=overrides, defaults=defaults, **kw)


def _read_bag(
    path: Path, overrides: dict[str, Any] | None, defaults: dict[str, Any], **kw: Any
) -> Recording:
    from teleoplab.calibration.rosbag_format import read_rosbag

    return read_rosbag(path, overrides=overrides, defaults=defaults, **kw)


READERS: dict[str, Callable[..., Recording]] = {
    ".mcap": _read_mcap,
    ".csv": _read_csv,
    ".c3d": _read_c3d,
    ".xdf": _read_xdf,
    ".bag": _read_bag,
}


def load_recording(
    path: str | Path,
    *,
    overrides: dict[str, Any] | None = None,
    defaults: dict[str, Any] | None = None,
    **kw: Any,
) -> Recording:
    """Read a mimicry recording (session log, CSV, C3D, XDF or ROS 1 bag) as a :class:`Recording`.

    ``defaults`` fill metadata the file lacks; ``overrides`` replace it (``None`` values are
    ignored in both).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        raise FileFormatError(
            f"{path}: unknown recording type {path.suffix!r}; teleoplab reads {', '.join(READERS)}"
        )
    return reader(path, overrides, defaults=defaults or {}, **kw)


__all__ = ["READERS", "load_recording", "metadata_from", "with_warnings"]
