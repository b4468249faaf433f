"""The WebSocket protocol on a real server: hello/welcome, ping/pong, the single driver, errors."""

from __future__ import annotations

import asyncio
import json
import math
from pathlib import Path

import aiohttp
import pytest
from wsclient import connect, pointer, running_console

from teleoplab.console.messages import MAX_MESSAGE_BYTES


def run(coro):
    return asyncio.run(coro)


def test_welcome_describes_the_scene_and_pong_echoes(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            welcome = await client.hello("driver")
            assert welcome["role"] == "driver" and "free" in welcome["activities"]
            assert welcome["mappings"] == ["population"] and welcome["running"] is None
            scene = welcome["scene"]
            assert scene["frame"] == "shoulder" and scene["arm_links_m"] == [0.5, 0.501]
            assert len(scene["view_m"]) == 4 and scene["pad"]["region_m"]
            assert len(scene["workspace_m"]) > 10
            idle = await client.wait_for(lambda m: m["type"] == "state")
            assert idle["activity"] is None and idle["safety"]["state"] == "IDLE"
            shoulder, elbow, hand = idle["robot"]["joints_m"]
            assert math.dist(shoulder, elbow) == pytest.approx(0.5)
            assert math.dist(elbow, hand) == pytest.approx(0.501)
            await client.send({"type": "ping", "t_ms": 1234.5})
            pong = await client.wait_for(lambda m: m["type"] == "pong")
            assert pong["t_ms"] == 1234.5 and pong["server_s"] > 1.6e9

    run(scenario())


def test_a_second_driver_is_busy_and_views(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as first:
            await first.hello("driver")
            async with connect(con) as second:
                welcome = await second.hello("driver")
                assert welcome["role"] == "viewer"
                assert second.of_type("error")[0]["code"] == "busy"
                for msg in (
                    pointer(1, 10, 10),
                    {"type": "start", "activity": "free"},
                    {"type": "estop"},
                    {"type": "clutch", "engaged": True},
                ):
                    await second.send(msg)
                errors = await _errors(second, 5)
                assert [e["code"] for e in errors[1:]] == ["not_driver"] * 4
            await first.close()
            async with connect(con) as third:  # the driver left: the next one drives
                assert (await third.hello("driver"))["role"] == "driver"

    run(scenario())


async def _errors(client, n):
    await client.wait_for(lambda m: len(client.of_type("error")) >= n, timeout_s=3)
    return client.of_type("error")


def test_bad_frames_get_error_codes_and_the_socket_stays_open(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.send(pointer(1, 10, 10))  # before hello
            await client.hello("driver")
            await client.send({"type": "hello", "role": "driver"})  # twice
            await client.ws.send_str("{not json")
            await client.ws.send_str(json.dumps({"type": "aperture", "seq": 1, "value": 3}))
            await client.ws.send_str(" " * (MAX_MESSAGE_BYTES + 10))
            await client.ws.send_bytes(b"\x00\x01")
            await client.send({"type": "stop"})  # nothing runs
            await client.send({"type": "start", "activity": "free", "options": {"speed": 2}})
            codes = [e["code"] for e in await _errors(client, 8)]
            assert codes == [
                "bad_state",
                "bad_state",
                "bad_message",
                "bad_message",
                "too_large",
                "bad_message",
                "bad_state",
                "bad_message",
            ]
            assert "speed" in client.of_type("error")[-1]["message"]
            await client.send({"type": "ping", "t_ms": 1.0})
            await client.wait_for(lambda m: m["type"] == "pong")

    run(scenario())


def test_a_flooding_client_is_told_then_disconnected(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("viewer")
            text = json.dumps({"type": "ping", "t_ms": 1.0})
            for _ in range(1100):
                await client.ws.send_str(text)
            await asyncio.wait_for(client.closed.wait(), 5)
            assert client.ws.close_code == 1008
            assert [e["code"] for e in client.of_type("error")] == ["rate_limited"]
            assert len(client.of_type("pong")) <= 500

    run(scenario())


def test_a_huge_frame_closes_the_socket(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("viewer")
            await client.ws.send_str("x" * (1024 * 1024))
            await asyncio.wait_for(client.closed.wait(), 5)
            assert client.ws.close_code == aiohttp.WSCloseCode.MESSAGE_TOO_BIG

    run(scenario())


def test_states_coalesce_but_never_overtake_other_messages():
    from teleoplab.console.hub import Client

    client = Client(ws=None, client_id=1)  # type: ignore[arg-type]
    client.set_state("state 1")
    client.set_state("state 2")  # a slow reader only gets the newest state...
    client.queue("activity_ended")  # ...but it comes before what was produced after it
    client.set_state("state 3")
    assert list(client.outbox) == ["state 2", "activity_ended"] and client.state == "state 3"


def test_more_than_max_clients_are_refused_before_the_upgrade(tmp_path: Path):
    from contextlib import AsyncExitStack

    from teleoplab.console.hub import MAX_CLIENTS

    async def scenario():
        async with running_console(tmp_path) as con, AsyncExitStack() as stack:
            for _ in range(MAX_CLIENTS):
                await stack.enter_async_context(connect(con))
            with pytest.raises(aiohttp.WSServerHandshakeError) as caught:
                async with connect(con):
                    pass
            assert caught.value.status == 503

    run(scenario())


def test_a_bug_in_a_handler_is_an_error_reply_not_a_lost_driver(tmp_path: Path, monkeypatch):
    from teleoplab.console.hub import ConsoleHub

    def broken(self, client, msg):
        raise KeyError("bug")

    monkeypatch.setattr(ConsoleHub, "_on_clutch", broken)

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            await client.send({"type": "clutch", "engaged": True})
            error = await client.wait_for(lambda m: m["type"] == "error")
            await client.send({"type": "ping", "t_ms": 1.0})
            await client.wait_for(lambda m: m["type"] == "pong")
            return error, con.hub.driver is not None

    error, still_driving = run(scenario())
    assert error["code"] == "internal_error" and "bug" in error["message"]
    assert still_driving


def test_a_peer_that_stops_answering_pings_loses_the_drivers_seat(tmp_path: Path, monkeypatch):
    import teleoplab.console.server as server

    monkeypatch.setattr(server, "WS_HEARTBEAT_S", 0.2)

    async def scenario():
        async with running_console(tmp_path) as con, aiohttp.ClientSession() as session:
            url = f"http://127.0.0.1:{con.security.port}/ws"
            async with session.ws_connect(url, autoping=False) as ws:  # a frozen peer
                await ws.send_json({"type": "hello", "role": "driver"})
                t0 = asyncio.get_running_loop().time()
                async for _ in ws:
                    pass  # read until the server gives up on us
                waited = asyncio.get_running_loop().time() - t0
            await asyncio.sleep(0.05)
            return waited, con.hub.driver

    waited, driver = run(scenario())
    assert waited < 2.0 and driver is None


def test_sockets_that_never_say_hello_expire_and_free_the_drivers_seat(tmp_path, monkeypatch):
    """Issue 15: 32 silent sockets used to lock the real driver out with 503."""
    from contextlib import AsyncExitStack

    from teleoplab.console import hub
    from teleoplab.console.hub import MAX_CLIENTS

    monkeypatch.setattr(hub, "HELLO_TIMEOUT_S", 0.3)

    async def scenario():
        async with running_console(tmp_path) as con, AsyncExitStack() as stack:
            greeted = await stack.enter_async_context(connect(con))
            await greeted.hello("viewer")
            silent = [await stack.enter_async_context(connect(con)) for _ in range(MAX_CLIENTS - 1)]
            for client in silent:
                await asyncio.wait_for(client.closed.wait(), 5.0)
            assert {c.ws.close_code for c in silent} == {1008}
            async with connect(con) as driver:
                assert (await driver.hello("driver"))["role"] == "driver"
            assert not greeted.closed.is_set()  # a page that said hello stays

    run(scenario())


def test_non_finite_huge_or_deep_answers_are_refused_at_the_edge(tmp_path: Path):
    """Issue 15: NaN/Infinity/1e400 in an answer killed the activity inside the tick; huge
    integers and deep nesting were answered internal_error. All are bad_message now, refused
    before any activity sees them; a flood of answers is rate limited."""
    bad = [
        '{"type":"answer","screen":"s","data":{"x":NaN}}',
        '{"type":"answer","screen":"s","data":{"x":Infinity}}',
        '{"type":"answer","screen":"s","data":{"x":1e400}}',
        '{"type":"answer","screen":"s","data":{"x":' + "9" * 4000 + "}}",
        '{"type":"answer","screen":"s","data":' + "[" * 3000 + "]" * 3000 + "}",
    ]

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            for text in bad:
                await client.ws.send_str(text)
            errors = await _errors(client, len(bad))
            assert [e["code"] for e in errors] == ["bad_message"] * len(bad)

    run(scenario())


def test_answers_are_rate_limited_before_they_reach_the_activity(tmp_path: Path):
    from teleoplab.console.messages import ANSWER_RATE_PER_S

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            answer = {"type": "answer", "screen": "s", "data": {}}
            for _ in range(ANSWER_RATE_PER_S + 2):
                await client.send(answer)
            errors = await _errors(client, ANSWER_RATE_PER_S + 2)
            codes = [e["code"] for e in errors]
            # within the rate an answer reaches dispatch (no activity runs: bad_state)
            assert codes == ["bad_state"] * ANSWER_RATE_PER_S + ["rate_limited"] * 2

    run(scenario())
