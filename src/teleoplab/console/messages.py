"""The console's WebSocket messages: schema, validation and the per-client rate limit.

Every client frame is parsed here before anything acts on it (docs/console-protocol.md): a
frame over :data:`MAX_MESSAGE_BYTES`, a non-object, an unknown ``type``, a missing or
mistyped field or a value out of range raises :class:`MessageError` with the protocol's
error code. Validation is by hand on small dicts because the schema is a dozen fields and a
JSON-Schema library would cost more per 120 Hz pointer message than the check itself.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

from teleoplab.errors import InputError

MAX_MESSAGE_BYTES = 64 * 1024
RATE_LIMIT_PER_S = 500
MAX_SAMPLES = 256
MAX_CANVAS_PX = 16384
MAX_SEQ = 2**53 - 1  # exact in a JavaScript number
ROLES = ("driver", "viewer", "participant")
ACTIVITY_NAMES = ("free", "calibration", "targeting", "gripper")
ERROR_CODES = (
    "bad_message",
    "too_large",
    "rate_limited",
    "busy",
    "not_driver",
    "unauthorized",
    "bad_state",
    "activity_failed",
    "internal_error",
)


class MessageError(InputError):
    """A client message the server refuses; ``code`` is the protocol's error code."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code

    def reply(self) -> dict[str, Any]:
        return error_message(self.code, str(self))


def error_message(code: str, message: str) -> dict[str, Any]:
    if code not in ERROR_CODES:
        raise ValueError(f"unknown error code {code!r}")
    return {"type": "error", "code": code, "message": message}


def parse_message(text: str | bytes) -> dict[str, Any]:
    """Decode and validate one client frame; returns the message (a dict with ``type``)."""
    size = len(text)
    if isinstance(text, str) and 4 * size > MAX_MESSAGE_BYTES:  # UTF-8: up to 4 bytes a char
        size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_MESSAGE_BYTES:
        raise MessageError("too_large", f"message of {size} bytes > {MAX_MESSAGE_BYTES}")
    try:
        msg = json.loads(text)
    except (ValueError, UnicodeDecodeError) as exc:
        raise MessageError("bad_message", f"not JSON: {exc}") from None
    if not isinstance(msg, dict):
        raise MessageError("bad_message", "a message must be a JSON object")
    kind = msg.get("type")
    check = _SCHEMA.get(kind) if isinstance(kind, str) else None
    if check is None:
        raise MessageError("bad_message", f"unknown message type {kind!r}")
    check(msg)
    return msg


# -- field checks ----------------------------------------------------------------------------
def _bad(message: str) -> MessageError:
    return MessageError("bad_message", message)


def _number(msg: dict[str, Any], name: str, lo: float, hi: float) -> float:
    value = msg.get(name)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _bad(f"{msg['type']}.{name} must be a number, got {value!r}")
    if not (math.isfinite(value) and lo <= value <= hi):
        raise _bad(f"{msg['type']}.{name} must be in [{lo}, {hi}], got {value!r}")
    return float(value)


def _integer(msg: dict[str, Any], name: str, lo: int, hi: int) -> int:
    value = msg.get(name)
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise _bad(f"{msg['type']}.{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return value


def _object(msg: dict[str, Any], name: str, *, optional: bool = False) -> None:
    if optional and name not in msg:
        msg[name] = {}
    if not isinstance(msg.get(name), dict):
        raise _bad(f"{msg['type']}.{name} must be an object")


def _choice(msg: dict[str, Any], name: str, choices: tuple[str, ...]) -> None:
    if msg.get(name) not in choices:
        raise _bad(f"{msg['type']}.{name} must be one of {list(choices)}, got {msg.get(name)!r}")


def _check_hello(msg: dict[str, Any]) -> None:
    _choice(msg, "role", ROLES)


def _check_pointer(msg: dict[str, Any]) -> None:
    _integer(msg, "seq", 0, MAX_SEQ)
    canvas = msg.get("canvas_px")
    if not (isinstance(canvas, list) and len(canvas) == 2):
        raise _bad("pointer.canvas_px must be [width, height]")
    size = {"type": "pointer", "w": canvas[0], "h": canvas[1]}
    w, h = _number(size, "w", 1, MAX_CANVAS_PX), _number(size, "h", 1, MAX_CANVAS_PX)
    samples = msg.get("samples")
    if not (isinstance(samples, list) and 1 <= len(samples) <= MAX_SAMPLES):
        raise _bad(f"pointer.samples must be a list of 1 to {MAX_SAMPLES} samples")
    for s in samples:
        _check_sample(s, w, h)


def _check_sample(s: Any, w: float, h: float) -> None:
    if not (isinstance(s, list) and len(s) == 4):
        raise _bad("a pointer sample is [t_ms, x_px, y_px, buttons]")
    row = {"type": "pointer", "t_ms": s[0], "x_px": s[1], "y_px": s[2], "buttons": s[3]}
    _number(row, "t_ms", 0.0, 1e15)
    # pointer capture keeps reporting outside the canvas; allow a canvas either side
    _number(row, "x_px", -w, 2 * w)
    _number(row, "y_px", -h, 2 * h)
    _integer(row, "buttons", 0, 0xFFFF)


def _check_aperture(msg: dict[str, Any]) -> None:
    _integer(msg, "seq", 0, MAX_SEQ)
    _number(msg, "value", 0.0, 1.0)


def _check_start(msg: dict[str, Any]) -> None:
    _choice(msg, "activity", ACTIVITY_NAMES)
    _object(msg, "options", optional=True)


def _check_clutch(msg: dict[str, Any]) -> None:
    if not isinstance(msg.get("engaged"), bool):
        raise _bad("clutch.engaged must be true or false")


def _check_answer(msg: dict[str, Any]) -> None:
    screen = msg.get("screen")
    if not (isinstance(screen, str) and 0 < len(screen) <= 64):
        raise _bad("answer.screen must be the id of a screen")
    _object(msg, "data")


def _check_ping(msg: dict[str, Any]) -> None:
    _number(msg, "t_ms", 0.0, 1e15)


def _nothing(msg: dict[str, Any]) -> None:
    pass


_SCHEMA: dict[str, Callable[[dict[str, Any]], None]] = {
    "hello": _check_hello,
    "pointer": _check_pointer,
    "aperture": _check_aperture,
    "start": _check_start,
    "stop": _nothing,
    "clutch": _check_clutch,
    "estop": _nothing,
    "resume": _nothing,
    "answer": _check_answer,
    "ping": _check_ping,
}
CLIENT_TYPES = tuple(_SCHEMA)
DRIVER_ONLY = ("pointer", "aperture", "start", "stop", "clutch", "estop", "resume", "answer")
#: what the participant's view (/participant) may send besides hello and ping: its hand, its
#: answers to the surveys, its clutch and e-stop; never start, stop or resume.
PARTICIPANT_MAY = ("pointer", "aperture", "clutch", "estop", "answer")


class RateLimiter:
    """At most ``limit`` messages per one-second window; ``flood`` (twice the limit in one
    window) means the client keeps flooding and is to be disconnected."""

    def __init__(self, limit: int = RATE_LIMIT_PER_S, window_s: float = 1.0) -> None:
        self.limit = int(limit)
        self.window_s = float(window_s)
        self._start = -math.inf
        self._count = 0

    def admit(self, now_s: float) -> str:
        """``"ok"``, ``"limited"`` (first refused message of the window: answer it),
        ``"dropped"`` (later refused ones: drop silently) or ``"flood"``."""
        if now_s - self._start >= self.window_s:
            self._start, self._count = now_s, 0
        self._count += 1
        if self._count <= self.limit:
            return "ok"
        if self._count > 2 * self.limit:
            return "flood"
        return "limited" if self._count == self.limit + 1 else "dropped"


__all__ = [
    "ACTIVITY_NAMES",
    "CLIENT_TYPES",
    "DRIVER_ONLY",
    "ERROR_CODES",
    "MAX_MESSAGE_BYTES",
    "PARTICIPANT_MAY",
    "RATE_LIMIT_PER_S",
    "MessageError",
    "RateLimiter",
    "error_message",
    "parse_message",
]
