"""Message validation: every malformed frame gets its protocol error code; the rate limit."""

from __future__ import annotations

import json

import pytest

from teleoplab.console.messages import (
    MAX_MESSAGE_BYTES,
    MessageError,
    RateLimiter,
    parse_message,
)

GOOD = [
    {"type": "hello", "role": "driver"},
    {"type": "hello", "role": "viewer"},
    {"type": "pointer", "seq": 3, "canvas_px": [800, 600], "samples": [[1.7e12, 10.5, 20, 1]]},
    {"type": "pointer", "seq": 4, "canvas_px": [8, 6], "samples": [[1, 1, 2, 0]], "yaw_rad": -0.5},
    {"type": "aperture", "seq": 0, "value": 0.25},
    {"type": "start", "activity": "free", "options": {"mapping": "population"}},
    {"type": "stop"},
    {"type": "clutch", "engaged": True},
    {"type": "estop"},
    {"type": "answer", "screen": "tlx-1", "data": {"ratings": {}}},
    {"type": "ping", "t_ms": 1.7e12},
]


@pytest.mark.parametrize("msg", GOOD, ids=lambda m: m["type"])
def test_valid_messages_pass_unchanged(msg):
    assert json.loads(json.dumps(parse_message(json.dumps(msg)))) == msg


def _sample(**change):
    msg = {"type": "pointer", "seq": 1, "canvas_px": [800, 600], "samples": [[1.0, 1, 2, 0]]}
    msg.update(change)
    return msg


BAD = [
    ("not json", "bad_message"),
    ("[1, 2]", "bad_message"),
    ('{"role": "driver"}', "bad_message"),
    ('{"type": "teleport"}', "bad_message"),
    ('{"type": "hello", "role": "admin"}', "bad_message"),
    (json.dumps(_sample(seq=-1)), "bad_message"),
    (json.dumps(_sample(seq=True)), "bad_message"),
    (json.dumps(_sample(seq=1.5)), "bad_message"),
    (json.dumps(_sample(canvas_px=[0, 600])), "bad_message"),
    (json.dumps(_sample(canvas_px=[800])), "bad_message"),
    (json.dumps(_sample(samples=[])), "bad_message"),
    (json.dumps(_sample(samples=[[1.0, 1, 2, 0]] * 257)), "bad_message"),
    (json.dumps(_sample(samples=[[1.0, 1, 2]])), "bad_message"),
    (json.dumps(_sample(samples=[[1.0, 5000, 2, 0]])), "bad_message"),  # beyond 2 canvases
    # issue 15: within two canvases used to pass, and drove the arm 1.6 m to the workspace edge
    (json.dumps(_sample(samples=[[1.0, 1590, 2, 0]])), "bad_message"),
    (json.dumps(_sample(samples=[[1.0, 10, -500, 0]])), "bad_message"),
    (json.dumps(_sample(samples=[[1.0, 10, 2, 0], [2.0, -20, 2, 0]])), "bad_message"),
    # issue 15: free-form JSON that killed the tick, or was answered internal_error
    ('{"type": "answer", "screen": "s", "data": {"x": NaN}}', "bad_message"),
    ('{"type": "answer", "screen": "s", "data": {"x": [Infinity]}}', "bad_message"),
    ('{"type": "answer", "screen": "s", "data": {"x": 1e400}}', "bad_message"),
    ('{"type": "answer", "screen": "s", "data": {"x": -1e400}}', "bad_message"),
    ('{"type": "answer", "screen": "s", "data": {"x": ' + "9" * 5000 + "}}", "bad_message"),
    ('{"type": "answer", "screen": "s", "data": {"x": 9007199254740993}}', "bad_message"),
    ('{"type": "answer", "screen": "s", "data": ' + '{"a": ' * 12 + "1" + "}" * 13, "bad_message"),
    (
        '{"type": "answer", "screen": "s", "data": {"a": ' + "[" * 5000 + "]" * 5000 + "}}",
        "bad_message",
    ),
    ('{"type": "start", "activity": "free", "options": {"n": NaN}}', "bad_message"),
    (
        '{"type": "start", "activity": "free", "options": {"n": ' + "[" * 50 + "]" * 50 + "}}",
        "bad_message",
    ),
    (json.dumps({"type": "answer", "screen": "s", "data": {"t": "x" * 5000}}), "too_large"),
    (json.dumps(_sample(samples=[[1.0, "1", 2, 0]])), "bad_message"),
    (
        '{"type": "pointer", "seq": 1, "canvas_px": [8, 6], "samples": [[NaN, 1, 2, 0]]}',
        "bad_message",
    ),
    (json.dumps(_sample(yaw_rad=4.0)), "bad_message"),  # beyond pi: not a yaw
    (json.dumps(_sample(yaw_rad="0")), "bad_message"),
    (
        '{"type": "pointer", "seq": 1, "canvas_px": [8, 6], "samples": [[1, 1, 2, 0]], '
        '"yaw_rad": NaN}',
        "bad_message",
    ),
    ('{"type": "aperture", "seq": 1, "value": 1.5}', "bad_message"),
    ('{"type": "start", "activity": "dance"}', "bad_message"),
    ('{"type": "start", "activity": "free", "options": []}', "bad_message"),
    ('{"type": "clutch", "engaged": 1}', "bad_message"),
    ('{"type": "answer", "screen": "", "data": {}}', "bad_message"),
    ('{"type": "ping", "t_ms": Infinity}', "bad_message"),
    (" " * (MAX_MESSAGE_BYTES + 1), "too_large"),
]


@pytest.mark.parametrize(("text", "code"), BAD)
def test_malformed_messages_get_their_error_code(text, code):
    with pytest.raises(MessageError) as caught:
        parse_message(text)
    assert caught.value.code == code
    reply = caught.value.reply()
    assert reply["type"] == "error" and reply["code"] == code and reply["message"]


def test_size_is_counted_in_utf8_bytes():
    text = json.dumps(
        {"type": "answer", "screen": "s", "data": {"t": "é" * 40000}}, ensure_ascii=False
    )
    assert len(text) < MAX_MESSAGE_BYTES < len(text.encode())
    with pytest.raises(MessageError, match="bytes"):
        parse_message(text)


def test_start_without_options_gets_an_empty_object():
    assert parse_message('{"type": "start", "activity": "free"}')["options"] == {}


def test_rate_limiter_answers_once_drops_then_reports_a_flood():
    limiter = RateLimiter(limit=500)
    verdicts = [limiter.admit(10.0 + i * 1e-4) for i in range(1001)]
    assert verdicts[:500] == ["ok"] * 500
    assert verdicts[500] == "limited"
    assert set(verdicts[501:1000]) == {"dropped"}
    assert verdicts[1000] == "flood"
    assert limiter.admit(11.01) == "ok"  # a new window starts afresh
