"""A session log cut short by a kill, rewritten as a complete MCAP file.

A process killed while it writes a session log (a simulated or replayed run on the virtual
clock writes in its own process) leaves a file without its summary and footer. teleoplab's
reader does not need them, but standard MCAP readers that seek (``mcap``'s ``make_reader``,
Foxglove's indexed reader) refuse it. :func:`recover_session` reads every record up to the
last complete one (:class:`~teleoplab.io.sessionlog_reader.Records`) and writes them,
byte for byte, through ``mcap``'s own writer, which adds the chunk indexes, the summary and
the footer. ``teleoplab recover LOG --out FIXED`` runs it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.records import Attachment, Channel, Footer, Header, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer

from teleoplab.errors import InputError
from teleoplab.io.sessionlog_reader import Records


@dataclass(frozen=True)
class Recovered:
    """What :func:`recover_session` wrote: messages and metadata records kept, and whether
    the source already was complete (had its footer)."""

    path: Path
    messages: int
    metadata_records: int
    was_complete: bool


class _Rewriter:
    """Copies records into a new MCAP writer, renumbering schemas and channels."""

    def __init__(self, writer: Writer) -> None:
        self.writer = writer
        self.schemas: dict[int, int] = {0: 0}
        self.channels: dict[int, int] = {}
        self.messages = self.metadata = 0
        self.complete = self.started = False

    def take(self, record: Any) -> None:
        if isinstance(record, Header):
            self.writer.start(profile=record.profile, library=record.library)
            self.started = True
        elif isinstance(record, Schema):
            self.schemas[record.id] = self.writer.register_schema(
                record.name, record.encoding, record.data
            )
        elif isinstance(record, Channel):
            self.channels[record.id] = self.writer.register_channel(
                topic=record.topic,
                message_encoding=record.message_encoding,
                schema_id=self.schemas.get(record.schema_id, 0),
                metadata=record.metadata,
            )
        elif isinstance(record, Message) and record.channel_id in self.channels:
            self.writer.add_message(
                self.channels[record.channel_id], record.log_time, record.data,
                record.publish_time, record.sequence,
            )  # fmt: skip
            self.messages += 1
        elif isinstance(record, Metadata):
            self.writer.add_metadata(record.name, record.metadata)
            self.metadata += 1
        elif isinstance(record, Attachment):
            self.writer.add_attachment(record.create_time, record.log_time, record.name,
                                       record.media_type, record.data)  # fmt: skip
        elif isinstance(record, Footer):
            self.complete = True


def recover_session(src: str | Path, dst: str | Path) -> Recovered:
    """Rewrite the log ``src`` (complete or cut short) as a complete MCAP file at ``dst``."""
    src, dst = Path(src), Path(dst)
    if dst.resolve() == src.resolve():
        raise InputError(f"{dst}: write the recovered log to another file than the original")
    tmp = dst.with_name(dst.name + ".tmp")
    with tmp.open("wb") as f:
        rewriter, records = _Rewriter(Writer(f, compression=CompressionType.LZ4)), Records(src)
        for record in records:
            rewriter.take(record)
        if not rewriter.started:
            raise InputError(f"{src}: the file ends before its MCAP header; nothing to recover")
        rewriter.writer.finish()
    tmp.replace(dst)  # a kill during recovery never leaves a half file under the real name
    complete = rewriter.complete and records.ended_cleanly
    return Recovered(dst, rewriter.messages, rewriter.metadata, complete)


__all__ = ["Recovered", "recover_session"]
