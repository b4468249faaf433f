"""Test helpers: a real console server on 127.0.0.1 and a WebSocket client that records."""

from __future__ import annotations

import asyncio
import json
import os
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager, suppress
from pathlib import Path
from typing import Any

import aiohttp

from teleoplab.console.hub import ConsoleHub
from teleoplab.console.server import RunningConsole, start_console

Message = dict[str, Any]


def _may_use_fifo() -> bool:
    try:
        return os.sched_get_priority_max(os.SCHED_FIFO) > 0 and os.geteuid() == 0
    except (AttributeError, OSError):
        return False


# The machine running the tests may be shared and busy: where allowed, the 1 kHz loop thread
# runs under SCHED_FIFO as on a lab machine (`teleoplab console --rt-priority`), so that a
# busy neighbour does not stall it past the 50 ms watchdog.
LOOP_RT_PRIORITY = 20 if _may_use_fifo() else None


@asynccontextmanager
async def running_console(
    out_dir: Path, *, token: str | None = None, **hub_options: Any
) -> AsyncIterator[RunningConsole]:
    hub_options.setdefault("rt_priority", LOOP_RT_PRIORITY)
    hub = ConsoleHub(out_dir, **hub_options)
    console = await start_console(hub, host="127.0.0.1", port=0, token=token)
    try:
        yield console
    finally:
        await console.close()


def base_url(console: RunningConsole) -> str:
    return f"http://127.0.0.1:{console.security.port}"


class Client:
    """One WebSocket to the console; every received message is kept in ``messages``."""

    def __init__(self, ws: aiohttp.ClientWebSocketResponse) -> None:
        self.ws = ws
        self.messages: list[Message] = []
        self.received_at: list[float] = []
        self._new = asyncio.Event()
        self._reader = asyncio.create_task(self._read())
        self.closed = asyncio.Event()

    async def _read(self) -> None:
        async for frame in self.ws:
            if frame.type is aiohttp.WSMsgType.TEXT:
                self.messages.append(json.loads(frame.data))
                self.received_at.append(time.perf_counter())
                self._new.set()
        self.closed.set()
        self._new.set()

    async def send(self, msg: Message) -> None:
        await self.ws.send_str(json.dumps(msg))

    async def hello(self, role: str = "driver") -> Message:
        await self.send({"type": "hello", "role": role})
        return await self.wait_for(lambda m: m["type"] == "welcome")

    async def wait_for(
        self, predicate: Callable[[Message], bool], timeout_s: float = 5.0, start: int = 0
    ) -> Message:
        """The first message (from index ``start``) that satisfies ``predicate``."""
        deadline = time.monotonic() + timeout_s
        index = start
        while True:
            while index < len(self.messages):
                if predicate(self.messages[index]):
                    return self.messages[index]
                index += 1
            if self.closed.is_set():
                raise AssertionError(f"socket closed; got {self.types()}")
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise AssertionError(f"timed out; got {self.types()[-20:]}")
            self._new.clear()
            with suppress(TimeoutError):
                await asyncio.wait_for(self._new.wait(), remaining)

    def of_type(self, kind: str) -> list[Message]:
        return [m for m in self.messages if m["type"] == kind]

    def types(self) -> list[str]:
        return [m["type"] for m in self.messages]

    async def close(self) -> None:
        await self.ws.close()
        await self._reader


@asynccontextmanager
async def connect(
    console: RunningConsole, *, query: str = "", headers: dict[str, str] | None = None
) -> AsyncIterator[Client]:
    async with (
        aiohttp.ClientSession() as session,
        session.ws_connect(f"{base_url(console)}/ws{query}", headers=headers) as ws,
    ):
        client = Client(ws)
        try:
            yield client
        finally:
            if not ws.closed:
                await client.close()


def pointer(seq: int, x_px: float, y_px: float, canvas_px: tuple[int, int] = (700, 600)) -> Message:
    return {
        "type": "pointer",
        "seq": seq,
        "canvas_px": list(canvas_px),
        "samples": [[time.time() * 1e3, x_px, y_px, 0]],
    }
