"""Reading session logs back, including logs whose writer was killed.

The file is read front to back with MCAP's stream reader, so no summary or index is needed:
a log whose writer died has everything up to its last flush. A record cut short by the end
of the file is a truncated tail (tolerated, ``Session.complete`` is False); anything else
that does not decode is corruption and raises :class:`~teleoplab.errors.FileFormatError`.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import zstandard
from mcap.exceptions import EndOfFile, McapError, RecordLengthLimitExceeded
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from teleoplab.errors import FileFormatError, InputError, TeleoplabError
from teleoplab.io._cdr_block import decode_block
from teleoplab.io.sessionlog_format import (
    EVENTS_TOPIC,
    FORMAT_VERSION,
    SESSION_METADATA,
    SPEC_KEY,
    Event,
    Session,
    Stream,
    StreamSpec,
)
from teleoplab.validation import load_json

_MCAP_MAGIC = b"\x89MCAP0\r\n"
# What a damaged record raises: MCAP's own errors, CRC mismatches (ValueError), bad JSON or
# keys, and the LZ4 (RuntimeError) and zstd decompressors' errors.
_CORRUPT = (
    McapError,
    ValueError,
    KeyError,
    TypeError,
    RuntimeError,
    struct.error,
    zstandard.ZstdError,
)


class _Collector:
    """Accumulates the records of one file into a Session."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.metadata: dict[str, Any] = {}
        self.seen_metadata = False
        self.specs: dict[int, StreamSpec] = {}
        self.events_channel: int | None = None
        self.blocks: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
        self.events: list[Event] = []
        self.saw_footer = False
        self.complete = False  # footer and closing magic both read

    def take(self, record: Any) -> None:
        """One record; a damaged one (bad JSON, missing or mistyped fields) is a
        :class:`~teleoplab.errors.FileFormatError` naming the file and the record kind."""
        try:
            self._take(record)
        except TeleoplabError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            kind = type(record).__name__.lower()
            raise FileFormatError(
                f"{self.path}: a damaged {kind} record ({type(exc).__name__}: {exc})"
            ) from None

    def _take(self, record: Any) -> None:
        if isinstance(record, Metadata) and record.name == SESSION_METADATA:
            self._take_metadata(record)
        elif isinstance(record, Channel):
            self._take_channel(record)
        elif isinstance(record, Message):
            self._take_message(record)
        elif isinstance(record, Footer):
            self.saw_footer = True
        elif isinstance(record, Schema):
            pass  # the channel's spec (its metadata) is what the reader needs

    def _take_metadata(self, record: Metadata) -> None:
        where = f"{self.path}: metadata"
        decoded = {
            key: load_json(value, f"{where} {key!r}") for key, value in record.metadata.items()
        }
        version = decoded.get("format_version", self.metadata.get("format_version"))
        if not isinstance(version, int) or not 1 <= version <= FORMAT_VERSION:
            raise FileFormatError(
                f"{self.path}: session-log format {version!r} is not one this teleoplab reads "
                f"(1 to {FORMAT_VERSION}); a file from a newer teleoplab needs an upgrade"
            )
        self.metadata.update(decoded)
        self.seen_metadata = True

    def _take_channel(self, record: Channel) -> None:
        if record.topic == EVENTS_TOPIC:
            self.events_channel = record.id
        elif SPEC_KEY in record.metadata:
            spec = StreamSpec.from_json(json.loads(record.metadata[SPEC_KEY]))
            self.specs[record.id] = spec
            self.blocks.setdefault(spec.name, [])

    def _take_message(self, record: Message) -> None:
        spec = self.specs.get(record.channel_id)
        if spec is not None:
            where = f"{self.path}: stream {spec.name!r} block {record.sequence}"
            self.blocks[spec.name].append(decode_block(record.data, len(spec.fields), where))
        elif record.channel_id == self.events_channel:
            d = json.loads(record.data)
            self.events.append(Event(float(d["t_s"]), str(d["kind"]), dict(d["data"])))

    def session(self) -> Session:
        if not self.seen_metadata:
            raise FileFormatError(
                f"{self.path}: an MCAP file but not a teleoplab session log (no "
                f"{SESSION_METADATA!r} metadata record)"
            )
        streams = {}
        for spec in self.specs.values():
            blocks = self.blocks[spec.name]
            t_s = np.concatenate([b[0] for b in blocks]) if blocks else np.empty(0)
            k = len(spec.fields)
            values = np.concatenate([b[1] for b in blocks]) if blocks else np.empty((0, k))
            streams[spec.name] = Stream(spec, t_s, values)
        return Session(
            metadata=self.metadata,
            streams=streams,
            events=sorted(self.events, key=lambda e: e.t_s),
            complete=self.complete,
            format_version=int(self.metadata["format_version"]),
        )


def read_session(path: str | Path) -> Session:
    """Read a session log written by :class:`SessionLogWriter`, complete or cut short."""
    records = Records(path)
    collector = _Collector(records.path)
    for record in records:
        collector.take(record)
    collector.complete = collector.saw_footer and records.ended_cleanly
    return collector.session()


class Records:
    """Every MCAP record of ``path`` in file order, up to a tail cut short by a kill (the
    records before it are yielded; ``ended_cleanly`` is then False); corruption before the
    end raises :class:`~teleoplab.errors.FileFormatError`."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.ended_cleanly = False

    def __iter__(self) -> Iterator[Any]:
        path = self.path
        if not path.is_file():
            raise InputError(f"{path}: no such session log")
        with path.open("rb") as f:
            if f.read(len(_MCAP_MAGIC)) != _MCAP_MAGIC:
                raise FileFormatError(f"{path}: not an MCAP file (bad magic); is it a session log?")
            f.seek(0)
            size = path.stat().st_size
            reader = StreamReader(f, validate_crcs=True, record_size_limit=size)
            try:
                yield from reader.records
                self.ended_cleanly = True
            except (EndOfFile, RecordLengthLimitExceeded):
                pass  # a record runs past the end: the writer was killed mid-record
            except FileFormatError:
                raise
            except _CORRUPT as exc:
                if f.tell() < size:
                    raise FileFormatError(
                        f"{path}: corrupt before byte {f.tell()} of {size} "
                        f"({type(exc).__name__}: {exc})"
                    ) from None
                # else the failing record reached the end of the file: a truncated tail


__all__ = ["Records", "read_session"]
