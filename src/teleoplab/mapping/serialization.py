"""Fitted mappings as versioned JSON files that round-trip exactly.

Layout (version 1)::

    {"format": "teleoplab.mapping", "version": 1, "model": "variable-similarity",
     "frame": "shoulder", "units": {...}, "settings": {...}, "params": {...}}

Floats are written with Python's shortest round-trip repr, so a loaded mapping transforms
bit-for-bit like the saved one. A file of a newer version, another format or with missing or
extra fields is refused with :class:`~teleoplab.errors.FileFormatError`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from math import isfinite
from pathlib import Path

from teleoplab.errors import FileFormatError, NotFittedError, TeleoplabError
from teleoplab.mapping.protocol import MappingModel, MappingParams
from teleoplab.mapping.registry import MODELS

FORMAT = "teleoplab.mapping"
VERSION = 1


def mapping_to_dict(mapping: MappingModel) -> dict[str, object]:
    if not mapping.is_fitted:
        raise NotFittedError(
            f"this {type(mapping).__name__} is not fitted yet; call fit(human_xy_m, robot_xy_m) "
            "or load a saved mapping first"
        )
    params = mapping.params_
    return {
        "format": FORMAT,
        "version": VERSION,
        "model": mapping.name,
        "frame": params.frame,
        "units": type(params).units(),
        "settings": mapping.get_settings(),
        # array fields (a nonparametric model's centres) as JSON lists
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in params.numbers().items()},
    }


def save_mapping(path: str | Path, mapping: MappingModel) -> Path:
    """Write ``mapping`` (fitted) to ``path`` as JSON; returns the path."""
    if not mapping.is_fitted:
        raise NotFittedError("cannot save a mapping that is not fitted; call fit first")
    path = Path(path)
    text = json.dumps(mapping_to_dict(mapping), indent=2, allow_nan=False)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text + "\n", encoding="utf-8")
    tmp.replace(path)  # a crash mid-write never leaves a half file under the real name
    return path


def load_mapping(path: str | Path) -> MappingModel:
    """Read a mapping saved by :func:`save_mapping`."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileFormatError(f"{path}: no such mapping file") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{path}: not a mapping file (invalid JSON: {exc})") from None
    try:
        return mapping_from_dict(doc)
    except FileFormatError as exc:
        raise FileFormatError(f"{path}: {exc}") from None


def mapping_from_dict(doc: object) -> MappingModel:
    """The mapping a document of :func:`mapping_to_dict`'s layout describes."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise FileFormatError(f"not a teleoplab mapping (expected format {FORMAT!r})")
    version = doc.get("version")
    if not isinstance(version, int) or version < 1:
        raise FileFormatError(f"bad version {version!r}")
    if version > VERSION:
        raise FileFormatError(
            f"written by a newer teleoplab (mapping format version {version}, this one reads "
            f"up to {VERSION}); upgrade teleoplab"
        )
    cls = MODELS.get(doc.get("model", ""))
    if cls is None:
        raise FileFormatError(f"unknown model {doc.get('model')!r}; known: {', '.join(MODELS)}")
    params = _params_from(cls, doc)
    settings = doc.get("settings", {})
    try:
        if not isinstance(settings, dict):
            raise TypeError(f"settings must be a mapping of names to values, got {settings!r}")
        return cls.from_params(params, **settings)
    except (TypeError, TeleoplabError) as exc:
        raise FileFormatError(f"bad settings for {cls.name}: {exc}") from None


def _params_from(cls: type[MappingModel], doc: dict[str, object]) -> MappingParams:
    names = list(cls.params_type.units())  # every number, in the record's order
    given = doc.get("params")
    if not isinstance(given, dict) or set(given) != set(names):
        got = sorted(given) if isinstance(given, dict) else given
        raise FileFormatError(f"{cls.name} params must be exactly {names}, got {got}")
    arrays: frozenset[str] = getattr(cls.params_type, "ARRAY_FIELDS", frozenset())
    for key, value in given.items():
        if key == "reflection" and isinstance(value, bool):
            continue
        if key in arrays:
            _check_array(key, value)
            continue
        if not _is_finite_number(value):
            raise FileFormatError(f"param {key!r} must be a finite number, got {value!r}")
    frame = doc.get("frame")
    if frame != "shoulder":
        raise FileFormatError(f"frame {frame!r} is not 'shoulder'; convert the mapping first")
    values = {k: _param_value(v) for k, v in given.items()}
    make: Callable[..., MappingParams] = cls.params_type  # a record of those fields and frame
    return make(**values, frame=frame)


def _is_finite_number(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float) and isfinite(value)


def _check_array(key: str, value: object) -> None:
    """An array field (a nonparametric model's centres): a non-empty list of finite numbers."""
    if not isinstance(value, list) or not value or not all(map(_is_finite_number, value)):
        raise FileFormatError(f"param {key!r} must be a non-empty list of finite numbers")


def _param_value(value: object) -> float | bool | tuple[float, ...]:
    if isinstance(value, bool):
        return value
    if isinstance(value, list):
        return tuple(float(v) for v in value)
    return float(value)  # type: ignore[arg-type]  # checked to be a finite number above


__all__ = ["FORMAT", "VERSION", "load_mapping", "mapping_from_dict", "save_mapping"]
