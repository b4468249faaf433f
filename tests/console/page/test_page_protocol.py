# ruff: noqa: E501  (the JavaScript run in the page is kept on readable lines of its own)
"""The whole console page against a scripted server: what it sends and how it takes replies.

The page (static/index.html) is served as it ships; `window.WebSocket` is replaced before its
scripts run by a fake that records every frame the page sends and lets the test deliver
server messages. So the protocol duties of the page are checked one by one, without the
server's timing: hello first, pings only after welcome and often enough for the server's
75 ms held-pointer rule, one `pointer` message per frame with a rising `seq`, start options
that carry only what the person chose, the stale-state guard after `activity_ended`, Escape as
e-stop, and touch lift-to-clutch released only once the runtime consumed the new position.
"""

from __future__ import annotations

from typing import Any

import pytest

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

FAKE_WS_JS = """(() => {
  window.__sent = [];
  window.__sockets = [];
  class FakeSocket {
    static CONNECTING = 0; static OPEN = 1; static CLOSING = 2; static CLOSED = 3;
    constructor(url) {
      this.url = url; this.readyState = 0;
      window.__sockets.push(this);
      setTimeout(() => { this.readyState = 1; this.onopen && this.onopen(); }, 0);
    }
    send(text) { window.__sent.push({ t: performance.now(), msg: JSON.parse(text) }); }
    close() { this.readyState = 3; this.onclose && this.onclose({}); }
  }
  window.WebSocket = FakeSocket;
  // the period of the timer that sends pings, as the page asked for it (a timer's real gaps
  // depend on how busy the machine is: the test checks what the page schedules)
  const setIntervalOf = window.setInterval.bind(window);
  window.setInterval = (fn, ms, ...args) => setIntervalOf(() => {
    const before = window.__sent.length;
    fn(...args);
    if (window.__sent.slice(before).some((s) => s.msg.type === 'ping')) window.__pingEveryMs = ms;
  }, ms);
  window.__serve = (msg) => { const ws = window.__sockets[window.__sockets.length - 1]; ws.onmessage({ data: JSON.stringify(msg) }); };
})()"""

SCENE = {
    "frame": "shoulder",
    "arm_links_m": [0.4, 0.321],
    "view_m": [-0.65, 0.75, -0.1, 1.05],
    "target_radius_m": 0.02,
    "pad": {"region_m": [-0.3, 0.4, 0.1, 0.7], "fit": "contain", "y_up": True},
}
WELCOME = {
    "type": "welcome",
    "role": "driver",
    "scene": SCENE,
    "activities": ["free", "calibration", "targeting", "gripper"],
    "mappings": ["cartesian", "population"],
    "server_version": "test",
    "running": None,
}


def state(activity: str | None, t_s: float, ack_seq: int = -1, **extra: Any) -> dict[str, Any]:
    return {
        "type": "state",
        "t_s": t_s,
        "ack_seq": ack_seq,
        "hand_m": [0.1, 0.4],
        "robot": {"joints_m": [[0, 0], [0.3, 0.25], [0.2, 0.6]], "command_m": [0.2, 0.6]},
        "safety": {"state": "RUNNING", "estop": False, "clutch": False, "dropout": False},
        "activity": activity,
        **extra,
    }


@pytest.fixture
def page(browser: Any, static_url: str) -> Any:
    context = browser.new_context(viewport={"width": 1280, "height": 800}, has_touch=True)
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.add_init_script(FAKE_WS_JS)
    yield pg
    context.close()
    assert not errors, f"uncaught errors in the page: {errors}"


def open_console(page: Any, static_url: str, query: str = "", welcome: bool = True) -> None:
    page.goto(f"{static_url}/index.html{query}")
    page.wait_for_function("() => window.__sockets.length === 1 && window.__sent.length >= 1")
    if welcome:
        page.evaluate("w => window.__serve(w)", WELCOME)
        page.wait_for_function("() => window.teleoplab.connected")


def sent(page: Any, kind: str | None = None) -> list[dict[str, Any]]:
    msgs = page.evaluate("() => window.__sent.map((s) => s.msg)")
    return [m for m in msgs if kind is None or m["type"] == kind]


def serve(page: Any, msg: dict[str, Any]) -> None:
    page.evaluate("m => window.__serve(m)", msg)


def test_hello_first_then_pings_only_after_welcome(page: Any, static_url: str) -> None:
    open_console(page, static_url, "?token=abc", welcome=False)
    page.wait_for_timeout(200)
    assert sent(page) == [{"type": "hello", "role": "driver"}]  # nothing else before welcome
    assert page.evaluate("() => window.__sockets[0].url").endswith("/ws?token=abc")
    serve(page, WELCOME)
    page.wait_for_function("() => window.__sent.filter((s) => s.msg.type === 'ping').length > 2")
    # every 25 ms or more often: three pings inside the server's 75 ms held-pointer rule, well
    # inside the contract's 50 ms (what the page schedules: a busy machine delays the timer)
    assert page.evaluate("() => window.__pingEveryMs") <= 25
    assert page.get_by_test_id("conn-status").get_attribute("data-state") == "open"


def test_a_viewer_says_so_and_sends_no_pointer(page: Any, static_url: str) -> None:
    page.goto(f"{static_url}/index.html?role=viewer")
    page.wait_for_function("() => window.__sent.length >= 1")
    assert sent(page)[0] == {"type": "hello", "role": "viewer"}
    serve(page, {**WELCOME, "role": "viewer"})
    page.wait_for_function("() => window.teleoplab.connected")
    box = page.get_by_test_id("view-canvas").bounding_box()
    page.mouse.move(box["x"] + 100, box["y"] + 100)
    page.mouse.move(box["x"] + 300, box["y"] + 200, steps=10)
    page.wait_for_timeout(200)
    assert sent(page, "pointer") == []
    assert page.get_by_test_id("start-free").is_disabled()
    assert page.get_by_test_id(
        "estop"
    ).is_disabled()  # the server takes e-stop from the driver only


def test_pointer_messages_have_rising_seq_and_acks_give_round_trips(
    page: Any, static_url: str
) -> None:
    open_console(page, static_url)
    box = page.get_by_test_id("view-canvas").bounding_box()
    page.mouse.move(box["x"] + 50, box["y"] + 50)
    page.mouse.move(box["x"] + 400, box["y"] + 300, steps=30)
    page.wait_for_timeout(100)
    msgs = sent(page, "pointer")
    assert len(msgs) >= 2
    seqs = [m["seq"] for m in msgs]
    assert seqs == sorted(set(seqs)) and seqs[0] >= 1
    size = [box["width"], box["height"]]
    assert all(m["canvas_px"] == pytest.approx(size, abs=0.01) for m in msgs), (msgs[0], size)
    samples = [s for m in msgs for s in m["samples"]]
    assert len(samples) >= 31 and all(1 <= len(m["samples"]) <= 256 for m in msgs)
    assert samples[-1][1:3] == [400, 300]
    serve(page, state("free", 1.0, ack_seq=seqs[-1]))
    rtts = page.evaluate("() => window.teleoplab.pointer_rtt_ms")
    assert len(rtts) == len(seqs) and all(r >= 0 for r in rtts)


def test_start_options_carry_only_what_the_person_chose(page: Any, static_url: str) -> None:
    """Case 6 of issue 23 too: what is wrong is said in the page, in plain words, and not sent
    (no participant ID for the study, a bad ID, an arm length out of range)."""
    open_console(page, static_url)
    error = page.get_by_test_id("form-error")
    page.get_by_test_id("mapping-select").select_option("cartesian")
    page.get_by_test_id("start-free").focus()
    page.keyboard.press("Enter")  # by keyboard: focus goes on to Stop, not lost (case 8)
    assert page.evaluate("() => document.activeElement.dataset.testid") == "stop"
    page.get_by_test_id("start-targeting").click()  # no participant ID yet: refused here
    assert error.is_visible() and "participant ID first" in error.inner_text()
    assert page.evaluate("() => document.activeElement.dataset.testid") == "participant-id"
    page.get_by_test_id("participant-id").fill("P 07")
    page.get_by_test_id("start-targeting").click()
    assert "only letters, digits" in error.inner_text()
    page.get_by_test_id("participant-id").fill("P07")
    page.get_by_test_id("start-targeting").click()
    assert error.is_hidden()
    page.get_by_test_id("arm-length").fill("2")
    page.get_by_test_id("start-calibration").click()
    assert "between 0.3 and 1.2 m" in error.inner_text()
    assert page.get_by_test_id("arm-length").get_attribute("aria-invalid") == "true"
    page.get_by_test_id("arm-length").fill("0.63")
    page.get_by_test_id("start-calibration").click()
    page.get_by_test_id("tracker-select").select_option("lsl")
    page.get_by_test_id("lsl-stream").fill("mocap_hand")
    page.get_by_test_id("start-gripper").click()
    assert [(m["activity"], m["options"]) for m in sent(page, "start")] == [
        ("free", {"mapping": "cartesian"}),
        ("targeting", {"participant": "P07"}),
        ("calibration", {"participant": "P07", "arm_length_m": 0.63}),
        ("gripper", {"participant": "P07", "tracker": "lsl", "lsl_stream": "mocap_hand"}),
    ]
    placeholder = page.get_by_test_id("lsl-stream").get_attribute("placeholder")
    assert placeholder == "teleoplab_hand"  # the server's default stream name


def test_after_activity_ended_a_late_state_of_that_run_is_ignored(
    page: Any, static_url: str
) -> None:
    open_console(page, static_url)
    serve(page, state("targeting", 5.0, target_m=[0.1, 0.5], phase="targeting"))
    assert page.get_by_test_id("activity").inner_text() == "targeting"
    serve(
        page,
        {
            "type": "activity_ended",
            "activity": "targeting",
            "reason": "operator",
            "ticks": 5000,
            "log_url": "/files/s/targeting-1.mcap",
        },
    )
    serve(page, state("targeting", 5.01, target_m=[0.1, 0.5]))  # queued before the end, sent after
    st = page.evaluate("() => window.teleoplab.state")
    assert st["activity"] is None and "target_m" not in st and "phase" not in st
    assert page.get_by_test_id("activity").inner_text() == "none"
    ended = page.get_by_test_id("activity-ended").inner_text()
    assert "targeting: stopped with the Stop button" in ended and "all sessions" in ended
    idle = state(None, 5.1)
    idle["safety"] = {"state": "ESTOP", "estop": True, "clutch": False, "dropout": True}
    serve(page, idle)  # the robot as the run left it: e-stopped, but nothing runs
    flags = ("safety-estop", "safety-dropout")
    assert [page.get_by_test_id(f).get_attribute("data-active") for f in flags] == ["false"] * 2
    serve(page, state("targeting", 0.02))  # a new run: its clock starts again
    assert page.evaluate("() => window.teleoplab.state.activity") == "targeting"


def test_escape_stops_and_the_c_key_clutches_only_during_a_run(page: Any, static_url: str) -> None:
    open_console(page, static_url)
    page.keyboard.down("c")
    page.keyboard.up("c")
    assert sent(page, "clutch") == []  # no run: the runtime has no clutch
    serve(page, state("free", 1.0))
    page.keyboard.down("c")
    page.keyboard.up("c")
    page.keyboard.press("Escape")
    assert sent(page, "clutch") == [
        {"type": "clutch", "engaged": True},
        {"type": "clutch", "engaged": False},
    ]
    assert sent(page, "estop") == [{"type": "estop"}]


TOUCH_JS = """([type, x, y, id]) => {
  const c = document.querySelector('[data-testid=view-canvas]');
  const r = c.getBoundingClientRect();
  c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', isPrimary: true, bubbles: true,
    clientX: r.left + x, clientY: r.top + y, buttons: type === 'pointerup' ? 0 : 1 }));
}"""


def test_lifting_a_finger_clutches_until_the_new_place_is_consumed(
    page: Any, static_url: str
) -> None:
    open_console(page, static_url)
    serve(page, state("free", 1.0))
    page.evaluate(TOUCH_JS, ["pointerdown", 100, 100, 7])
    page.evaluate(TOUCH_JS, ["pointermove", 120, 110, 7])
    page.evaluate(TOUCH_JS, ["pointerup", 120, 110, 7])
    assert sent(page, "clutch") == [{"type": "clutch", "engaged": True}]
    page.evaluate(TOUCH_JS, ["pointerdown", 400, 300, 8])  # the finger lands elsewhere
    page.wait_for_function(
        "() => window.__sent.some((s) => s.msg.type === 'pointer' && s.msg.samples.some((p) => p[1] === 400))"
    )
    seq = max(m["seq"] for m in sent(page, "pointer") if any(p[1] == 400 for p in m["samples"]))
    page.wait_for_timeout(100)
    assert len(sent(page, "clutch")) == 1  # still held: the runtime has not seen the new place
    serve(page, state("free", 1.1, ack_seq=seq - 1))
    assert len(sent(page, "clutch")) == 1
    serve(page, state("free", 1.2, ack_seq=seq))
    assert sent(page, "clutch")[-1] == {"type": "clutch", "engaged": False}


def test_a_mouse_never_clutches_by_lifting(page: Any, static_url: str) -> None:
    open_console(page, static_url)
    serve(page, state("free", 1.0))
    box = page.get_by_test_id("view-canvas").bounding_box()
    page.mouse.move(box["x"] + 100, box["y"] + 100)
    page.mouse.down()
    page.mouse.move(box["x"] + 200, box["y"] + 150, steps=3)
    page.mouse.up()
    page.wait_for_timeout(50)
    assert sent(page, "clutch") == []


def test_the_view_is_drawn_every_frame_and_shows_the_target(page: Any, static_url: str) -> None:
    open_console(page, static_url)
    frames0 = page.evaluate("() => window.teleoplab.frames")
    page.wait_for_timeout(300)
    assert page.evaluate("() => window.teleoplab.frames") - frames0 >= 10
    serve(
        page,
        state(
            "targeting",
            1.0,
            target_m=[0.3, 0.8],
            phase="targeting",
            mapping_label="mapping 1",
            mapping_position=1,
            mappings=3,
            set=1,
            trial=4,
            targets_per_set=40,
        ),
    )
    assert (
        page.get_by_test_id("activity-progress").inner_text()
        == "mapping 1 (1 of 3) · set 1 · target 4 of 40 · targeting"
    )
