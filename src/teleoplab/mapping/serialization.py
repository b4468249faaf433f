"""Fitted mappings as versioned JSON files that round-trip exactly.

Layout (version 1)::

    {"format": "teleoplab.mapping", "version": 1, "model": "variable-similarity",
     "frame": "shoulder", "units": {...}, "settings": {...}, "params": {...}}

Version 2 adds ``"dims"``: 3 for the 3-D models (6.2; the shoulder frame with z up), whose
files are written as version 2. Planar mappings are still written as version 1 (no
``dims``), byte for byte as before, so every teleoplab reads them; a version-1 file is
planar. Floats are written with Python's shortest round-trip repr, so a loaded mapping
transforms bit-for-bit like the saved one. A file of a newer version, another format or with
missing or extra fields is refused with :class:`~teleoplab.errors.FileFormatError`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Literal, overload

from teleoplab.errors import FileFormatError, NotFittedError, TeleoplabError
from teleoplab.mapping.protocol import (
    AnyMappingModel,
    Estimator,
    MappingModel,
    MappingParams,
    SpatialMappingModel,
)
from teleoplab.mapping.registry import MODELS, MODELS_3D
from teleoplab.validation import load_json, parse_document

if TYPE_CHECKING:
    from teleoplab.mapping.file_schema import MappingFile

FORMAT = "teleoplab.mapping"
VERSION = 2
#: the version planar mappings are written with (the layout before ``dims`` existed)
PLANAR_VERSION = 1


def mapping_to_dict(mapping: Estimator) -> dict[str, object]:
    if not mapping.is_fitted:
        raise NotFittedError(
            f"this {type(mapping).__name__} is not fitted yet; call fit(human_xy_m, robot_xy_m) "
            "or load a saved mapping first"
        )
    params = mapping.params_
    spatial = {"dims": mapping.dims} if mapping.dims != 2 else {}
    return {
        "format": FORMAT,
        "version": VERSION if spatial else PLANAR_VERSION,
        **spatial,
        "model": mapping.name,
        "frame": params.frame,
        "units": type(params).units(),
        "settings": mapping.get_settings(),
        # array fields (a nonparametric model's centres) as JSON lists
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in params.numbers().items()},
    }


def save_mapping(path: str | Path, mapping: Estimator) -> Path:
    """Write ``mapping`` (fitted) to ``path`` as JSON; returns the path."""
    if not mapping.is_fitted:
        raise NotFittedError("cannot save a mapping that is not fitted; call fit first")
    path = Path(path)
    text = json.dumps(mapping_to_dict(mapping), indent=2, allow_nan=False)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text + "\n", encoding="utf-8")
    tmp.replace(path)  # a crash mid-write never leaves a half file under the real name
    return path


@overload
def load_mapping(path: str | Path, *, dims: Literal[2] = 2) -> MappingModel: ...
@overload
def load_mapping(path: str | Path, *, dims: Literal[3]) -> SpatialMappingModel: ...
@overload
def load_mapping(path: str | Path, *, dims: None) -> AnyMappingModel: ...
def load_mapping(path: str | Path, *, dims: int | None = 2) -> AnyMappingModel:
    """Read a mapping saved by :func:`save_mapping`; ``dims`` is the kind the caller needs
    (2: planar, the default; 3; ``None``: either), and a file of another kind is refused."""
    path = Path(path)
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        raise FileFormatError(f"{path}: no such mapping file") from None
    except IsADirectoryError:
        raise FileFormatError(f"{path}: a folder, not a mapping file") from None
    except OSError as exc:
        raise FileFormatError(f"{str(path)[:200]}: cannot read ({exc.strerror})") from None
    doc = load_json(text, f"{path}: not a mapping file")
    try:
        return mapping_from_dict(doc, dims=dims)
    except FileFormatError as exc:
        raise FileFormatError(f"{path}: {exc}") from None


@overload
def mapping_from_dict(doc: object, *, dims: Literal[2] = 2) -> MappingModel: ...
@overload
def mapping_from_dict(doc: object, *, dims: Literal[3]) -> SpatialMappingModel: ...
@overload
def mapping_from_dict(doc: object, *, dims: int | None) -> AnyMappingModel: ...
def mapping_from_dict(doc: object, *, dims: int | None = 2) -> AnyMappingModel:
    """The mapping a document of :func:`mapping_to_dict`'s layout describes, checked by the
    file schema (:class:`~teleoplab.mapping.file_schema.MappingFile`) and refused if its
    parameters cannot be right (:func:`~teleoplab.mapping.file_schema.check_plausible`) or
    it is not of the ``dims`` asked for (``None``: any)."""
    from teleoplab.mapping.file_schema import MappingFile, check_plausible

    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise FileFormatError(f"not a teleoplab mapping (expected format {FORMAT!r})")
    version = doc.get("version")
    if isinstance(version, int) and not isinstance(version, bool) and version > VERSION:
        raise FileFormatError(
            f"written by a newer teleoplab (mapping format version {version}, this one reads "
            f"up to {VERSION}); upgrade teleoplab"
        )
    checked = parse_document(MappingFile, doc, "bad mapping file")
    if dims is not None and checked.dims != dims:
        kind = {2: "planar (dims 2)", 3: "3-D (dims 3)"}
        raise FileFormatError(
            f"a {kind.get(checked.dims, checked.dims)} mapping, but a "
            f"{kind.get(dims, dims)} one is needed here"
        )
    table: dict[str, type[MappingModel]] | dict[str, type[SpatialMappingModel]]
    table = MODELS if checked.dims == 2 else MODELS_3D
    cls = table.get(checked.model)
    if cls is None:
        where = "" if checked.dims == 2 else " in 3-D"
        raise FileFormatError(f"unknown model {checked.model!r}{where}; known: {', '.join(table)}")
    params = _params_from(cls, checked)
    check_plausible(cls.name, params.numbers())
    try:
        return cls.from_params(params, **checked.settings)
    except (TypeError, ValueError, TeleoplabError) as exc:
        raise FileFormatError(f"bad settings for {cls.name}: {exc}") from None


def _params_from(cls: type[AnyMappingModel], doc: MappingFile) -> MappingParams:
    names = list(cls.params_type.units())  # every number, in the record's order
    if set(doc.params) != set(names):
        raise FileFormatError(
            f"{cls.name} params must be exactly {names}, got {sorted(doc.params)}"
        )
    if doc.frame != "shoulder":
        raise FileFormatError(f"frame {doc.frame!r} is not 'shoulder'; convert the mapping first")
    arrays: frozenset[str] = getattr(cls.params_type, "ARRAY_FIELDS", frozenset())
    for key, value in doc.params.items():  # the schema checked numbers and lists of numbers
        if (key in arrays) != isinstance(value, list):
            what = "a list of numbers" if key in arrays else "a number"
            raise FileFormatError(f"param {key!r} of {cls.name} must be {what}")
    values = {k: _param_value(v) for k, v in doc.params.items()}
    make: Callable[..., MappingParams] = cls.params_type  # a record of those fields and frame
    return make(**values, frame=doc.frame)


def _param_value(value: object) -> float | bool | tuple[float, ...]:
    if isinstance(value, bool):
        return value
    if isinstance(value, list):
        return tuple(float(v) for v in value)
    return float(value)  # type: ignore[arg-type]  # the schema checked a finite number


__all__ = [
    "FORMAT",
    "PLANAR_VERSION",
    "VERSION",
    "load_mapping",
    "mapping_from_dict",
    "save_mapping",
]
