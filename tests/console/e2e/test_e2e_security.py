"""Security paths through a real browser: the token, the WebSocket origin, message checks."""

from __future__ import annotations

import json

import pytest

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

# Open a WebSocket from the page's JS, send frames, and report what came back (as a person's
# browser or another site's script would). Returns once the socket closed, once `wantErrors`
# error replies or `wantMessages` messages arrived, or after `waitMs`.
PROBE_JS = """async ([url, frames, waitMs, wantErrors, wantMessages]) => {
  const got = {opened: false, messages: [], closeCode: null, error: false};
  let done;
  const finished = new Promise((r) => { done = r; });
  const ws = new WebSocket(url);
  ws.onopen = () => {
    got.opened = true;
    for (const f of frames) ws.send(f === "__BIG__" ? "x".repeat(70 * 1024) : f);
  };
  ws.onmessage = (ev) => {
    try { got.messages.push(JSON.parse(ev.data)); } catch (e) { return; }
    const errors = got.messages.filter((m) => m.type === "error").length;
    if (wantErrors > 0 && errors >= wantErrors) done();
    if (wantMessages > 0 && got.messages.length >= wantMessages) done();
  };
  ws.onerror = () => { got.error = true; };
  ws.onclose = (ev) => { got.closeCode = ev.code; done(); };
  const timer = setTimeout(done, waitMs);
  await finished;
  clearTimeout(timer);
  if (ws.readyState === WebSocket.OPEN) ws.close();
  return got;
}"""
HELLO_VIEWER = json.dumps({"type": "hello", "role": "viewer"})
HELLO_DRIVER = json.dumps({"type": "hello", "role": "driver"})
PING = json.dumps({"type": "ping", "t_ms": 1})


def probe(page, url, frames, *, wait_ms=2000, want_errors=0, want_messages=0):
    return page.evaluate(PROBE_JS, [url, frames, wait_ms, want_errors, want_messages])


def ws_url(server, *, with_token: bool = True) -> str:
    return server.url("/ws", with_token=with_token).replace("http://", "ws://", 1)


def error_codes(result) -> list[str]:
    return [m.get("code") for m in result["messages"] if m.get("type") == "error"]


def test_token_required_when_the_server_asks_for_one(start_console, page, browser_errors):
    server = start_console("--token", "e2e-secret-token")
    assert server.token == "e2e-secret-token", f"printed address lacks the token: {server.text()}"
    browser_errors.expect("401|HTTP Authentication failed")  # the refusals tested here
    refused = page.goto(server.url("/", with_token=False))
    assert refused is not None and refused.status == 401
    assert page.request.get(server.base + "/?token=wrong-token").status == 401
    refused_ws = probe(page, ws_url(server, with_token=False), [HELLO_VIEWER], wait_ms=3000)
    assert not refused_ws["opened"] and refused_ws["closeCode"] == 1006

    accepted = page.goto(server.url("/"))
    assert accepted is not None and accepted.status == 200
    page.wait_for_function("() => window.teleoplab && window.teleoplab.connected === true")
    assert page.evaluate("() => window.teleoplab.role") == "driver"  # the page passed it on


def test_websocket_from_another_origin_is_refused(
    console_page, console, serve_html, browser_errors
):
    # The same script, from the console's own page, connects: what is refused is the origin.
    page = console_page
    same = probe(page, ws_url(console), [HELLO_VIEWER], wait_ms=3000, want_messages=1)
    assert same["opened"] and same["messages"][0]["type"] == "welcome", same

    browser_errors.expect("WebSocket connection to .* failed")  # the refusal tested here
    page.goto(serve_html("<title>another site on this machine</title>"))
    other = probe(page, ws_url(console), [HELLO_DRIVER], wait_ms=3000)
    assert not other["opened"] and other["messages"] == []
    assert other["closeCode"] == 1006  # the handshake was refused (403): no connection


def test_invalid_messages_are_answered_with_errors(console_page, console):
    bad = [
        "not json at all",
        '["a", "list"]',
        '{"type":"teleport","x":1}',
        '{"type":"pointer","seq":-1,"canvas_px":[100,100],"samples":[[1,2,3,0]]}',
        '{"type":"pointer","seq":1,"canvas_px":[100,100],"samples":[]}',
        '{"type":"aperture","seq":1,"value":7}',
        '{"type":"clutch","engaged":"yes"}',
    ]
    not_yours = '{"type":"start","activity":"targeting","options":{}}'  # a viewer may not drive
    frames = [HELLO_VIEWER, *bad, not_yours, "__BIG__"]
    result = probe(console_page, ws_url(console), frames, want_errors=len(bad) + 2)
    codes = error_codes(result)
    assert codes.count("bad_message") == len(bad), result["messages"]
    assert "not_driver" in codes, codes
    assert "too_large" in codes or result["closeCode"] == 1009, (codes, result["closeCode"])
    # The page that drives is untouched by the other client's garbage.
    assert console_page.evaluate("() => window.teleoplab.connected") is True
    assert console_page.evaluate("() => window.teleoplab.role") == "driver"


def test_second_driver_views_and_floods_are_limited_then_cut_off(console_page, console):
    page, url = console_page, ws_url(console)
    second = probe(page, url, [HELLO_DRIVER], want_messages=2)
    welcome = next(m for m in second["messages"] if m.get("type") == "welcome")
    assert welcome["role"] == "viewer" and error_codes(second) == [], second  # no error: normal
    over = probe(page, url, [HELLO_VIEWER] + [PING] * 700, want_errors=1)
    assert "rate_limited" in error_codes(over), over["messages"][-3:]  # over 500/s: answered
    assert over["closeCode"] is None  # ... and not cut off yet
    flood = probe(page, url, [HELLO_VIEWER] + [PING] * 1500, wait_ms=3000)  # > 1000 in 1 s
    # kept flooding: disconnected by the server, with 1008 (policy) when its close frame gets
    # through, 1006 when frames still in flight turn the close into a reset
    assert flood["closeCode"] in (1008, 1006), flood["closeCode"]
    assert page.evaluate("() => window.teleoplab.connected") is True
