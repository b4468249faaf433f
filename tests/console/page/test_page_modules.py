# ruff: noqa: E501  (the JavaScript run in the page is kept on readable lines of its own)
"""The console page's own modules (src/teleoplab/console/static/*.js) in a real browser.

Each test imports one module into a blank page served from the static folder and checks a
property of it against an independent computation here: pointer samples are CSS px of the
canvas on the event clock and batched at most 256 to a message; vibration chunks play back to
back on the audio clock with no gap (rendered offline, sample-exact) and latency stays
bounded; the view draws a target where `scene.view_m` puts it; screens answer only complete
input. The end-to-end tests (tests/console/e2e) drive the whole page against the server.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest

pytestmark = pytest.mark.e2e


@pytest.fixture
def page(browser: Any, static_url: str) -> Iterator[Any]:
    pg = browser.new_page(viewport={"width": 800, "height": 600})
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(f"{static_url}/blank")
    yield pg
    pg.close()
    assert not errors, f"uncaught errors in the page: {errors}"


# -- vibration ---------------------------------------------------------------------------------
def test_upsampling_keeps_the_samples_and_interpolates_between_them(page: Any) -> None:
    out = page.evaluate(
        """async () => {
          const { toBufferRate } = await import('/vibration.js');
          const r = toBufferRate([0, 1, 0, -1], 1000);
          const same = toBufferRate([0.5, -0.5], 4000);
          return { rate: r.rateHz, data: Array.from(r.data), same: same.rateHz, n: same.data.length };
        }"""
    )
    assert out["rate"] == 3000 and len(out["data"]) == 12  # WebAudio's floor is 3 kHz
    assert out["data"][::3] == [0, 1, 0, -1]
    assert out["data"][1] == pytest.approx(1 / 3) and out["data"][2] == pytest.approx(2 / 3)
    assert out["same"] == 4000 and out["n"] == 2  # at or above 3 kHz: untouched


@pytest.mark.slow
def test_vibration_chunks_play_back_to_back_without_gaps(page: Any) -> None:
    """Rendered offline at the signal's own rate: the output is the chunks, sample for sample."""
    rate, chunk, n_chunks = 3000, 100, 5
    out = page.evaluate(
        """async ([rate, chunk, nChunks]) => {
          const { AudioVibration } = await import('/vibration.js');
          const audio = new AudioVibration();
          audio.ctx = new OfflineAudioContext(1, rate, rate);
          audio.enabled = true;
          audio.fullScaleN = 2.0;
          const signal = Array.from({ length: chunk * nChunks }, (_, i) => 1.6 * Math.sin(2 * Math.PI * 50 * i / rate));
          for (let c = 0; c < nChunks; c += 1) {
            audio.play({ type: 'vibration', t_s: c, rate_hz: rate, samples: signal.slice(c * chunk, (c + 1) * chunk) });
          }
          const rendered = await audio.ctx.startRendering();
          return { out: Array.from(rendered.getChannelData(0)), signal, buffers: audio.buffers };
        }""",
        [rate, chunk, n_chunks],
    )
    lead = round(0.06 * rate)  # the jitter buffer ahead of the audio clock
    out_samples, signal = out["out"], out["signal"]
    assert out["buffers"] == n_chunks
    assert max(abs(v) for v in out_samples[:lead]) == 0.0
    played = out_samples[lead : lead + len(signal)]
    expected = [s / 2.0 for s in signal]  # coil force / full scale
    assert max(abs(a - b) for a, b in zip(played, expected, strict=True)) < 1e-6
    assert max(abs(v) for v in out_samples[lead + len(signal) :]) == 0.0


@pytest.mark.slow
def test_vibration_latency_is_bounded_when_chunks_pile_up(page: Any) -> None:
    out = page.evaluate(
        """async () => {
          const { AudioVibration } = await import('/vibration.js');
          const audio = new AudioVibration();
          audio.ctx = new OfflineAudioContext(1, 3000, 3000);
          audio.enabled = true;
          for (let c = 0; c < 20; c += 1) audio.play({ rate_hz: 3000, samples: new Array(100).fill(0.1) });
          return audio.status();
        }"""
    )
    # chunks of 1/30 s from 0.06 s on are taken while they start within 0.4 s of now
    assert out["buffers"] == math.floor((0.4 - 0.06) * 30) + 1
    assert out["scheduled_s"] <= 0.4 + 1 / 30 + 1e-9


# -- traces ------------------------------------------------------------------------------------
@pytest.mark.slow
def test_traces_plot_each_numeric_field_with_its_unit(page: Any) -> None:
    out = page.evaluate(
        """async () => {
          const { Traces } = await import('/traces.js');
          const { fieldLabel } = await import('/units.js');
          const box = document.createElement('div');
          document.body.append(box);
          const traces = new Traces(box);
          const n = 30;
          traces.push({ type: 'haptics', t_s: 1.0, rate_hz: 1000, label: 'x',
            grip_force_n: Array.from({ length: n }, (_, i) => i / 10),
            coil_forces_n: Array.from({ length: n }, (_, i) => [i, -i]), motor_torque_nm: 0.25 });
          traces.draw();
          const ids = Array.from(box.querySelectorAll('canvas')).map((c) => c.dataset.testid);
          const caps = Array.from(box.querySelectorAll('figcaption')).map((c) => c.textContent);
          return { ids, caps, labels: [fieldLabel('grip_force_n'), fieldLabel('motor_torque_nm'), fieldLabel('rmse_m'), fieldLabel('kept')] };
        }"""
    )
    assert sorted(out["ids"]) == [
        "trace-coil_forces_n",
        "trace-grip_force_n",
        "trace-motor_torque_nm",
    ]
    assert out["labels"] == ["grip force (N)", "motor torque (N·m)", "rmse (m)", "kept"]
    assert any(c.startswith("coil forces (N)") and "29.0, -29.0" in c for c in out["caps"])


# -- pointer pad -------------------------------------------------------------------------------
SETUP_PAD = """async () => {
  const { PointerPad } = await import('/pointer.js');
  const c = document.createElement('canvas');
  c.style.cssText = 'position:absolute; left:50px; top:40px; width:400px; height:300px';
  document.body.append(c);
  window.pad = new PointerPad(c);
}"""


@pytest.mark.slow
def test_pointer_samples_are_canvas_px_on_the_event_clock(page: Any) -> None:
    page.evaluate(SETUP_PAD)
    t0 = page.evaluate("() => performance.timeOrigin + performance.now()")
    page.mouse.move(60, 50)
    page.mouse.move(440, 330, steps=40)
    t1 = page.evaluate("() => performance.timeOrigin + performance.now()")
    chunks = page.evaluate("() => window.pad.drain()")
    samples = [s for c in chunks for s in c]
    assert len(samples) >= 40  # every move, not one per frame
    times = [s[0] for s in samples]
    assert times == sorted(times) and t0 - 1 <= times[0] and times[-1] <= t1 + 1
    assert samples[0][1:3] == [10, 10]  # page (60, 50) - canvas corner (50, 40)
    assert samples[-1][1:3] == [390, 290]
    assert page.evaluate("() => window.pad.sizePx()") == [400, 300]
    assert page.evaluate("() => window.pad.drain()") == []  # drained


@pytest.mark.slow
def test_a_drag_outside_the_canvas_is_clamped_to_its_edge(page: Any) -> None:
    page.evaluate(SETUP_PAD)
    page.mouse.move(250, 200)
    page.mouse.down()  # pointer capture: moves outside the canvas still arrive
    page.mouse.move(700, 500, steps=5)
    page.mouse.move(5, 5, steps=5)
    page.mouse.up()
    samples = [s for c in page.evaluate("() => window.pad.drain()") for s in c]
    xs, ys = [s[1] for s in samples], [s[2] for s in samples]
    assert max(xs) == 400 and max(ys) == 300 and min(xs) == 0 and min(ys) == 0
    assert any(s[3] == 1 for s in samples)  # the left button while dragging


@pytest.mark.slow
def test_many_samples_are_split_into_messages_of_at_most_256(page: Any) -> None:
    page.evaluate(SETUP_PAD)
    sizes = page.evaluate(
        """() => { for (let i = 0; i < 600; i += 1) window.pad.push(i, 1, 2, 0);
                   return window.pad.drain().map((c) => c.length); }"""
    )
    assert sizes == [256, 256, 88]


@pytest.mark.slow
def test_arrow_keys_move_the_hand_from_its_last_position(page: Any) -> None:
    page.evaluate(SETUP_PAD)
    page.mouse.move(250, 190)  # canvas (200, 150)
    page.evaluate(
        "() => { window.pad.drain(); window.pad.element.tabIndex = 0; window.pad.element.focus(); }"
    )
    page.keyboard.press("ArrowRight")
    page.keyboard.press("Shift+ArrowUp")
    samples = [s for c in page.evaluate("() => window.pad.drain()") for s in c]
    step = 0.01 * 300  # 1 % of the pad's smaller side
    assert [s[1:3] for s in samples] == [[200 + step, 150], [200 + step, 150 - 5 * step]]


@pytest.mark.slow
def test_the_wheel_and_the_q_e_keys_turn_the_hand_about_the_vertical(page: Any) -> None:
    """A wheel notch away turns counterclockwise by 5 degrees (Shift: 15), q and e by key;
    each turn is a sample at the last position, and the message's yaw_rad is the pad's."""
    page.evaluate(SETUP_PAD)
    page.mouse.move(250, 190)  # canvas (200, 150)
    page.evaluate(
        "() => { window.pad.drain(); window.pad.element.tabIndex = 0; window.pad.element.focus(); }"
    )
    yaws = []
    for act in ("wheel-away", "wheel-away", "e", "Shift+q", "wheel-toward"):
        if act.startswith("wheel"):
            page.mouse.wheel(0, -100 if act == "wheel-away" else 100)
            page.wait_for_function(f"() => window.pad.pending.length === {len(yaws) + 1}")
        else:
            page.keyboard.press(act)
        yaws.append(page.evaluate("() => window.pad.yawRad"))
    step = math.radians(5)
    assert yaws == pytest.approx([step, 2 * step, step, 4 * step, 3 * step], abs=1e-12)
    samples = [s for c in page.evaluate("() => window.pad.drain()") for s in c]
    assert [s[1:3] for s in samples] == [[200, 150]] * 5  # turned where the hand was
    scrolled = page.evaluate("() => window.scrollY")
    assert scrolled == 0  # the wheel turned the hand, it did not scroll the page


# -- view --------------------------------------------------------------------------------------
@pytest.mark.slow
def test_the_view_draws_the_target_where_view_m_puts_it(page: Any) -> None:
    view_m = [-0.5, 0.9, -0.1, 1.0]
    target_m = [0.55, 0.7]
    hand_m = [0.2, 0.3]
    command_m = [-0.2, 0.6]
    out = page.evaluate(
        """async ([viewM, target, hand, command]) => {
          const { OverheadView } = await import('/view.js');
          const c = document.createElement('canvas');
          c.style.cssText = 'width:700px; height:400px; display:block';
          document.body.append(c);
          const view = new OverheadView(c);
          view.setScene({ frame: 'shoulder', view_m: viewM, target_radius_m: 0.03 });
          view.draw({ robot: { joints_m: [[0, 0], [0.3, 0.25], hand], command_m: command }, target_m: target, safety: {} });
          return { w: c.clientWidth, h: c.clientHeight };
        }""",
        [view_m, target_m, hand_m, command_m],
    )
    assert out["w"] == 700 and out["h"] == 400
    # the metres -> px transform, computed here from the contract: one scale, centred, y up
    scale = min(700 / (view_m[1] - view_m[0]), 400 / (view_m[3] - view_m[2]))
    ox = (700 - scale * (view_m[1] - view_m[0])) / 2
    oy = (400 - scale * (view_m[3] - view_m[2])) / 2

    def to_px(p: list[float]) -> tuple[float, float]:
        return (ox + (p[0] - view_m[0]) * scale, oy + (view_m[3] - p[1]) * scale)

    def rgb_at(x: float, y: float) -> list[int]:
        return page.evaluate(
            """([x, y]) => { const c = document.querySelector('canvas'); const d = window.devicePixelRatio || 1;
                return Array.from(c.getContext('2d').getImageData(Math.round(x * d), Math.round(y * d), 1, 1).data).slice(0, 3); }""",
            [x, y],
        )

    r, g, b = rgb_at(*to_px(target_m))
    assert g > 150 and r < 80 and b < 130, f"no green target at its place: {(r, g, b)}"
    r, g, b = rgb_at(*to_px([target_m[0] + 0.06, target_m[1]]))  # 2 radii away: background
    assert max(r, g, b) < 20
    assert min(rgb_at(*to_px(hand_m))) > 180  # the hand, drawn light
    r, g, b = rgb_at(*to_px(command_m))  # the commanded point: a blue cross
    assert b > 150 and r < 120
    assert max(rgb_at(690, 10)) < 20  # black background (Fig. 3.2)


# -- screens -----------------------------------------------------------------------------------
SETUP_SCREENS = """async () => {
  const { ScreenHost } = await import('/screens.js');
  const banner = document.createElement('div');
  const overlay = document.createElement('div');
  document.body.append(banner, overlay);
  window.answers = [];
  window.changes = [];
  window.host = new ScreenHost({ banner, overlay }, (id, data) => window.answers.push({ id, data }),
    (u) => u + '?token=T', (s) => window.changes.push(s && s.id));
}"""
TLX_NAMES = ["mental", "physical", "temporal", "performance", "effort", "frustration"]


@pytest.mark.slow
def test_tlx_answers_only_once_every_scale_is_rated(page: Any) -> None:
    page.evaluate(SETUP_SCREENS)
    scales = [
        {"name": n, "title": n.title(), "description": f"How {n}?", "low": "Low", "high": "High"}
        for n in TLX_NAMES
    ]
    page.evaluate(
        "s => window.host.show({ id: 'tlx-1', kind: 'tlx', data: { mapping_label: 'Mapping 2', scales: s } })",
        scales,
    )
    submit = page.get_by_test_id("tlx-submit")
    assert page.get_by_test_id("tlx-mapping").inner_text() == "Mapping 2"
    for i, name in enumerate(TLX_NAMES):
        assert submit.is_disabled(), f"submit enabled with {i} of 6 scales rated"
        page.get_by_test_id(f"tlx-{name}").fill(str(10 * i))
    submit.click()
    ratings = {n: 10 * i for i, n in enumerate(TLX_NAMES)}
    assert page.evaluate("() => window.answers") == [{"id": "tlx-1", "data": {"ratings": ratings}}]
    assert page.evaluate("() => window.changes") == ["tlx-1", None]  # answered: screen gone


@pytest.mark.slow
def test_calibration_result_links_carry_the_token_and_answer_the_choice(page: Any) -> None:
    page.evaluate(SETUP_SCREENS)
    page.evaluate(
        """() => window.host.show({ id: 'c-1', kind: 'calibration_result', data: {
            figure_url: '/files/s/fig.png', report_url: '/files/s/r.json', choices: ['keep', 'redo'],
            report: { verdict: 'GO', go: true, model: 'variable-similarity',
              heldout_error_mm: { affine: 12.5, 'variable-similarity': 14.0 }, bijective: true,
              robot_workspace_covered: 0.8123, lines: ['a', 'b'] },
            error: null } })"""
    )
    src = page.get_by_test_id("calibration-figure").get_attribute("src")
    assert src.endswith("/files/s/fig.png?token=T")
    rows = page.get_by_test_id("calibration-report").locator("tr").all_inner_texts()
    assert [" ".join(r.split()) for r in rows] == [  # plain words, units, percentages
        "mapping model used variable-similarity",
        "error on the held-out motion (mm): affine 12.50",
        "error on the held-out motion (mm): variable-similarity 14",
        "one-to-one (no folds in the mapping) yes",
        "robot workspace reachable (%) 81.2",
    ]
    note = page.get_by_test_id("calibration-model-note").inner_text()
    assert "although affine has a smaller held-out error" in note  # the verdict's choice, said
    page.get_by_test_id("choice-redo").click()
    assert page.evaluate("() => window.answers") == [{"id": "c-1", "data": {"choice": "redo"}}]


@pytest.mark.slow
def test_washout_banner_says_what_to_do_follows_the_progress_and_clears(page: Any) -> None:
    """3.3.4: a banner above the view (the person must see the robot), not a dialog; the
    state's progress moves its bar; a `none` screen (the washout ended) takes it away."""
    page.evaluate(SETUP_SCREENS)
    page.evaluate(
        """() => window.host.show({ id: 'w-1', kind: 'washout_progress', data: {
            mapping_label: 'mapping 2', index: 1, count: 2, fraction: 0.5, note: 'The robot stopped.' } })"""
    )
    text = page.get_by_test_id("washout-progress-text").inner_text()
    assert "after mapping 2" in text and "follow the robot's hand" in text
    assert "Segment 2 of 2" in text
    assert page.get_by_test_id("washout-note").inner_text() == "The robot stopped."
    in_banner = (
        "() => window.host.slots.banner.querySelector('[data-testid=washout-progress]') !== null"
    )
    assert page.evaluate(in_banner)
    page.evaluate("() => window.host.update({ progress: 0.75 })")
    assert page.get_by_test_id("washout-progress").get_attribute("value") == "0.75"
    assert page.evaluate("() => window.answers") == []  # nothing to answer
    page.evaluate("() => window.host.show({ id: 'w-2', kind: 'none', data: {} })")
    assert page.get_by_test_id("screen-washout_progress").count() == 0
    assert page.evaluate("() => window.changes") == ["w-1", None]


@pytest.mark.slow
def test_rest_continues_only_after_its_countdown(page: Any) -> None:
    page.evaluate(SETUP_SCREENS)
    page.evaluate("() => window.host.show({ id: 'r-1', kind: 'rest', data: { seconds: 0.4 } })")
    button = page.get_by_test_id("rest-continue")
    assert button.is_disabled()
    page.wait_for_function("() => !document.querySelector('[data-testid=rest-continue]').disabled")
    button.click()
    assert page.evaluate("() => window.answers") == [{"id": "r-1", "data": {"continue": True}}]


@pytest.mark.slow
def test_preference_sends_the_chosen_label(page: Any) -> None:
    page.evaluate(SETUP_SCREENS)
    page.evaluate(
        "() => window.host.show({ id: 'p-1', kind: 'preference', data: { labels: ['Mapping 1', 'Mapping 2'] } })"
    )
    assert page.get_by_test_id("preference-submit").is_disabled()
    page.get_by_test_id("preference-option-1").check()
    page.get_by_test_id("preference-submit").click()
    assert page.evaluate("() => window.answers") == [{"id": "p-1", "data": {"choice": "Mapping 2"}}]


@pytest.mark.slow
def test_results_link_and_figures_carry_the_token(page: Any) -> None:
    page.evaluate(SETUP_SCREENS)
    page.evaluate(
        """() => window.host.show({ id: 'x-1', kind: 'results', data: { url: '/files/s/index.html',
            figures: [{ url: '/files/s/f1.png', sentence: 'Fig. 3.6: no difference.' }] } })"""
    )
    assert (
        page.get_by_test_id("results-link")
        .get_attribute("href")
        .endswith("/files/s/index.html?token=T")
    )
    figures = page.get_by_test_id("results-figures")
    assert figures.locator("img").get_attribute("src").endswith("/files/s/f1.png?token=T")
    assert figures.locator("figcaption").inner_text() == "Fig. 3.6: no difference."
    assert page.locator("iframe").count() == 0  # the server forbids framing
    page.get_by_test_id("screen-close").click()
    assert page.evaluate("() => window.changes") == ["x-1", None]
    assert page.evaluate("() => window.answers") == []  # closing is not an answer


@pytest.mark.slow
def test_the_page_loads_nothing_from_outside_its_own_origin(browser: Any, static_url: str) -> None:
    """Issue 8: loopback only (no CDN, no web fonts): every request the page makes is its own."""
    pg = browser.new_page()
    requests: list[str] = []
    pg.on("request", lambda r: requests.append(r.url))
    pg.goto(f"{static_url}/static/index.html")
    pg.wait_for_function("() => window.teleoplab && window.teleoplab.frames > 3")
    pg.close()
    own = (static_url, static_url.replace("http://", "ws://"), "data:")
    assert requests and all(u.startswith(own) for u in requests), requests


@pytest.mark.slow
@pytest.mark.parametrize(
    "screen",
    [
        {"kind": "rest", "data": {"seconds": 30, "set": 1, "n_sets": 3}},
        {
            "kind": "calibration_result",
            "data": {
                "figure_url": "/files/s/fig.png",
                "report_url": "/files/s/r.json",
                "choices": ["keep", "redo"],
                "error": None,
                "report": {
                    "verdict": "GO",
                    "go": True,
                    "model": "variable-similarity",
                    "heldout_error_mm": {"affine": 12.5},
                    "bijective": True,
                    "lines": ["a"],
                },
            },
        },
        {
            "kind": "calibration_result",
            "data": {
                "figure_url": None,
                "report": None,
                "choices": ["redo"],
                "error": "the robot stopped (press Resume the run, then Redo)",
            },
        },
        {"kind": "message", "data": {"text": "The results could not be made."}},
    ],
    ids=["rest", "calibration_result", "calibration_error", "message"],
)
def test_the_screens_the_study_run_does_not_reach_pass_axe(page: Any, screen: dict) -> None:
    """Issue 23: every screen checked by axe-core; the two-views Chromium test covers the
    surveys and results, these are the rest, the calibration result (and its error) and a
    message (axe limited to the dialog: the test's blank host page is not the console)."""
    from axe_playwright_python.sync_playwright import Axe

    page.evaluate(SETUP_SCREENS)
    page.evaluate("s => window.host.show({ id: 'x-1', ...s })", screen)
    page.locator("section.screen").wait_for()
    response = Axe().run(page, context="section.screen").response
    serious = [v["id"] for v in response["violations"] if v["impact"] in ("serious", "critical")]
    assert serious == [], response["violations"]
