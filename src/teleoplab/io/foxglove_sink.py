"""Where the 3-D view's Foxglove messages go: the session log's MCAP file, a live server.

The messages are the well-known Foxglove schemas (``foxglove.FrameTransforms``,
``foxglove.SceneUpdate``), built and protobuf-encoded by the Foxglove SDK (``foxglove-sdk``),
and JSON plot messages. A sink takes each encoded message once: :class:`McapSink` adds it to a
:class:`~teleoplab.io.sessionlog.SessionLogWriter` as its own channel beside the columnar
streams; :class:`LiveSink` logs it to a Foxglove WebSocket server (the SDK's, whose own
threads send it; a slow client's oldest messages are dropped there, never the caller's time).
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Protocol

from teleoplab.errors import DeviceError

if TYPE_CHECKING:
    import foxglove

    from teleoplab.io.sessionlog_writer import SessionLogWriter

PROTOBUF = "protobuf"
JSON = "json"
DEFAULT_HOST = "127.0.0.1"  # loopback only: a live view is for this machine
DEFAULT_PORT = 8765  # Foxglove's default WebSocket port


class SchemaDoc(Protocol):
    """A schema as ``foxglove.Schema`` gives it."""

    name: str
    encoding: str
    data: bytes


class Sink(Protocol):
    def channel(self, topic: str, schema: SchemaDoc | None, encoding: str) -> int: ...
    def write(self, channel: int, t_ns: int, data: bytes) -> None: ...


class McapSink:
    """Channels of the session log being written (additive: beside its own streams)."""

    def __init__(self, log: SessionLogWriter) -> None:
        self.log = log

    def channel(self, topic: str, schema: SchemaDoc | None, encoding: str) -> int:
        if schema is None:  # schemaless JSON, which Foxglove plots field by field
            return self.log.add_raw_channel(topic, ("", "", b""), encoding)
        return self.log.add_raw_channel(
            topic, (schema.name, schema.encoding, schema.data), encoding
        )

    def write(self, channel: int, t_ns: int, data: bytes) -> None:
        self.log.write_raw(channel, t_ns, data)


class LiveSink:
    """A Foxglove WebSocket server on ``host:port`` (``port`` 0: any free one) with its own
    context, so nothing else the process logs reaches it. ``port`` is the bound port."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> None:
        import foxglove

        self._foxglove = foxglove
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(
                name="teleoplab", host=host, port=port, context=self.context
            )
        except Exception as exc:  # the SDK raises its own error types for a busy port
            raise DeviceError(
                f"cannot start the Foxglove server on {host}:{port} ({exc}); choose another "
                "port with --foxglove-port"
            ) from None
        self.host, self.port = host, int(self.server.port)
        self._channels: list[foxglove.Channel] = []

    def channel(self, topic: str, schema: SchemaDoc | None, encoding: str) -> int:
        fx = self._foxglove
        doc = (
            None
            if schema is None
            else fx.Schema(name=schema.name, encoding=schema.encoding, data=schema.data)
        )
        self._channels.append(
            fx.Channel(topic, message_encoding=encoding, schema=doc, context=self.context)
        )
        return len(self._channels) - 1

    def write(self, channel: int, t_ns: int, data: bytes) -> None:
        self._channels[channel].log(data, log_time=t_ns)

    def close(self) -> None:
        self.server.stop()


class Fanout:
    """Every message to each of several sinks (the file and the live server)."""

    def __init__(self, sinks: list[Sink]) -> None:
        self.sinks = sinks
        self._ids: list[list[int]] = []

    def channel(self, topic: str, schema: SchemaDoc | None, encoding: str) -> int:
        self._ids.append([s.channel(topic, schema, encoding) for s in self.sinks])
        return len(self._ids) - 1

    def write(self, channel: int, t_ns: int, data: bytes) -> None:
        for sink, cid in zip(self.sinks, self._ids[channel], strict=True):
            sink.write(cid, t_ns, data)


def json_bytes(doc: dict[str, float]) -> bytes:
    """A plot message; NaN (an invalid reading) becomes null, which Foxglove leaves out."""
    return json.dumps({k: (v if v == v else None) for k, v in doc.items()}).encode()


__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "Fanout", "LiveSink", "McapSink", "Sink", "json_bytes"]
