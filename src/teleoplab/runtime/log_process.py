"""The session log written by a child process, fed from the loop through shared memory.

In a wall-clock run the loop must not spend its slack encoding blocks, LZ4-compressing chunks
and waiting on the disk (a flush costs ~0.5 ms, and a write can block for tens of ms when the
kernel throttles dirty pages), nor share the GIL with a thread that does. :class:`ProcessLog`
has the :class:`~teleoplab.io.sessionlog.SessionLogWriter` interface the runtime and the
protocols use (``add_stream``, ``write``, ``event``, ``update_metadata``, ``close``), but
``write`` only copies the sample into a per-stream ring in shared memory (one numpy row and a
counter, about a microsecond); a child process — ordinary scheduling, on the cores the loop
does not use — drains the rings every ``drain_interval_s`` into a real ``SessionLogWriter``,
which flushes every ``flush_interval_s``. The log is the same file a direct writer makes.

Crash safety is better than in-process writing: if the loop's process is killed, the child
sees its pipe close, drains what the loop wrote up to its last tick and closes the log with
its summary. If the child dies or fails (a full disk), the loop sees it at the next tick
(:meth:`ProcessLog.flush_if_due` raises :class:`LogLostError`: the runtime's safe stop).
Events and metadata go over a pipe, sent by a thread of their own, so a child slow to read
never blocks the tick on a full pipe (a flood of large events once stalled it 25 ms); the
ring's counters are written after the
row (x86 and ARM keep a single writer's stores to one mapping ordered for the reader that sees
the counter, and CPython executes the two stores in program order).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import select
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Mapping
from multiprocessing.connection import Connection
from pathlib import Path
from typing import TYPE_CHECKING, Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import DeviceError, InputError, TeleoplabError
from teleoplab.io.sessionlog import StreamSpec
from teleoplab.validation import FloatArray

if TYPE_CHECKING:
    from teleoplab.io.foxglove_view import FoxgloveView, ViewSpec
    from teleoplab.io.sessionlog import SessionLogWriter

#: What a session writes its log through: in process, or a child process (one interface).
SessionLog: TypeAlias = "SessionLogWriter | ProcessLog"

_INF = float("inf")
_RESERVED_METADATA = {"format_version", "software_version"}
_HEADER = 2  # int64: rows written (by the loop), rows drained (by the child)
MAX_QUEUED = 10_000  # messages waiting for the sender thread; more events are dropped


def _ring_dir() -> str | None:
    """RAM-backed files where there are (Linux), the temp directory elsewhere."""
    return "/dev/shm" if os.path.isdir("/dev/shm") else None


def _map_ring(
    path: str, capacity: int, k: int, mode: Literal["r+", "w+"]
) -> tuple[np.ndarray[tuple[int], np.dtype[np.int64]], FloatArray]:
    """The counters and the rows of a ring file (``mode``: ``w+`` creates, ``r+`` attaches)."""
    mapped = np.memmap(path, np.float64, mode, shape=(_HEADER + capacity * (1 + k),))
    raw = mapped.view(np.ndarray)  # plain views: indexing a memmap subclass costs µs per row
    head = raw[:_HEADER].view(np.int64)
    return head, raw[_HEADER:].reshape(capacity, 1 + k)


class LogLostError(DeviceError):
    """The session-log process failed or died mid-run: nothing more reaches the log."""


class _Ring:
    """One stream's ring: ``rows[i % capacity] = (t_s, *values)``, counters in ``head``."""

    def __init__(self, spec: StreamSpec, capacity: int) -> None:
        self.spec, self.k, self.capacity = spec, len(spec.fields), capacity
        fd, self.file = tempfile.mkstemp(prefix=f"teleoplab-{spec.name}-", dir=_ring_dir())
        os.close(fd)
        self.head, self.rows = _map_ring(self.file, capacity, self.k, "w+")
        self.head[:] = 0
        self.n = 0  # rows written, the loop's own copy of head[0]
        self.last_t_s = -_INF
        self.dropped = 0  # rows the child had not drained when the ring came round

    def release(self) -> None:
        del self.head, self.rows
        with contextlib.suppress(FileNotFoundError):  # the child removes it if we died
            os.unlink(self.file)


class ProcessLog:
    """A session log at ``path`` written by a child process (see the module docstring).

    ``capacity_s``: seconds of 1 kHz samples each ring holds, the longest the child may fall
    behind before samples are dropped (counted, and reported as a ``log_overrun`` event).
    ``avoid_cpus``: cores the child must not run on (the loop's).
    """

    def __init__(
        self,
        path: str | Path,
        metadata: Mapping[str, object] | None = None,
        *,
        flush_interval_s: float = 0.1,
        drain_interval_s: float = 0.02,
        capacity_s: float = 4.0,
        rate_hz: float = 1000.0,
        avoid_cpus: set[int] | None = None,
    ) -> None:
        self.path = Path(path)
        self.lost: str | None = None  # why the child is gone, once the loop has seen it
        self._capacity = max(64, int(capacity_s * rate_hz))
        self._rings: dict[str, _Ring] = {}
        # A fresh interpreter (not fork: the loop's process has device threads; not
        # multiprocessing's spawn: it re-imports the caller's __main__), talking over a socket.
        ours, theirs = socket.socketpair()
        avoid = ",".join(str(c) for c in sorted(avoid_cpus or ())) or "-"
        self._proc = subprocess.Popen(
            [
                *(sys.executable, "-m", "teleoplab.runtime.log_child"),
                *(str(theirs.fileno()), str(self.path)),
                *(str(flush_interval_s), str(drain_interval_s), avoid),
            ],
            pass_fds=[theirs.fileno()],
            env={**os.environ, "PYTHONPATH": _package_root(os.environ.get("PYTHONPATH"))},
        )
        theirs.close()
        self._conn = Connection(ours.detach())
        # the per-tick liveness check: poll(2) on the pipe (Connection.poll costs ~10 µs)
        self._watch = select.poll()
        self._watch.register(self._conn.fileno(), select.POLLIN | select.POLLHUP)
        # Every message to the child goes through one sender thread, so a child that is slow
        # to read (a disk that stalls) never blocks the loop's tick on a full pipe.
        self._outbox: queue.SimpleQueue[tuple[object, ...] | None] = queue.SimpleQueue()
        self.events_dropped = 0
        self._sender = threading.Thread(
            target=self._send_loop, name="session-log-sender", daemon=True
        )
        self._sender.start()
        metadata = metadata or {}
        reserved = set(metadata) & _RESERVED_METADATA
        if reserved:
            raise InputError(f"session metadata keys {sorted(reserved)} are set by the writer")
        self._send(("open", _json_safe(metadata)))
        self._expect_ack()

    # -- the SessionLogWriter interface --------------------------------------------------------
    def add_stream(self, spec: StreamSpec) -> None:
        if spec.name in self._rings:
            raise InputError(f"stream {spec.name!r} is already declared in {self.path}")
        try:
            ring = _Ring(spec, self._capacity)
        except OSError as exc:
            raise DeviceError(
                f"cannot make the shared-memory ring of stream {spec.name!r} "
                f"({_ring_dir() or 'the temp folder'}): {exc}"
            ) from None
        self._rings[spec.name] = ring
        self._send(("stream", spec.to_json(), ring.file, self._capacity))
        self._expect_ack()

    def write(self, name: str, t_s: float, values: ArrayLike) -> None:
        """Copy one sample into the stream's ring (the same checks as the direct writer)."""
        try:
            ring = self._rings[name]
        except KeyError:
            self._check_open()
            raise InputError(
                f"unknown stream {name!r}; declare it with add_stream(StreamSpec(...)) first "
                f"(declared: {sorted(self._rings)})"
            ) from None
        if not ring.last_t_s <= t_s < _INF:
            raise InputError(
                f"stream {name!r}: time {t_s} s is before the previous sample "
                f"({ring.last_t_s} s) or not a number; samples must come in time order"
            )
        n = ring.n
        if n - ring.head[1] >= ring.capacity:  # the child is that far behind: keep its rows
            ring.dropped += 1
            return
        row = ring.rows[n % ring.capacity]
        try:
            if ring.k > 1 and isinstance(values, float | int):
                raise ValueError("one number for several fields")
            row[1:] = values
        except (ValueError, TypeError):
            raise InputError(
                f"stream {name!r}: expected {ring.k} value(s) {ring.spec.fields}, got {values!r}"
            ) from None
        row[0] = t_s
        ring.last_t_s = t_s
        ring.n = n + 1
        ring.head[0] = n + 1  # publish after the row is complete

    def write_block(self, name: str, t_s: ArrayLike, values: ArrayLike) -> None:
        """Several samples of one stream (the direct writer's block write), row by row."""
        times = np.asarray(t_s, dtype=float).reshape(-1)
        rows = np.asarray(values, dtype=float).reshape(len(times), -1)
        for t, row in zip(times, rows, strict=True):
            self.write(name, float(t), row)

    def flush(self) -> None:
        """Have the child drain every ring and flush the file, so a reader sees it all."""
        self._send(("flush",))
        self._expect_ack()

    def event(self, t_s: float, kind: str, data: Mapping[str, object] | None = None) -> None:
        try:
            payload = json.dumps([float(t_s), str(kind), data or {}], allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise InputError(f"event {kind!r}: data must be JSON-serialisable ({exc})") from None
        self._send(("event", payload))

    def event_deferred(self, t_s: float, kind: str, data: Mapping[str, object]) -> None:
        """:meth:`event` with the encoding done by the sender thread: for events a caller
        hands over from its tick (the console's answers) and no longer changes. Data that
        cannot be encoded is logged as an ``event_unencodable`` event in its place."""
        self._send(("event_data", float(t_s), str(kind), data))

    def update_metadata(self, metadata: Mapping[str, object]) -> None:
        """Add or replace session metadata (later records win when read back)."""
        reserved = set(metadata) & _RESERVED_METADATA
        if reserved:
            raise InputError(f"session metadata keys {sorted(reserved)} are set by the writer")
        self._send(("metadata", _json_safe(metadata)))

    def attach_view(self, spec: ViewSpec, live: tuple[str, int] | None = None) -> int | None:
        """Have the child write the Foxglove 3-D view (:mod:`teleoplab.io.foxglove_view`)
        beside the streams and, with ``live`` ``(host, port)``, serve it on a Foxglove
        WebSocket server of its own; returns the server's port. Both run in the child,
        fed from the rings every drain: never in the loop's process."""
        from teleoplab.io.foxglove_view import VIEW_METADATA

        self.update_metadata({VIEW_METADATA: spec.to_json()})
        self._send(("view", spec.to_json(), list(live) if live else None))
        port = self._expect_ack()  # the child's server's port, or None
        return port if isinstance(port, int) else None

    def flush_if_due(self) -> bool:
        """The child flushes on its own clock; the loop only checks, every tick, that the
        child is still there (~2 µs: one ``poll(2)`` of the pipe, on which the child
        says nothing unasked unless it failed or died). Raises :class:`LogLostError` once it is
        not: a disk that filled, a killed process."""
        if self.lost is None and self._watch.poll(0):
            self.lost = self._loss()
        if self.lost is not None:
            raise LogLostError(self.lost)
        return False

    def _loss(self) -> str:
        """Why the child is gone (it has written on the pipe unasked, or closed it)."""
        try:
            status, detail = self._conn.recv()
        except (EOFError, OSError):
            status, detail = "died", None
        code = self._proc.poll()
        if status == "failed":
            return f"the session-log process failed ({detail}); the log {self.path} ends there"
        return (
            f"the session-log process for {self.path} died (exit code {code}); "
            "the log ends at its last flush"
        )

    def close(self) -> None:
        """Let the child drain every ring and close the log; safe to call twice. A log already
        lost (:meth:`flush_if_due` raised) is cleaned up without raising again."""
        if self._conn.closed:
            return
        if self.lost is not None:
            self._stop_sender()
            self._conn.close()
            _wait(self._proc, 10.0)
            for ring in self._rings.values():
                ring.release()
            return
        dropped: dict[str, object] = {n: r.dropped for n, r in self._rings.items() if r.dropped}
        if self.events_dropped:
            dropped["events"] = self.events_dropped

        if dropped:
            last_s = max((r.last_t_s for r in self._rings.values()), default=0.0)
            self.event(max(last_s, 0.0), "log_overrun", dropped)
        error = None
        try:
            self._send(("close",))
            self._expect_ack(timeout_s=60.0)
        except DeviceError as exc:
            error = str(exc)
        finally:
            self._stop_sender()
            self._conn.close()
            _wait(self._proc, 10.0)
            for ring in self._rings.values():
                ring.release()
        if error:
            raise DeviceError(f"session log {self.path}: {error}")

    @property
    def closed(self) -> bool:
        return self._conn.closed

    def __enter__(self) -> ProcessLog:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is None:
            self.close()
            return
        with contextlib.suppress(DeviceError):  # the error under way says more than this one
            self.close()

    # -- internals -------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._conn.closed:
            raise InputError(f"session log {self.path} is closed")

    def _send(self, message: tuple[object, ...]) -> None:
        """Queue ``message`` for the sender thread (a put: the caller never waits on the
        pipe, however slow the child). Past :data:`MAX_QUEUED` waiting messages (the child
        stalled for seconds) events are dropped and counted, never the requests."""
        self._check_open()
        if self.lost is not None:
            raise LogLostError(self.lost)
        if message[0] in ("event", "event_data") and self._outbox.qsize() >= MAX_QUEUED:
            self.events_dropped += 1
            return
        self._outbox.put(message)

    def _send_loop(self) -> None:
        """The sender thread: the queued messages, in order, onto the pipe."""
        while (message := self._outbox.get()) is not None:
            if self.lost is not None:
                continue  # the child is gone: drop what is left
            if message[0] == "event_data":  # encoded here, off the loop's thread
                try:
                    message = ("event", json.dumps(list(message[1:]), allow_nan=False))
                except (TypeError, ValueError) as exc:  # logged in its place
                    note = {"kind": str(message[2]), "error": str(exc)}
                    message = ("event", json.dumps([message[1], "event_unencodable", note]))
            try:
                self._conn.send(message)
            except (OSError, ValueError):  # the child died (or the pipe was closed)
                self.lost = (
                    f"the session-log process for {self.path} died (exit code "
                    f"{self._proc.poll()}); the log ends at its last flush"
                )

    def _stop_sender(self) -> None:
        self._outbox.put(None)
        self._sender.join(5.0)  # a child stopped for good: the daemon thread is left behind

    def _expect_ack(self, timeout_s: float = 30.0) -> object:
        """Wait for the child's reply to the last request; raise on its errors."""
        if not self._conn.poll(timeout_s):
            raise DeviceError(f"the session-log process for {self.path} does not answer")
        try:
            status, detail = self._conn.recv()
        except EOFError:
            raise DeviceError(
                f"the session-log process for {self.path} has died (exit code {self._proc.poll()})"
            ) from None
        if status == "error":
            raise InputError(detail)
        if status == "failed":
            raise DeviceError(f"the session-log process failed: {detail}")
        return detail


def _package_root(pythonpath: str | None) -> str:
    """The child imports the same teleoplab as the loop (a worktree's ``src`` first)."""
    root = str(Path(__file__).resolve().parents[2])
    return os.pathsep.join([root, *([pythonpath] if pythonpath else [])])


def _wait(proc: subprocess.Popen[bytes], timeout_s: float) -> None:
    try:
        proc.wait(timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _json_safe(metadata: Mapping[str, object]) -> Mapping[str, object]:
    """Refuse non-JSON metadata here, where the caller can see it, not in the child."""
    try:
        json.dumps(metadata, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InputError(f"session metadata must be JSON-serialisable: {exc}") from None
    return metadata


# -- the child process ----------------------------------------------------------------------
class _Drain:
    """The child's view of one ring."""

    def __init__(self, spec: StreamSpec, file: str, capacity: int) -> None:
        self.spec, self.name, self.file, self.capacity = spec, spec.name, file, capacity
        self.view: FoxgloveView | None = None
        self.head, self.rows = _map_ring(file, capacity, len(spec.fields), "r+")
        self.done = int(self.head[1])

    def drain(self, log: SessionLogWriter) -> None:
        written = int(self.head[0])
        if written == self.done:
            return
        block = self.rows[np.arange(self.done, written) % self.capacity]  # a copy, in order
        log.write_block(self.name, block[:, 0], block[:, 1:])
        if self.view is not None:  # every drain, so a live viewer sees 50 updates a second
            self.view.block(self.spec, block[:, 0], block[:, 1:])
        self.done = written
        self.head[1] = written

    def release(self, *, remove: bool) -> None:
        del self.head, self.rows
        if remove:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.file)


def serve_log(
    conn: Connection, path: str, flush_interval_s: float, drain_interval_s: float
) -> None:
    """The child's side (started by :mod:`.log_child`): write the log at ``path`` from the
    messages on ``conn`` and the rings they name, until told to close or the loop is gone."""
    from teleoplab.io.sessionlog import SessionLogWriter

    log: SessionLogWriter | None = None
    drains: list[_Drain] = []
    views: list[FoxgloveView] = []
    try:
        _, metadata = conn.recv()  # ("open", metadata)
        log = SessionLogWriter(path, metadata, flush_interval_s=flush_interval_s)
        conn.send(("ok", None))
        while _serve(conn, log, drains, drain_interval_s, views):
            pass
        log.close()
        conn.send(("ok", None))
    except EOFError:  # the loop's process has gone: keep what it wrote
        pass
    except Exception as exc:  # reported to the loop's process, which raises it
        with contextlib.suppress(OSError):
            conn.send(("failed", f"{type(exc).__name__}: {exc}"))
    finally:
        orphaned = log is not None and not log.closed  # the loop's process died
        if log is not None and orphaned:
            for d in drains:
                d.drain(log)
            log.close()
        for d in drains:
            d.release(remove=orphaned)
        for view in views:
            view.close()


def _serve(
    conn: Connection,
    log: SessionLogWriter,
    drains: list[_Drain],
    interval_s: float,
    views: list[FoxgloveView],
) -> bool:
    """Answer the loop's messages for up to ``interval_s``, then drain; False on close."""
    from teleoplab.io.sessionlog import StreamSpec

    deadline = time.monotonic() + interval_s
    while conn.poll(max(0.0, deadline - time.monotonic())):
        message = conn.recv()
        kind = message[0]
        if kind == "close":
            for d in drains:
                d.drain(log)
            return False
        for d in drains:  # keep samples ahead of the events that follow them
            d.drain(log)
        if kind == "event":
            t_s, name, data = json.loads(message[1])
            log.event(t_s, name, data)
        elif kind == "metadata":
            log.update_metadata(message[1])  # checked by the loop's process already
        elif kind == "flush":  # the rings were drained just above
            log.flush()
            conn.send(("ok", None))
        elif kind == "stream":
            spec = StreamSpec.from_json(message[1])
            _reply(conn, log.add_stream, spec)
            drains.append(_Drain(spec, message[2], message[3]))
            if views:
                drains[-1].view = views[0]
        elif kind == "view":
            _start_view(conn, log, drains, views, message[1], message[2])
    for d in drains:
        d.drain(log)
    return True


def _start_view(
    conn: Connection,
    log: SessionLogWriter,
    drains: list[_Drain],
    views: list[FoxgloveView],
    spec_doc: dict[str, object],
    live: list[object] | None,
) -> None:
    """The 3-D view in the child: fed by the drains (not the writer's blocks), so a live
    viewer sees each drain's samples at once."""
    from teleoplab.io.foxglove_sink import Fanout, LiveSink, McapSink, Sink
    from teleoplab.io.foxglove_view import FoxgloveView, ViewSpec

    try:
        sinks: list[Sink] = [McapSink(log)]
        server = LiveSink(str(live[0]), int(live[1])) if live else None  # type: ignore[call-overload]
        if server is not None:
            sinks.append(server)
        view = FoxgloveView(ViewSpec.from_json(spec_doc), Fanout(sinks))
        view.live = server
    except TeleoplabError as exc:
        conn.send(("error", str(exc)))
        return
    view.start()
    views.append(view)
    for d in drains:
        d.view = view
    conn.send(("ok", view.port))


def _reply(conn: Connection, call: Callable[[StreamSpec], None], arg: StreamSpec) -> None:
    try:
        call(arg)
    except InputError as exc:
        conn.send(("error", str(exc)))
        return
    conn.send(("ok", None))


__all__ = ["LogLostError", "ProcessLog", "SessionLog", "serve_log"]
