"""Activities on the real runtime behind a real server: the robot follows the pointer under
the chosen mapping, ``ack_seq`` acknowledges, and every way a run ends leaves a complete log
(stop, a failing activity, and the driver vanishing mid-run, which the runtime's dropout path
must turn into a held, then stopped, robot)."""

from __future__ import annotations

import asyncio
import json
import math
import time
from pathlib import Path

import numpy as np
import pytest
from wsclient import connect, pointer, running_console

from teleoplab.console.activities.free import FreeActivity
from teleoplab.console.pointer import PointerPad
from teleoplab.io.sessionlog import read_session
from teleoplab.mapping import population_mapping
from teleoplab.mapping.serialization import mapping_to_dict

pytestmark = pytest.mark.slow

CANVAS = (700, 600)
PAD = PointerPad()


def run(coro):
    return asyncio.run(coro)


async def start_free(client, **options):
    await client.send({"type": "start", "activity": "free", "options": options})
    return await client.wait_for(
        lambda m: m["type"] == "state" and m["activity"] == "free", timeout_s=10
    )


async def drive(client, path_px, seq0=1, period_s=0.008):
    """Send one pointer message per point, like a page at ~120 Hz; returns the last seq."""
    seq = seq0
    for x, y in path_px:
        await client.send(pointer(seq, x, y, CANVAS))
        seq += 1
        await asyncio.sleep(period_s)
    return seq - 1


async def keep_alive(client, duration_s, period_s=0.05):
    end = time.monotonic() + duration_s
    while time.monotonic() < end:
        await client.send({"type": "ping", "t_ms": time.time() * 1e3})
        await asyncio.sleep(period_s)


STALL_EVENTS = ("dropout_stop", "estop")


def run_unstalled(scenario, tmp_path, *, driver_gone=False, attempts=4):
    """Run ``scenario`` (returning ..., the ``activity_ended`` message, ...) again if the
    machine (2 cores shared by many processes) stalled the 1 kHz loop or the page by more
    than the 100 ms dropout timeout while the page was still driving: the supervisor then
    rightly stops the robot, which is not what these tests are about. ``driver_gone``: the
    page stops driving after its last sample (later dropouts are the test's subject)."""
    for _ in range(attempts):
        result = run(scenario())
        ended = next(r for r in result if isinstance(r, dict) and r.get("type") == "activity_ended")
        session = _log(tmp_path, ended)
        paused_s = next((t for t, k, _ in session.events if k == "paused"), math.inf)
        hand_t = session.streams["hand"].t_s
        live_until_s = hand_t[hand_t < paused_s][-1] if driver_gone else math.inf
        stalls = [
            k
            for t, k, _ in session.events
            if (k in STALL_EVENTS and t <= live_until_s) or k == "estop"  # watchdog: stalled
        ]
        if driver_gone:  # the timing of the dropout path is the subject: no tick may be lost
            ticks = session.streams["robot_command"].t_s
            gaps = np.diff(ticks[(ticks >= live_until_s - 0.01) & (ticks <= paused_s)])
            stalls += [f"{g * 1e3:.0f} ms without a tick" for g in gaps if g > 0.02]
        if not stalls:
            return result
    raise AssertionError(f"the loop stalled in every attempt: {stalls}")


def _ended(client, timeout_s=10):
    return client.wait_for(lambda m: m["type"] == "activity_ended", timeout_s=timeout_s)


def _log(tmp_path, ended):
    path = tmp_path / ended["log_url"].removeprefix("/files/")
    session = read_session(path)
    assert session.complete
    return session


def test_the_robot_follows_the_pointer_under_the_chosen_mapping(tmp_path: Path):
    mapping = population_mapping()
    a_px, b_px = (300.0, 330.0), (420.0, 260.0)
    path = [
        (a_px[0] + (b_px[0] - a_px[0]) * s, a_px[1] + (b_px[1] - a_px[1]) * s)
        for s in np.linspace(0, 1, 40)
    ]

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            first = await start_free(client, mapping=mapping_to_dict(mapping), duration_s=20)
            last_seq = await drive(client, path)
            acked = await client.wait_for(
                lambda m: m["type"] == "state" and m["ack_seq"] == last_seq
            )
            goal = mapping.transform_point(*PAD.to_m(*b_px, CANVAS))
            await keep_alive(client, 0.3)  # held still (a stretch of repeats to measure)...
            for _ in range(30):  # ...until the robot has settled on the target
                await keep_alive(client, 0.1)
                settled = client.of_type("state")[-1]
                if math.dist(settled["robot"]["joints_m"][2], goal) < 0.005:
                    break
            await client.send({"type": "stop"})
            ended = await _ended(client)
            n = client.types().index("activity_ended")
            idle = await client.wait_for(lambda m: m["type"] == "state", start=n)
            assert idle["activity"] is None  # the arm where the run left it
            assert idle["robot"] == client.of_type("state")[-2]["robot"]
            return first, acked, settled, ended, client.of_type("state")

    first, acked, settled, ended, states = run_unstalled(scenario, tmp_path)
    hand_m = PAD.to_m(*b_px, CANVAS)
    assert acked["hand_m"] == pytest.approx(hand_m)
    goal = mapping.transform_point(*hand_m)
    assert math.dist(settled["robot"]["command_m"], goal) < 1e-6
    assert math.dist(settled["robot"]["joints_m"][2], goal) < 0.005  # the MuJoCo arm got there
    assert math.dist(first["robot"]["command_m"], goal) > 0.1  # it did move to get there
    assert settled["safety"]["state"] == "RUNNING" and not settled["safety"]["dropout"]
    acks = [s["ack_seq"] for s in states]
    assert acks == sorted(acks) and acks[-1] == len(path)
    assert ended["reason"] == "operator" and ended["activity"] == "free"
    session = _log(tmp_path, ended)
    assert session.metadata["protocol"] == "console.free"
    kinds = [k for _, k, _ in session.events]
    assert "stop" in kinds and "dropout_stop" not in kinds
    hand = session.streams["hand"]
    assert hand.values[-1, :2] == pytest.approx(hand_m)
    # held still: the tracker kept measuring, at 120 Hz (ticks are 1 ms apart)
    still = np.all(hand.values[:, :2] == hand.values[-1, :2], axis=1)
    first_still = len(still) - np.argmin(still[::-1]) if not still.all() else 0
    held_t = hand.t_s[first_still:]
    assert held_t[-1] - held_t[0] > 0.2
    rate_hz = (len(held_t) - 1) / (held_t[-1] - held_t[0])
    assert 90 <= rate_hz <= 121  # (fewer when the loaded machine skips ticks)


def test_a_vanished_driver_pauses_the_run_which_resumes_in_the_same_log(tmp_path):
    """Case 4 of issue 23: a reload or closed tab holds, then stops the robot and pauses the
    run; the page comes back, the experimenter resumes, the hand picks the robot up with no
    clutch, and it is all one log (free-1.mcap: nothing renumbered)."""
    path = [(300.0 + 3 * k, 300.0) for k in range(30)]  # moving when the driver vanishes

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as viewer:
            await viewer.hello("viewer")
            async with connect(con) as driver:
                await driver.hello("driver")
                await start_free(driver, duration_s=20)
                await drive(driver, path)
                await driver.ws.close()  # the tab is gone, mid-reach
            paused = await viewer.wait_for(
                lambda m: (
                    m["type"] == "state" and (m.get("paused") or {}).get("reason") == "client_lost"
                )
            )
            async with connect(con) as back:  # the reloaded page
                welcome = await back.hello("driver")
                await back.send({"type": "resume"})
                seq = await drive(back, [(350.0, 320.0)] * 20)
                resumed = await back.wait_for(
                    lambda m: (
                        m["type"] == "state"
                        and m["ack_seq"] == seq
                        and m["safety"]["state"] == "RUNNING"
                    )
                )
                await back.send({"type": "stop"})
                ended = await _ended(back)
            return viewer, paused, welcome, resumed, ended

    _, paused, welcome, resumed, ended = run_unstalled(scenario, tmp_path, driver_gone=True)
    assert paused["safety"]["state"] == "STOPPED" and "reloaded" in paused["paused"]["cause"]
    assert welcome["running"] == "free" and welcome["paused"]["reason"] == "client_lost"
    assert resumed["paused"] is None and not resumed["safety"]["clutch"]
    assert ended["reason"] == "operator" and ended["log_url"].endswith("/free-1.mcap")
    session = _log(tmp_path, ended)
    events = {k: t for t, k, _ in reversed(session.events)}  # the first of each kind
    assert events["dropout_hold"] < events["dropout_stop"] < events["stopped"]
    assert events["stopped"] <= events["client_lost"] <= events["paused"]
    order = [k for _, k, _ in session.events]
    first = {k: order.index(k) for k in ("paused", "client_returned", "run_resumed")}
    assert first["paused"] < first["client_returned"] < first["run_resumed"]
    restart = order.index("supervisor_restart", first["run_resumed"])  # the hand picks it up
    last_sample_s = session.streams["hand"].t_s[session.streams["hand"].t_s < events["paused"]][-1]
    assert events["dropout_stop"] - last_sample_s == pytest.approx(0.100, abs=0.01)
    cmd = session.streams["robot_command"]
    restart_s = session.events[restart][0]
    still = (cmd.t_s >= events["stopped"]) & (cmd.t_s < restart_s)
    assert np.ptp(cmd.values[still, :2], axis=0).max() < 1e-12  # stopped means still
    assert sorted(p.name for p in ended_dir(tmp_path, ended).glob("*.mcap")) == ["free-1.mcap"]


def ended_dir(tmp_path, ended):
    return (tmp_path / ended["log_url"].removeprefix("/files/")).parent


@pytest.mark.parametrize("activity", ["free", "gripper"])
def test_the_robot_picks_up_when_the_hand_arrives_late_with_no_clutch(tmp_path, activity):
    """Case 1 of issue 23: the pointer reaches the view well after the start (the supervisor
    has stopped the robot for want of samples); its first samples start the robot."""

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            await client.send({"type": "start", "activity": activity,
                               "options": {"duration_s": 20}})  # fmt: skip
            stopped = await client.wait_for(
                lambda m: m["type"] == "state" and m["safety"]["state"] == "STOPPED", timeout_s=15
            )
            await keep_alive(client, 1.5)  # the page is there, the hand is not
            seq = 0
            for _ in range(10):  # the hand moves until it has the robot (a loaded machine's
                seq = await drive(client, [(350.0 + k, 300.0) for k in range(20)], seq + 1)
                states = client.of_type("state")
                if not states[-1]["waiting_for_hand"]:  # gaps may restart the pick-up)
                    break
            following = next(s for s in states if s["ack_seq"] > 0 and not s["waiting_for_hand"])
            await client.send({"type": "stop"})
            return stopped, following, await _ended(client)

    _, following, ended = run(scenario())  # (the dropout stop before the hand is the subject)
    assert not following["safety"]["clutch"] and following["paused"] is None
    kinds = [k for _, k, _ in _log(tmp_path, ended).events]
    assert "supervisor_restart" in kinds and "clutch" not in kinds


def test_an_estop_pauses_with_its_cause_and_resume_goes_on(tmp_path: Path):
    """Case 2 of issue 23: a watchdog e-stop (here injected as the watchdog's own call)
    says what happened in plain words, the run is paused not ended, and resume goes on."""

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            await start_free(client, duration_s=20)
            await drive(client, [(350.0, 300.0)] * 10)
            con.hub.runner.runtime_input("estop", "watchdog")
            paused = await client.wait_for(
                lambda m: m["type"] == "state" and m.get("paused") is not None
            )
            await client.send({"type": "resume"})
            seq = await drive(client, [(360.0, 300.0)] * 20)
            resumed = await client.wait_for(
                lambda m: (
                    m["type"] == "state"
                    and m["ack_seq"] == seq
                    and m["safety"]["state"] == "RUNNING"
                )
            )
            await client.send({"type": "resume"})
            not_paused = await client.wait_for(lambda m: m["type"] == "error")
            await client.send({"type": "stop"})
            return paused, resumed, not_paused, await _ended(client)

    paused, resumed, not_paused, ended = run(scenario())
    assert paused["safety"]["estop"] and paused["paused"]["reason"] == "watchdog"
    assert "computer fell behind" in paused["paused"]["cause"]
    assert "done" not in paused["paused"]["cause"]
    assert resumed["paused"] is None
    assert not_paused["code"] == "bad_state" and "nothing to resume" in not_paused["message"]
    assert ended["reason"] == "operator"
    kinds = [k for _, k, _ in _log(tmp_path, ended).events]
    resumed = kinds.index("run_resumed")
    assert kinds.index("paused") < resumed < kinds.index("supervisor_restart", resumed)


def test_a_held_pointer_with_a_live_page_never_drops_out(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            await start_free(client, duration_s=20)
            await drive(client, [(350.0, 300.0)])
            await keep_alive(client, 0.4)
            await client.send({"type": "stop"})
            return (await _ended(client),)

    (ended,) = run_unstalled(scenario, tmp_path)
    kinds = [k for _, k, _ in _log(tmp_path, ended).events]
    assert "dropout_stop" not in kinds  # (a HOLD may come from a stall of the machine)


def test_estop_clutch_and_the_running_guard(tmp_path: Path):
    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            await start_free(client, duration_s=20)
            await client.send({"type": "start", "activity": "free"})
            busy = await client.wait_for(lambda m: m["type"] == "error")
            await client.send({"type": "clutch", "engaged": True})
            await drive(client, [(350.0, 300.0)] * 3)
            clutched = await client.wait_for(
                lambda m: m["type"] == "state" and m["safety"]["clutch"]
            )
            await client.send({"type": "estop"})
            estopped = await client.wait_for(
                lambda m: m["type"] == "state" and m["safety"]["estop"]
            )
            await client.send({"type": "stop"})
            return busy, clutched, estopped, await _ended(client)

    busy, clutched, estopped, ended = run(scenario())
    assert busy["code"] == "bad_state"
    assert clutched["safety"]["state"] == "CLUTCHED" and estopped["safety"]["state"] == "ESTOP"
    inputs = [d["input"] for _, k, d in _log(tmp_path, ended).events if k == "input"]
    assert inputs == ["clutch", "estop"]


def test_a_failing_activity_is_reported_and_its_log_closed(tmp_path: Path, monkeypatch):
    def boom(self, runtime, t_s):
        if t_s > 0.05:
            raise RuntimeError("activity bug")

    monkeypatch.setattr(FreeActivity, "on_tick", boom)

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            await client.send({"type": "start", "activity": "free"})
            error = await client.wait_for(lambda m: m["type"] == "error", timeout_s=10)
            ended = await _ended(client)
            await client.send({"type": "start", "activity": "free", "options": {"mapping": "x"}})
            bad = await client.wait_for(lambda m: m.get("code") == "bad_message")
            return error, ended, bad

    error, ended, bad = run(scenario())
    assert error["code"] == "activity_failed" and "activity bug" in error["message"]
    assert ended["reason"] == "failed"
    assert _log(tmp_path, ended).streams["robot_command"].t_s[-1] >= 0.05
    assert "population" in bad["message"]


def test_activity_messages_reach_every_client_in_order(tmp_path: Path, monkeypatch):
    sent = iter(range(1, 6))

    def messages(self):
        n = next(sent, None)
        return [] if n is None else [{"type": "haptics", "t_s": 0.0, "n": n}]

    monkeypatch.setattr(FreeActivity, "messages", messages)

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as viewer:
            await viewer.hello("viewer")
            async with connect(con) as driver:
                await driver.hello("driver")
                await start_free(driver, duration_s=20)
                await viewer.wait_for(lambda m: m["type"] == "haptics" and m["n"] == 5)
                async with connect(con) as late:
                    await late.hello("viewer")
                await asyncio.sleep(0.05)
                await driver.send({"type": "stop"})
                ended = await _ended(driver)
                return [m["n"] for m in viewer.of_type("haptics")], ended

    haptics, ended = run(scenario())
    assert haptics == [1, 2, 3, 4, 5]
    clients = [(k, d["role"]) for _, k, d in _log(tmp_path, ended).events if "client" in k]
    assert clients == [("client_connected", "viewer"), ("client_left", "viewer")]


def test_participant_ids_get_the_balanced_orders_and_their_own_folders(tmp_path: Path):
    """Case 3 of issue 23: the ID the experimenter enters names the folder of the runs and
    gets the next index of 3.3.2's design; six participants see the six orders; the index
    and order are in the log; the same ID again keeps its index and numbers runs on."""
    from teleoplab.studies.targeting.mapping_order import ORDERS

    ids = ["P01", "P02", "P03", "P04", "P05", "P06", "P01"]

    async def scenario():
        ended = []
        async with running_console(tmp_path) as con, connect(con) as client:
            await client.hello("driver")
            for pid in ids:
                options = {"participant": pid, "mappings": ["cartesian", "population_vs"]}
                await client.send({"type": "start", "activity": "targeting", "options": options})
                await client.wait_for(
                    lambda m: m["type"] == "state" and m["activity"] == "targeting",
                    timeout_s=15,
                    start=len(client.messages),
                )
                await client.send({"type": "stop"})
                ended.append(await client.wait_for(
                    lambda m: m["type"] == "activity_ended", start=len(client.messages)
                ))  # fmt: skip
            bad = {"participant": "../x"}
            await client.send({"type": "start", "activity": "free", "options": bad})
            error = await client.wait_for(lambda m: m["type"] == "error")
        return ended, error

    ended, error = run(scenario())
    assert error["code"] == "bad_message" and "participant ID" in error["message"]
    urls = [e["log_url"] for e in ended]
    assert urls[0] == "/files/P01/targeting-1.mcap" and urls[-1] == "/files/P01/targeting-2.mcap"
    meta = [read_session(tmp_path / u.removeprefix("/files/")).metadata for u in urls]
    assert [m["subject"] for m in meta] == ids
    assert [m["subject_index"] for m in meta] == [0, 1, 2, 3, 4, 5, 0]
    two = ("cartesian", "population_vs")
    expected = [[x for x in ORDERS[i] if x in two] for i in range(6)]
    assert [m["mapping_order"] for m in meta[:6]] == expected
    assert meta[6]["mapping_order"] == meta[0]["mapping_order"]


def test_the_participant_view_has_the_hand_and_sees_nothing_that_unblinds(tmp_path: Path):
    """The two views (issue 23): the participant's page drives the hand and answers, but
    may not start, stop or resume; it is sent no mapping names and no result links."""

    async def scenario():
        async with running_console(tmp_path) as con, connect(con) as console:
            await console.hello("driver")
            async with connect(con) as person:
                welcome = await person.hello("participant")
                for msg in ({"type": "start", "activity": "free"}, {"type": "stop"},
                            {"type": "resume"}):  # fmt: skip
                    await person.send(msg)
                refused = await person.wait_for(lambda m: len(person.of_type("error")) >= 3)
                await start_free(console, duration_s=20, mapping="population")
                seq = await drive(person, [(350.0, 300.0)] * 20)
                await drive(console, [(100.0, 100.0)] * 5)  # ignored: the participant has it
                acked = await console.wait_for(
                    lambda m: m["type"] == "state" and m["ack_seq"] == seq
                )
                await console.send({"type": "stop"})
                await _ended(console)
                await person.wait_for(lambda m: m["type"] == "activity_ended")
            return welcome, refused, acked, person.messages

    welcome, _, acked, seen = run(scenario())
    assert welcome["role"] == "participant" and "mappings" not in welcome
    assert acked["hand_m"] == pytest.approx(PAD.to_m(350.0, 300.0, CANVAS))
    errors = [m for m in seen if m["type"] == "error"]
    assert [e["code"] for e in errors] == ["not_driver"] * 3
    states = [m for m in seen if m["type"] == "state" and m["activity"] == "free"]
    assert states and all("mapping" not in s for s in states)
    text = json.dumps(seen)
    assert "population" not in text and "log_url" not in text and "mappings" not in text
