"""The console's WebSocket messages: schema, validation and the per-client rate limits.

Every client frame is parsed here before anything acts on it (docs/console-protocol.md), by
one pydantic v2 ``TypeAdapter`` over a union of ``TypedDict`` schemas tagged by ``type``
(pydantic-core parses the JSON and validates in one pass: a pointer message costs a few
microseconds, ``bench/console_messages.py``). A frame over :data:`MAX_MESSAGE_BYTES` (or an
``answer`` over :data:`MAX_ANSWER_BYTES`), a non-object, an unknown ``type``, a missing or
mistyped field or a value out of range raises :class:`MessageError` with the protocol's error
code. Free-form JSON (``answer.data``, ``start.options``) must be finite (no NaN, Infinity or
1e400), its integers exact in a JavaScript number, and at most :data:`MAX_JSON_DEPTH` deep, so
nothing the runtime thread later logs or computes with can fail on it. A pointer sample must
lie on the canvas it names (the page clamps to it): a sample far outside the view would map
to a hand the person never showed. A pointer message may carry ``yaw_rad``, the hand's turn
about the vertical (the human shoulder frame's +z, counterclockwise seen from above positive)
in [-pi, pi] at its samples, from the page's wheel or keys.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal, NotRequired, TypeAlias

from pydantic import AfterValidator, ConfigDict, Field, JsonValue, TypeAdapter, ValidationError
from typing_extensions import TypedDict  # pydantic needs this one on Python < 3.12

from teleoplab.errors import InputError

MAX_MESSAGE_BYTES = 64 * 1024
#: an answer is a person's click on a screen (a TLX of six ratings is ~150 bytes)
MAX_ANSWER_BYTES = 4 * 1024
RATE_LIMIT_PER_S = 500
#: answers a second: a person submits a screen at most a few times a second
ANSWER_RATE_PER_S = 10
MAX_SAMPLES = 256
MAX_CANVAS_PX = 16384
#: a sample may lie this far off the canvas: the page clamps to its CSS box but sends the
#: box's size rounded to 0.01 px (pointer.js)
CANVAS_MARGIN_PX = 1.0
MAX_SEQ = 2**53 - 1  # exact in a JavaScript number
MAX_JSON_DEPTH = 10  # nesting of answer.data / start.options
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


# -- the schema ------------------------------------------------------------------------------
def _plain_json(value: Any, depth: int = 0) -> Any:
    """Free-form JSON the runtime can log: finite, exact integers, at most MAX_JSON_DEPTH."""
    if depth > MAX_JSON_DEPTH:
        raise ValueError(f"nested deeper than {MAX_JSON_DEPTH} levels")
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"numbers must be finite, got {value}")
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_SEQ:
        raise ValueError("integers must be exact in a JavaScript number (|n| < 2**53)")
    if isinstance(value, dict):
        for item in value.values():
            _plain_json(item, depth + 1)
    elif isinstance(value, list):
        for item in value:
            _plain_json(item, depth + 1)
    return value


Finite = Annotated[float, Field(allow_inf_nan=False)]
TimeMs = Annotated[float, Field(ge=0.0, le=1e15, allow_inf_nan=False)]
Seq = Annotated[int, Field(ge=0, le=MAX_SEQ)]
CanvasPx = Annotated[float, Field(ge=1, le=MAX_CANVAS_PX, allow_inf_nan=False)]
FreeJson = Annotated[dict[str, JsonValue], AfterValidator(_plain_json)]
Sample: TypeAlias = tuple[TimeMs, Finite, Finite, Annotated[int, Field(ge=0, le=0xFFFF)]]
YawRad = Annotated[float, Field(ge=-math.pi, le=math.pi, allow_inf_nan=False)]


class _Message(TypedDict):
    __pydantic_config__ = ConfigDict(strict=True)  # type: ignore[misc]


class Hello(_Message):
    type: Literal["hello"]
    role: Literal["driver", "viewer", "participant"]


class Pointer(_Message):
    type: Literal["pointer"]
    seq: Seq
    canvas_px: tuple[CanvasPx, CanvasPx]
    samples: Annotated[list[Sample], Field(min_length=1, max_length=MAX_SAMPLES)]
    yaw_rad: NotRequired[YawRad]  # the hand's yaw about the vertical (absent: not turned)


def _on_canvas(msg: Pointer) -> Pointer:
    w, h = msg["canvas_px"]
    m = CANVAS_MARGIN_PX
    for _, x, y, _ in msg["samples"]:
        if not (-m <= x <= w + m and -m <= y <= h + m):
            raise ValueError(f"sample ({x}, {y}) px is off the {w} x {h} px canvas")
    return msg


class Aperture(_Message):
    type: Literal["aperture"]
    seq: Seq
    value: Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)]


class Start(_Message):
    type: Literal["start"]
    activity: Literal["free", "calibration", "targeting", "gripper"]
    options: NotRequired[FreeJson]


class Stop(_Message):
    type: Literal["stop"]


class Clutch(_Message):
    type: Literal["clutch"]
    engaged: bool


class Estop(_Message):
    type: Literal["estop"]


class Resume(_Message):
    type: Literal["resume"]


class Answer(_Message):
    type: Literal["answer"]
    screen: Annotated[str, Field(min_length=1, max_length=64)]
    data: FreeJson


class Ping(_Message):
    type: Literal["ping"]
    t_ms: TimeMs


_CLIENT_MESSAGE = Annotated[
    Hello
    | Annotated[Pointer, AfterValidator(_on_canvas)]
    | Aperture
    | Start
    | Stop
    | Clutch
    | Estop
    | Resume
    | Answer
    | Ping,
    Field(discriminator="type"),
]
_ADAPTER: TypeAdapter[Any] = TypeAdapter(_CLIENT_MESSAGE)
CLIENT_TYPES = (
    "hello",
    "pointer",
    "aperture",
    "start",
    "stop",
    "clutch",
    "estop",
    "resume",
    "answer",
    "ping",
)
DRIVER_ONLY = ("pointer", "aperture", "start", "stop", "clutch", "estop", "resume", "answer")
#: what the participant's view (/participant) may send besides hello and ping: its hand, its
#: answers to the surveys, its clutch and e-stop; never start, stop or resume.
PARTICIPANT_MAY = ("pointer", "aperture", "clutch", "estop", "answer")


def parse_message(text: str | bytes) -> dict[str, Any]:
    """Decode and validate one client frame; returns the message (a dict with ``type``)."""
    size = len(text)
    if isinstance(text, str) and 4 * size > MAX_MESSAGE_BYTES:  # UTF-8: up to 4 bytes a char
        size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_MESSAGE_BYTES:
        raise MessageError("too_large", f"message of {size} bytes > {MAX_MESSAGE_BYTES}")
    try:
        msg: dict[str, Any] = _ADAPTER.validate_json(text)
    except ValidationError as exc:
        raise MessageError("bad_message", _explain(exc)) from None
    except (ValueError, UnicodeError) as exc:  # not text at all
        raise MessageError("bad_message", f"not JSON: {exc}") from None
    if msg["type"] == "answer" and size > MAX_ANSWER_BYTES:
        raise MessageError("too_large", f"answer of {size} bytes > {MAX_ANSWER_BYTES}")
    if msg["type"] == "start":
        msg.setdefault("options", {})
    return msg


def _explain(exc: ValidationError) -> str:
    """pydantic's first complaint, as one line naming the field."""
    error = exc.errors(include_url=False)[0]
    kind = error["type"]
    if kind == "json_invalid":
        return f"not JSON: {error['msg']}"
    if kind in ("model_attributes_type", "dict_type", "model_type") and not error["loc"]:
        return "a message must be a JSON object"
    if kind == "union_tag_invalid" or kind == "union_tag_not_found":
        return f"unknown message type: {error['msg']}"
    where = ".".join(str(part) for part in error["loc"])
    return f"{where}: {error['msg'].removeprefix('Value error, ')}"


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
    "ANSWER_RATE_PER_S",
    "CLIENT_TYPES",
    "DRIVER_ONLY",
    "ERROR_CODES",
    "MAX_ANSWER_BYTES",
    "MAX_MESSAGE_BYTES",
    "PARTICIPANT_MAY",
    "RATE_LIMIT_PER_S",
    "MessageError",
    "RateLimiter",
    "error_message",
    "parse_message",
]
