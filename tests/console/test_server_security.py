"""HTTP and handshake security on a real server (127.0.0.1): token, Host, Origin, /files."""

from __future__ import annotations

import asyncio
import os
from pathlib import Path

import aiohttp
import pytest
from wsclient import base_url, connect, running_console

from teleoplab.console.server import TOKEN_COOKIE, Security, security_for


def run(coro):
    return asyncio.run(coro)


async def _get(url: str, **kw) -> tuple[int, str, dict]:
    async with aiohttp.ClientSession() as s, s.get(url, allow_redirects=False, **kw) as r:
        return r.status, await r.text(), dict(r.headers)


def test_the_page_is_served_on_loopback_without_a_token(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con:
            status, text, headers = await _get(base_url(con) + "/")
            assert status == 200 and "<html" in text.lower()
            assert headers["X-Content-Type-Options"] == "nosniff"
            assert "script-src 'self'" in headers["Content-Security-Policy"]
            assert headers["Referrer-Policy"] == "no-referrer"
            assert (await _get(base_url(con) + "/static/no-such-file.js"))[0] == 404

    run(scenario())


def test_a_foreign_host_header_is_refused_on_loopback(tmp_path: Path):
    """A DNS-rebinding page reaches 127.0.0.1 under its own name: the Host header says so."""

    async def scenario():
        async with running_console(tmp_path) as con:
            port = con.security.port
            status, _, _ = await _get(base_url(con) + "/", headers={"Host": f"evil.example:{port}"})
            assert status == 403
            status, _, _ = await _get(base_url(con) + "/", headers={"Host": f"localhost:{port}"})
            assert status == 200

    run(scenario())


def test_files_never_leave_the_out_folder(tmp_path: Path):
    out = tmp_path / "out"
    (out / "s1").mkdir(parents=True)
    (out / "s1" / "fig.png").write_bytes(b"png")
    secret = tmp_path / "secret.txt"
    secret.write_text("secret")
    os.symlink(secret, out / "s1" / "link.txt")

    async def scenario():
        async with running_console(out) as con:
            url = base_url(con)
            status, text, _ = await _get(url + "/files/s1/fig.png")
            assert status == 200 and text == "png"
            for path in (
                "/files/../secret.txt",
                "/files/%2e%2e/secret.txt",
                "/files/s1/%2e%2e/%2e%2e/secret.txt",
                "/files/%2Fetc%2Fpasswd",
                "/files//etc/passwd",
                "/files/s1/link.txt",
                "/files/s1",
                "/static/../../../../etc/passwd",
                "/static/%2e%2e/server.py",
            ):
                status, text, _ = await _get(url + path)
                assert status in (403, 404), path
                assert "secret" not in text and "root:" not in text

    run(scenario())


def test_with_a_token_every_request_and_the_socket_need_it(tmp_path: Path):
    token = "s3cret-token"

    async def scenario():
        async with running_console(tmp_path, token=token) as con:
            url = base_url(con)
            assert (await _get(url + "/"))[0] == 401
            assert (await _get(url + "/?token=wrong-token"))[0] == 401
            # like a browser, keep cookies of an IP address (aiohttp's default jar refuses)
            async with aiohttp.ClientSession(cookie_jar=aiohttp.CookieJar(unsafe=True)) as s:
                async with s.get(f"{url}/?token={token}") as r:
                    assert r.status == 200
                    assert r.cookies[TOKEN_COOKIE].value == token
                    assert r.cookies[TOKEN_COOKIE]["httponly"]
                # the cookie alone now opens the page's own files
                async with s.get(f"{url}/static/missing.css") as r:
                    assert r.status == 404  # past the token check
            with pytest.raises(aiohttp.WSServerHandshakeError) as caught:
                async with connect(con):
                    pass
            assert caught.value.status == 401
            async with connect(con, query=f"?token={token}") as client:
                welcome = await client.hello()
                assert welcome["role"] == "driver"

    run(scenario())


def test_websockets_from_other_origins_are_refused_before_the_upgrade(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con:
            port = con.security.port
            for origin in (
                "http://evil.example",
                f"http://evil.example:{port}",
                "null",
                f"https://127.0.0.1:{port}",
                f"http://127.0.0.1:{port + 1}",
            ):
                with pytest.raises(aiohttp.WSServerHandshakeError) as caught:
                    async with connect(con, headers={"Origin": origin}):
                        pass
                assert caught.value.status == 403, origin
            for origin in (f"http://127.0.0.1:{port}", f"http://localhost:{port}"):
                async with connect(con, headers={"Origin": origin}) as client:
                    assert (await client.hello())["type"] == "welcome"

    run(scenario())


def test_other_hosts_get_a_random_token_and_only_their_own_origin():
    sec = security_for("192.168.1.20", None)
    assert sec.token is not None and len(sec.token) >= 16
    assert security_for("192.168.1.20", None).token != sec.token
    assert security_for("127.0.0.1", None).token is None
    sec.port = 8765
    assert sec.allowed_hosts() == {"192.168.1.20:8765"}
    lo = Security("127.0.0.1", port=8765)
    assert lo.allowed_hosts() == {"127.0.0.1:8765", "localhost:8765", "[::1]:8765"}


def test_a_client_that_trickles_its_headers_is_cut_off(tmp_path: Path, monkeypatch):
    from teleoplab.console import server

    monkeypatch.setattr(server, "HEADER_TIMEOUT_S", 0.5)

    async def scenario():
        async with running_console(tmp_path) as con:
            reader, writer = await asyncio.open_connection("127.0.0.1", con.security.port)
            writer.write(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # and never the blank line
            await writer.drain()
            assert await asyncio.wait_for(reader.read(), 5.0) == b""  # closed by the server
            writer.close()

    run(scenario())


def test_the_console_answers_on_the_loopback_address_it_is_bound_to(tmp_path: Path):
    """Issue 15: bound to 127.0.0.2, the console refused its own address with 403."""
    from teleoplab.console.hub import ConsoleHub
    from teleoplab.console.server import start_console

    async def scenario():
        con = await start_console(ConsoleHub(tmp_path), host="127.0.0.2", port=0)
        try:
            url = f"http://127.0.0.2:{con.security.port}"
            assert (await _get(url + "/"))[0] == 200
            headers = {"Host": f"evil.example:{con.security.port}"}
            assert (await _get(url + "/", headers=headers))[0] == 403
            async with (
                aiohttp.ClientSession() as s,
                s.ws_connect(url + "/ws", headers={"Origin": url}) as ws,
            ):
                await ws.send_json({"type": "hello", "role": "viewer"})
                assert (await ws.receive_json(timeout=5))["type"] == "welcome"
        finally:
            await con.close()

    run(scenario())
