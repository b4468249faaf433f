"""Input checks shared by every part of teleoplab.

Each check returns a clean float64 array or raises :class:`~teleoplab.errors.InputError` with
a message naming the problem and what to do, so no caller ever sees a bare numpy traceback.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teleoplab.errors import FileFormatError, InputError, TeleoplabError, UnitsError

if TYPE_CHECKING:
    from pydantic import BaseModel

FloatArray = NDArray[np.float64]
Model = TypeVar("Model", bound="BaseModel")
MAX_JSON_DEPTH = 64  # deeper documents are refused before a schema walks them


def _as_float_array(values: ArrayLike, name: str) -> FloatArray:
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"{name}: could not read as numbers ({exc}); pass a numeric array, not ragged lists"
        ) from None
    return arr


def check_finite(arr: FloatArray, name: str) -> FloatArray:
    """Refuse NaN and inf, saying where the first one is."""
    bad = ~np.isfinite(arr)
    if bad.any():
        first = np.argwhere(bad)[0]
        where = tuple(int(i) for i in first)
        kind = "NaN" if np.isnan(arr[where]) else "inf"
        raise InputError(
            f"{name}: {int(bad.sum())} non-finite value(s), first {kind} at index {where}; "
            "interpolate or drop gaps before passing the data"
        )
    return arr


def check_points(
    xy: ArrayLike,
    name: str = "xy",
    *,
    min_samples: int = 1,
    allow_single: bool = False,
    dims: int = 2,
) -> FloatArray:
    """Return ``xy`` as a finite float64 ``(n, dims)`` array (``dims`` 2: the planar shoulder
    frame; 3: with z up).

    ``allow_single`` accepts one point of shape ``(dims,)`` and returns it as ``(1, dims)``.
    """
    arr = _as_float_array(xy, name)
    if allow_single and arr.shape == (dims,):
        arr = arr.reshape(1, dims)
    if arr.ndim != 2 or arr.shape[1] != dims:
        raise InputError(f"{name}: expected shape (n, {dims}), got {arr.shape}")
    if arr.shape[0] < min_samples:
        raise InputError(
            f"{name}: needs at least {min_samples} samples, got {arr.shape[0]}; "
            "record longer or lower the model's requirements"
        )
    return check_finite(arr, name)


def check_same_length(**arrays: Any) -> int:
    """All arrays share their first dimension; return it."""
    lengths = {name: len(a) for name, a in arrays.items()}
    if len(set(lengths.values())) > 1:
        listing = ", ".join(f"{k}={v}" for k, v in lengths.items())
        raise InputError(
            f"mismatched lengths ({listing}); the streams must be sampled together "
            "(resample and align them first)"
        )
    return next(iter(lengths.values()))


def check_moving(xy: FloatArray, name: str, *, min_std_m: float = 1e-4) -> FloatArray:
    """Refuse data with (almost) no motion, which no model can be fitted to."""
    cols = xy.reshape(len(xy), -1)
    # column by column: np.var(axis=0) over two-element rows is ~10x slower on 10^6 points
    spread = float(np.sqrt(sum(np.var(cols[:, k]) for k in range(cols.shape[1]))))
    if spread < min_std_m:
        raise InputError(
            f"{name}: no motion (position spread {spread:.2e} m); the subject did not move "
            "or the marker was frozen"
        )
    return xy


def check_metres(xy: FloatArray, name: str, *, max_abs_m: float = 3.0) -> FloatArray:
    """Refuse positions that look like millimetres when metres are declared.

    Human and PR2 arm positions in a shoulder frame stay within about 1.5 m; values beyond
    ``max_abs_m`` almost surely mean millimetres.
    """
    peak = float(np.max(np.abs(xy))) if xy.size else 0.0
    if peak > max_abs_m:
        raise UnitsError(
            f"{name}: values up to {peak:.1f} look like millimetres, but metres are declared; "
            "divide by 1000 or declare units='mm'"
        )
    return xy


def check_millimetres(xy: FloatArray, name: str, *, min_peak_mm: float = 5.0) -> FloatArray:
    """Refuse positions that look like metres when millimetres are declared."""
    peak = float(np.max(np.abs(xy))) if xy.size else 0.0
    if 0.0 < peak < min_peak_mm:
        raise UnitsError(
            f"{name}: values at most {peak:.3f} look like metres, but millimetres are declared; "
            "multiply by 1000 or declare units='m'"
        )
    return xy


def check_positive(value: float, name: str) -> float:
    """A finite, strictly positive scalar parameter."""
    if not np.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a finite positive number, got {value!r}")
    return float(value)


def parse_document(
    model: type[Model],
    doc: object,
    where: str,
    *,
    error: type[TeleoplabError] = FileFormatError,
) -> Model:
    """``doc`` (parsed JSON or a dict) validated by the pydantic ``model``, or ``error``
    naming each field that is wrong, what it should be and what it is.

    The one schema mechanism for teleoplab's files (recording metadata, XDF and C3D metadata,
    mapping and protocol files): every file edge parses its document through here, so a list
    where a number belongs, a huge integer or a deeply nested value is a clear message.
    """
    from pydantic import ValidationError

    if _depth(doc) > MAX_JSON_DEPTH:
        raise error(f"{where}: nested deeper than {MAX_JSON_DEPTH} levels; not a teleoplab file")
    try:
        return model.model_validate(doc)
    except ValidationError as exc:
        raise error(f"{where}: {describe_errors(exc)}") from None
    except (ValueError, TypeError, OverflowError, RecursionError) as exc:  # a validator's own
        raise error(f"{where}: {exc}") from None


def load_json(
    text: str | bytes, where: str, *, error: type[TeleoplabError] = FileFormatError
) -> Any:
    """``json.loads`` whose every failure (bad JSON, a number over Python's digit limit,
    nesting past the recursion limit, undecodable bytes) is ``error`` naming ``where``."""
    import json

    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{where}: invalid JSON ({exc})") from None
    except (ValueError, RecursionError, UnicodeDecodeError) as exc:
        raise error(f"{where}: not a JSON document teleoplab reads ({exc})") from None


def describe_errors(exc: Any, limit: int = 5) -> str:
    """A pydantic ``ValidationError`` as one line: ``field: problem (got value)``, ..."""
    parts = []
    for e in exc.errors()[:limit]:
        loc = ".".join(str(x) for x in e["loc"]) or "document"
        if e["type"] == "missing":
            parts.append(f"{loc}: missing")
            continue
        got = repr(e.get("input"))
        got = got if len(got) <= 40 else got[:37] + "..."
        parts.append(f"{loc}: {e['msg'][:1].lower()}{e['msg'][1:]} (got {got})")
    more = exc.error_count() - limit
    return "; ".join(parts) + (f"; and {more} more" if more > 0 else "")


def _depth(doc: object, limit: int = MAX_JSON_DEPTH + 1) -> int:
    """Nesting depth of lists and dicts, counted without recursion, up to ``limit``."""
    stack, deepest = [(doc, 0)], 0
    while stack:
        node, d = stack.pop()
        if d >= limit:
            return d
        deepest = max(deepest, d)
        if isinstance(node, dict):
            stack += [(v, d + 1) for v in node.values()]
        elif isinstance(node, list | tuple):
            stack += [(v, d + 1) for v in node]
    return deepest


__all__ = [
    "MAX_JSON_DEPTH",
    "FloatArray",
    "check_finite",
    "check_metres",
    "check_millimetres",
    "check_moving",
    "check_points",
    "check_positive",
    "check_same_length",
    "describe_errors",
    "load_json",
    "parse_document",
]
