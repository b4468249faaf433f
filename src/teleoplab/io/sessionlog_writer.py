"""Streaming, crash-safe writing of session logs (MCAP).

``write`` only copies a sample into a per-stream numpy buffer (about a microsecond). A full
buffer becomes one columnar block message; every ``flush_interval_s`` of wall-clock time all
pending blocks are closed into one LZ4 chunk and pushed to the operating system, so a killed
process loses at most that interval. The file is valid MCAP at every flush boundary except
for the missing summary, which :func:`teleoplab.io.sessionlog.read_session` does not need.
Not thread-safe: one writer per thread.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer

from teleoplab.errors import InputError
from teleoplab.io._cdr_block import encode_block, ros2msg_schema
from teleoplab.io.sessionlog_format import (
    EVENTS_TOPIC,
    FORMAT_VERSION,
    SESSION_METADATA,
    SPEC_KEY,
    TIME_COLUMN,
    StreamSpec,
)
from teleoplab.validation import FloatArray

_INF = float("inf")
_RESERVED_METADATA = {"format_version", "software_version"}

_EVENT_SCHEMA = {
    "type": "object",
    "title": "teleoplab event",
    "properties": {
        "t_s": {"type": "number", "description": "session clock, s"},
        "kind": {"type": "string"},
        "data": {"type": "object"},
    },
    "required": ["t_s", "kind", "data"],
}


BlockListener = Callable[[StreamSpec, FloatArray, FloatArray], None]


def _ns(t_s: float) -> int:
    """MCAP log time (unsigned ns); the exact float64 time is in the message itself."""
    return max(0, round(t_s * 1e9))


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


class _StreamBuffer:
    """Samples of one stream since its last block, in preallocated arrays."""

    def __init__(self, spec: StreamSpec, channel_id: int, capacity: int) -> None:
        self.spec = spec
        self.channel_id = channel_id
        self.k = len(spec.fields)
        self.t_s = np.empty(capacity)
        self.values = np.empty((capacity, self.k))
        self.n = 0
        self.last_t_s = -np.inf
        self.sequence = 0


class SessionLogWriter:
    """Write one session log.

    ``metadata`` (subject, protocol, motion, trial, mapping, configuration, ...) must be
    JSON-serialisable; the format and software versions are added. ``flush_interval_s`` is
    the most wall-clock time a crash can lose; ``fsync`` also survives power loss, at the cost
    of a disk sync per flush.
    """

    def __init__(
        self,
        path: str | Path,
        metadata: dict[str, Any] | None = None,
        *,
        flush_interval_s: float = 0.5,
        block_samples: int = 1024,
        fsync: bool = False,
    ) -> None:
        if not 0 < flush_interval_s <= 1.0:
            raise InputError(
                f"flush_interval_s must be in (0, 1] s so a crash loses at most a second, "
                f"got {flush_interval_s}"
            )
        if block_samples < 1:
            raise InputError(f"block_samples must be >= 1, got {block_samples}")
        self.path = Path(path)
        self._flush_interval_s = float(flush_interval_s)
        self._block_samples = int(block_samples)
        self._fsync = fsync
        self._idle_flushing = False
        self._buffers: dict[str, _StreamBuffer] = {}
        self._listeners: list[BlockListener] = []
        self._raw_sequence = 0
        self._file: IO[bytes] | None = self.path.open("wb")
        # Chunks are closed by our flushes, not by size: 64 MiB is only a safety net.
        self._mcap = Writer(self._file, chunk_size=64 << 20, compression=CompressionType.LZ4)
        self._mcap.start(library=f"teleoplab {_software_version()} sessionlog {FORMAT_VERSION}")
        self._add_metadata(
            {
                "format_version": FORMAT_VERSION,
                "software_version": _software_version(),
                "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            }
        )
        self.update_metadata(metadata or {})
        self._events_channel = self._register_events()
        self._event_sequence = 0
        self.flush()

    # -- declaring -------------------------------------------------------------------------
    def add_stream(self, spec: StreamSpec) -> None:
        """Declare a stream before writing to it."""
        self._check_open()
        if spec.name in self._buffers or spec.name == EVENTS_TOPIC:
            raise InputError(f"stream {spec.name!r} is already declared in {self.path}")
        columns = (TIME_COLUMN, *spec.fields)
        comments = ("s, session clock", *(f"{u}, frame {spec.frame or '-'}" for u in spec.units))
        schema_id = self._mcap.register_schema(
            name=f"teleoplab_msgs/msg/{_camel(spec.name)}Block",
            encoding=SchemaEncoding.ROS2,
            data=ros2msg_schema(columns, comments),
        )
        channel_id = self._mcap.register_channel(
            topic=spec.name,
            message_encoding=MessageEncoding.CDR,
            schema_id=schema_id,
            metadata={SPEC_KEY: json.dumps(spec.to_json())},
        )
        self._buffers[spec.name] = _StreamBuffer(spec, channel_id, self._block_samples)

    def add_raw_channel(
        self, topic: str, schema: tuple[str, str, bytes], message_encoding: str
    ) -> int:
        """A channel of already-encoded messages beside the streams (the Foxglove 3-D view's,
        :mod:`teleoplab.io.foxglove_view`); ``schema`` is ``(name, encoding, data)``, or
        ``("", "", b"")`` for schemaless JSON. Readers of streams skip such channels."""
        self._check_open()
        name, encoding, data = schema
        schema_id = self._mcap.register_schema(name, encoding, data) if name else 0
        return self._mcap.register_channel(topic, message_encoding, schema_id)

    def write_raw(self, channel_id: int, t_ns: int, data: bytes) -> None:
        """One encoded message on a channel of :meth:`add_raw_channel`."""
        self._check_open()
        self._mcap.add_message(channel_id, t_ns, data, t_ns, self._raw_sequence)
        self._raw_sequence += 1

    def add_block_listener(self, listener: BlockListener) -> None:
        """Call ``listener(spec, t_s, values)`` with each block as it is written (the 3-D
        view derives its messages from them); blocks, not samples, so a listener costs per
        block."""
        self._listeners.append(listener)

    def update_metadata(self, metadata: dict[str, Any]) -> None:
        """Add or replace session metadata (later records win when read back)."""
        self._check_open()
        reserved = set(metadata) & _RESERVED_METADATA
        if reserved:
            raise InputError(f"session metadata keys {sorted(reserved)} are set by the writer")
        self._add_metadata(metadata)

    def _add_metadata(self, metadata: dict[str, Any]) -> None:
        try:
            encoded = {key: json.dumps(value, allow_nan=False) for key, value in metadata.items()}
        except (TypeError, ValueError) as exc:
            raise InputError(f"session metadata must be JSON-serialisable: {exc}") from None
        self._mcap.add_metadata(SESSION_METADATA, encoded)

    # -- writing ---------------------------------------------------------------------------
    def write(self, name: str, t_s: float, values: Any) -> None:
        """Append one sample; ``values`` has one number per field (a scalar for one field)."""
        buf = self._buffer(name)
        if not buf.last_t_s <= t_s < _INF:  # also refuses NaN
            raise InputError(
                f"stream {name!r}: time {t_s} s is before the previous sample "
                f"({buf.last_t_s} s) or not a number; samples must come in time order"
            )
        try:
            if buf.k > 1 and isinstance(values, float | int):
                raise ValueError("one number for several fields")
            buf.values[buf.n] = values
        except (ValueError, TypeError):
            raise InputError(
                f"stream {name!r}: expected {buf.k} value(s) {buf.spec.fields}, got {values!r}"
            ) from None
        buf.t_s[buf.n] = t_s
        buf.last_t_s = t_s
        buf.n += 1
        if buf.n == len(buf.t_s):
            self._emit(buf)
        self._flush_if_due()

    def write_block(self, name: str, t_s: Any, values: Any) -> None:
        """Append ``n`` samples at once: ``t_s`` shape ``(n,)``, ``values`` shape ``(n, k)``."""
        buf = self._buffer(name)
        t_arr, v_arr = _check_block(name, buf, t_s, values)
        start = 0
        while start < len(t_arr):
            take = min(len(buf.t_s) - buf.n, len(t_arr) - start)
            buf.t_s[buf.n : buf.n + take] = t_arr[start : start + take]
            buf.values[buf.n : buf.n + take] = v_arr[start : start + take]
            buf.n += take
            start += take
            if buf.n == len(buf.t_s):
                self._emit(buf)
        if len(t_arr):
            buf.last_t_s = float(t_arr[-1])
        self._flush_if_due()

    def event(self, t_s: float, kind: str, data: dict[str, Any] | None = None) -> None:
        """Record a discrete event (written with the next flush)."""
        self._check_open()
        try:
            payload = json.dumps(
                {"t_s": float(t_s), "kind": str(kind), "data": data or {}}, allow_nan=False
            )
        except (TypeError, ValueError) as exc:
            raise InputError(f"event {kind!r}: data must be JSON-serialisable ({exc})") from None
        self._mcap.add_message(
            self._events_channel, _ns(t_s), payload.encode(), _ns(t_s), self._event_sequence
        )
        self._event_sequence += 1
        self._flush_if_due()

    # -- flushing and closing --------------------------------------------------------------
    def flush(self) -> None:
        """Push every buffered sample to the operating system now."""
        self._check_open()
        for buf in self._buffers.values():
            self._emit(buf)
        self._mcap.flush()
        if self._fsync and self._file is not None:
            os.fsync(self._file.fileno())
        self._next_flush = time.monotonic() + self._flush_interval_s

    def close(self) -> None:
        """Write what is pending and the MCAP summary; safe to call twice."""
        if self._file is None:
            return
        for buf in self._buffers.values():
            self._emit(buf)
        self._mcap.finish()
        self._file.close()
        self._file = None
        self._buffers = {}  # so a late write() reports "closed" without a check per sample

    @property
    def closed(self) -> bool:
        return self._file is None

    def __enter__(self) -> SessionLogWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -- internals -------------------------------------------------------------------------
    def _buffer(self, name: str) -> _StreamBuffer:
        try:
            return self._buffers[name]
        except KeyError:
            self._check_open()
            raise InputError(
                f"unknown stream {name!r}; declare it with add_stream(StreamSpec(...)) first "
                f"(declared: {sorted(self._buffers)})"
            ) from None

    def _emit(self, buf: _StreamBuffer) -> None:
        if buf.n == 0:
            return
        for listener in self._listeners:
            listener(buf.spec, buf.t_s[: buf.n], buf.values[: buf.n])
        data = encode_block(buf.t_s[: buf.n], buf.values[: buf.n])
        t0 = _ns(float(buf.t_s[0]))
        self._mcap.add_message(buf.channel_id, t0, data, t0, buf.sequence)
        buf.sequence += 1
        buf.n = 0

    def _flush_if_due(self) -> None:
        # A caller that flushes in its idle time (flush_if_due) keeps writes free of flushes;
        # if it stops doing so, writes flush once the interval is overdue by half again.
        grace = 0.5 * self._flush_interval_s if self._idle_flushing else 0.0
        if time.monotonic() >= self._next_flush + grace:
            self.flush()

    def flush_if_due(self) -> bool:
        """Flush if the interval has passed; for loops to call in their idle time (so the
        flush does not land inside a deadline-bound stretch). Returns whether it flushed."""
        self._idle_flushing = True
        if time.monotonic() >= self._next_flush:
            self.flush()
            return True
        return False

    def _check_open(self) -> None:
        if self._file is None:
            raise InputError(f"session log {self.path} is closed")

    def _register_events(self) -> int:
        schema_id = self._mcap.register_schema(
            name="teleoplab.Event",
            encoding=SchemaEncoding.JSONSchema,
            data=json.dumps(_EVENT_SCHEMA).encode(),
        )
        return self._mcap.register_channel(
            topic=EVENTS_TOPIC, message_encoding=MessageEncoding.JSON, schema_id=schema_id
        )


def _check_block(
    name: str, buf: _StreamBuffer, t_s: Any, values: Any
) -> tuple[FloatArray, FloatArray]:
    t_arr = np.asarray(t_s, dtype=np.float64).reshape(-1)
    v_arr = np.asarray(values, dtype=np.float64)
    if v_arr.ndim == 1 and buf.k == 1:
        v_arr = v_arr.reshape(-1, 1)
    if v_arr.shape != (len(t_arr), buf.k):
        raise InputError(
            f"stream {name!r}: values shape {v_arr.shape} does not match "
            f"({len(t_arr)}, {buf.k}) for fields {buf.spec.fields}"
        )
    ordered = np.all(np.diff(t_arr) >= 0) and np.isfinite(t_arr).all()
    if len(t_arr) and not (t_arr[0] >= buf.last_t_s and ordered):
        raise InputError(
            f"stream {name!r}: block times must be finite and non-decreasing and start at or "
            f"after the previous sample ({buf.last_t_s} s)"
        )
    return t_arr, v_arr


def _software_version() -> str:
    from teleoplab import __version__

    return __version__


__all__ = ["SessionLogWriter"]
