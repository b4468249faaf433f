"""The console's clients: the single driver, the viewers, message dispatch and broadcast.

One :class:`ConsoleHub` per server. Every WebSocket is a :class:`Client`; the first to say
``hello`` as ``driver`` drives (the experimenter's console: it starts, stops and resumes
activities; its pointer is the hand tracker unless a participant view is connected), later
ones are viewers (a second driver is told it views, and takes over when the driver leaves).
One page may say ``hello`` as ``participant`` (``/participant``): its pointer is then the hand
and it answers the surveys, it may clutch and e-stop, and it is sent nothing that unblinds
the condition (:func:`for_participant`: no mapping names, no results, no fit reports).
Messages from the runtime thread arrive through :meth:`ConsoleHub.post`
(``call_soon_threadsafe``); a ``state`` is encoded once and each client keeps only the newest
unsent one, so a slow viewer drops states instead of queueing them (and never delays the
driver).
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import json
import math
import sys
import time
import traceback
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aiohttp import WSMsgType, web

from teleoplab.console.activities.base import (
    ActivityContext,
    activity_class,
    available_activities,
)
from teleoplab.console.messages import (
    ANSWER_RATE_PER_S,
    DRIVER_ONLY,
    MAX_ANSWER_BYTES,
    MAX_MESSAGE_BYTES,
    MAX_SAMPLES,
    PARTICIPANT_MAY,
    RATE_LIMIT_PER_S,
    MessageError,
    RateLimiter,
    error_message,
    parse_message,
)
from teleoplab.console.participants import (
    ParticipantRegistry,
    check_participant_id,
    next_run_index,
)
from teleoplab.console.pointer import PointerFeed, PointerPad
from teleoplab.console.runner import ActivityRunner
from teleoplab.errors import TeleoplabError

MAX_OUTBOX = 1000  # messages waiting for one client; more means it stopped reading
MAX_CLIENTS = 32  # one driver and its viewers; more is refused before the upgrade (503)
CLOSE_POLICY = 1008  # WebSocket close code "policy violation"
CLOSE_WAIT_S = 2.0  # how long queued replies may take to go out before a policy close
# A page says hello as soon as its socket opens (connection.js); a socket still silent after
# this long holds a seat for nothing, and 32 of them would lock the real driver out (503).
HELLO_TIMEOUT_S = 5.0
# Fig. 3.2 view of the robot: the shoulder at the origin, the arm's forward workspace.
VIEW_M = (-0.65, 0.75, -0.10, 1.05)
TARGET_RADIUS_M = 0.02  # drawn size of a target (not given in 3.3.2; assumed)
# Screens the participant's view is shown: the task's, never a report or the results.
PARTICIPANT_SCREENS = ("calibration_progress", "washout_progress", "rest", "tlx", "preference",
                       "message", "none")  # fmt: skip
PARTICIPANT_STATE_HIDDEN = ("mapping",)  # free teleoperation's mapping name


@dataclass(eq=False)
class Client:
    ws: web.WebSocketResponse
    client_id: int
    role: str | None = None
    limiter: RateLimiter = field(default_factory=RateLimiter)
    answers: RateLimiter = field(default_factory=lambda: RateLimiter(ANSWER_RATE_PER_S))
    outbox: deque[str] = field(default_factory=deque)
    state: str | None = None
    wake: asyncio.Event = field(default_factory=asyncio.Event)
    closing: tuple[int, bytes] | None = None  # close after what is queued has been sent
    wants_driver: bool = False  # said hello as driver while another drove

    def queue(self, text: str) -> None:
        if self.state is not None:  # keep the order: a state posted before this goes first
            self.outbox.append(self.state)
            self.state = None
        self.outbox.append(text)
        self.wake.set()

    def set_state(self, text: str) -> None:
        self.state = text
        self.wake.set()

    def close_after_sending(self, code: int, reason: bytes) -> None:
        self.closing = (code, reason)
        self.wake.set()


class ConsoleHub:
    """Clients, the driver lock, activities and broadcast; see the module docstring."""

    def __init__(
        self,
        out_dir: Path,
        *,
        session_id: str | None = None,
        pad: PointerPad | None = None,
        mappings: dict[str, Any] | None = None,
        lost_grace_s: float = 1.0,
        rt_priority: int | None = None,
        protocol: dict[str, dict[str, Any]] | None = None,
        foxglove_port: int | None = None,
    ) -> None:
        self.protocol = dict(protocol or {})  # activity -> default options (--protocol)
        self.session_id = session_id or time.strftime("console-%Y%m%d-%H%M%S")
        self.out_dir = Path(out_dir)
        self.session_dir = self.out_dir / self.session_id
        self.participants = ParticipantRegistry(self.out_dir)
        self.participant: str | None = None  # the ID the experimenter entered
        self.participant_index = 0  # its index of the balanced design
        self.participant_client: Client | None = None
        self.feed = PointerFeed(pad)
        self.runner = ActivityRunner(
            self.feed,
            self.post,
            lost_grace_s=lost_grace_s,
            rt_priority=rt_priority,
            foxglove_port=foxglove_port,
        )
        self.mappings: dict[str, Any] = {"population": _population(), **(mappings or {})}
        self.clients: set[Client] = set()
        self.driver: Client | None = None
        self.last_screen: str | None = None
        self.last_state: dict[str, Any] = idle_state()
        # Import every activity now (seconds: analysis, matplotlib), not in the server's thread
        # when the first page says hello.
        self.activities = available_activities()
        self._ids = itertools.count(1)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._scene: dict[str, Any] | None = None
        self.last_screen_msg: dict[str, Any] | None = None
        self._closing_tasks: set[asyncio.Future[Any]] = set()

    # -- from the runtime thread ----------------------------------------------------------------
    def post(self, msg: dict[str, Any]) -> None:
        """Send ``msg`` to the clients; safe from any thread."""
        loop = self._loop
        if loop is None or loop.is_closed():
            return
        with contextlib.suppress(RuntimeError):  # the loop closed meanwhile (shutting down)
            loop.call_soon_threadsafe(self._deliver, msg)

    def _deliver(self, msg: dict[str, Any]) -> None:
        text = json.dumps(msg, separators=(",", ":"), allow_nan=False)
        kind = msg["type"]
        if kind == "state":
            self.last_state = msg
            self._set_state(msg, text)
            return
        if kind == "screen":
            self.last_screen = text
            self.last_screen_msg = msg
        elif kind == "activity_ended":
            self.last_screen = None
            self.last_screen_msg = None
            self.runner.mark_ended()
            msg["log_url"] = self._url_of(Path(msg.pop("log")))
            text = json.dumps(msg, separators=(",", ":"), allow_nan=False)
        self.broadcast(msg, text)
        if kind == "activity_ended":  # the robot where the run left it, nothing running
            self.last_state = {**self.last_state, "activity": None, "paused": None}
            self._set_state(self.last_state)

    def _set_state(self, msg: dict[str, Any], text: str | None = None) -> None:
        text = text or _encode(msg)
        hidden: str | None = None
        for client in self.clients:
            if client.role == "participant":
                hidden = hidden or _encode(for_participant(msg) or {})
                client.set_state(hidden)
            elif client.role is not None:
                client.set_state(text)

    def broadcast(self, msg: dict[str, Any], text: str) -> None:
        """``text`` (``msg`` encoded) to every page; the participant's gets
        :func:`for_participant` of it, or nothing."""
        hidden: str | None = None
        for client in self.clients:
            if client.role == "participant":
                if hidden is None:
                    shown = for_participant(msg)
                    hidden = _encode(shown) if shown is not None else ""
                if hidden:
                    client.queue(hidden)
            elif client.role is not None:
                client.queue(text)

    def _url_of(self, path: Path) -> str | None:
        try:
            rel = path.resolve().relative_to(self.out_dir.resolve())
        except ValueError:
            return None
        return "/files/" + rel.as_posix()

    # -- one WebSocket ----------------------------------------------------------------------------
    async def serve(self, ws: web.WebSocketResponse) -> None:
        """Run one prepared WebSocket until it closes."""
        self._loop = asyncio.get_running_loop()
        client = Client(ws, next(self._ids))
        self.clients.add(client)
        sender = asyncio.create_task(self._send_loop(client))
        expiry = self._loop.call_later(HELLO_TIMEOUT_S, self._expire_silent, client)
        try:
            async for frame in ws:
                if frame.type is WSMsgType.TEXT:
                    self._receive(client, frame.data)
                elif frame.type is WSMsgType.BINARY:
                    self._reply(client, error_message("bad_message", "frames must be JSON text"))
                if ws.closed or client.closing is not None:
                    break
            if client.closing is not None and not ws.closed:
                await self._close_after_flush(client, sender)
        finally:
            expiry.cancel()
            sender.cancel()
            self._left(client)

    def _expire_silent(self, client: Client) -> None:
        """Close a socket that has not said hello in time (see :data:`HELLO_TIMEOUT_S`)."""
        if client.role is None and not client.ws.closed:
            task = asyncio.ensure_future(client.ws.close(code=CLOSE_POLICY, message=b"no hello"))
            self._closing_tasks.add(task)
            task.add_done_callback(self._closing_tasks.discard)

    async def _close_after_flush(self, client: Client, sender: asyncio.Task[None]) -> None:
        """Close with ``client.closing`` once the sender has sent what was queued. From this
        task, which reads the socket: aiohttp's ``close`` then reads on until the peer's own
        close frame; called from another task it drops the connection at once, and with the
        peer's frames still unread the kernel resets it (the browser sees 1006, not 1008)."""
        await asyncio.wait({sender}, timeout=CLOSE_WAIT_S)
        code, reason = client.closing or (CLOSE_POLICY, b"")
        await client.ws.close(code=code, message=reason)

    async def _send_loop(self, client: Client) -> None:
        """Send queued messages, then the newest state; ends when the socket closes, or after
        flushing once ``client.closing`` is set (``serve`` then closes)."""
        ws = client.ws
        try:
            while not ws.closed:
                await client.wake.wait()
                client.wake.clear()
                if len(client.outbox) > MAX_OUTBOX:  # it stopped reading: no handshake to wait for
                    await ws.close(code=CLOSE_POLICY, message=b"not reading")
                    return
                while client.outbox:
                    await ws.send_str(client.outbox.popleft())
                if client.state is not None:
                    text, client.state = client.state, None
                    await ws.send_str(text)
                if client.closing is not None:
                    return
        except (ConnectionError, RuntimeError):
            pass  # the socket closed under us; serve() cleans up

    def _receive(self, client: Client, text: str) -> None:
        if client.closing is not None:
            return
        verdict = client.limiter.admit(time.monotonic())
        if verdict == "flood":
            client.close_after_sending(CLOSE_POLICY, b"rate limit")
            return
        if verdict != "ok":
            if verdict == "limited":
                self._reply(
                    client,
                    error_message("rate_limited", f"more than {RATE_LIMIT_PER_S} messages/s"),
                )
            return
        try:
            msg = parse_message(text)
            self._dispatch(client, msg)
        except MessageError as exc:
            self._reply(client, exc.reply())
        except TeleoplabError as exc:
            self._reply(client, error_message("bad_message", str(exc)))
        except Exception as exc:  # a bug must not drop the driver (that would stop the robot)
            traceback.print_exc(file=sys.stderr)
            self._reply(client, error_message("internal_error", f"{type(exc).__name__}: {exc}"))

    def _reply(self, client: Client, msg: dict[str, Any]) -> None:
        client.queue(json.dumps(msg, separators=(",", ":"), allow_nan=False))

    def hand_client(self) -> Client | None:
        """Whose pointer is the hand: the participant's view if one is open, else the driver's."""
        return self.participant_client or self.driver

    def _left(self, client: Client) -> None:
        self.clients.discard(client)
        was_hand = client is self.hand_client()
        if client is self.participant_client:
            self.participant_client = None
        if client is self.driver:
            self.driver = None
            self._promote_viewer()
        if client.role is not None and self.runner.running:
            self.runner.event("client_left", {"client": client.client_id, "role": client.role})
        if not was_hand:
            return
        if self.runner.running:
            self.runner.driver_lost()
        else:
            self.feed.forget()

    def _promote_viewer(self) -> None:
        """The driver left: a page that asked to drive and was told it views takes over."""
        for other in sorted(self.clients, key=lambda c: c.client_id):
            if other.role == "viewer" and other.wants_driver:
                other.role, self.driver = "driver", other
                self._reply(other, self.welcome("driver"))
                return

    # -- dispatch -------------------------------------------------------------------------------
    def _dispatch(self, client: Client, msg: dict[str, Any]) -> None:
        kind = msg["type"]
        if client.role is None and kind != "hello":
            raise MessageError("bad_state", "send hello first")
        participant_may = client is self.participant_client and kind in PARTICIPANT_MAY
        if kind in DRIVER_ONLY and client is not self.driver and not participant_may:
            raise MessageError("not_driver", f"only the experimenter's console may send {kind}")
        if kind in ("pointer", "aperture") and client is not self.hand_client():
            return  # the participant's view has the hand; the console's pointer is ignored
        getattr(self, f"_on_{kind}")(client, msg)

    def _on_hello(self, client: Client, msg: dict[str, Any]) -> None:
        if client.role is not None:
            raise MessageError("bad_state", "hello was already said")
        client.role = "viewer"
        was_hand = self.hand_client()
        if msg["role"] == "driver":
            if self.driver is None:
                client.role, self.driver = "driver", client
            else:
                client.wants_driver = True
        elif msg["role"] == "participant":
            if self.participant_client is None:
                client.role, self.participant_client = "participant", client
            else:
                self._reply(client, error_message("busy", "another participant view is open"))
        self._reply(client, self.welcome(client.role))
        screen = self.last_screen_msg
        if screen is not None:
            shown = screen if client.role != "participant" else for_participant(screen)
            if shown is not None:
                client.queue(_encode(shown))
        if was_hand is not None and was_hand is not self.hand_client():
            self.feed.forget()  # the participant view took the hand: its own samples from now
        shown_state = self.last_state
        if client.role == "participant":
            shown_state = for_participant(shown_state) or {}
        client.set_state(_encode(shown_state))
        if self.runner.running:
            self.runner.event("client_connected", {"client": client.client_id, "role": client.role})
            if self.hand_client() is client and was_hand is not client:
                self.runner.driver_back()  # (logged only while the run is paused)

    def _on_ping(self, client: Client, msg: dict[str, Any]) -> None:
        if client is self.hand_client():
            self.feed.heartbeat()
        self._reply(client, {"type": "pong", "t_ms": msg["t_ms"], "server_s": time.time()})

    def _on_pointer(self, client: Client, msg: dict[str, Any]) -> None:
        self.feed.push(msg)

    def _on_start(self, client: Client, msg: dict[str, Any]) -> None:
        if self.runner.running:
            running = self.runner.activity.name if self.runner.activity is not None else "?"
            raise MessageError("bad_state", f"activity {running} is running; stop it first")
        name = msg["activity"]
        cls = activity_class(name)
        given = dict(msg["options"])
        try:
            if "participant" in given:
                self.set_participant(given.pop("participant"))
            options = {**self.protocol.get(name, {}), **self._participant_options(cls), **given}
            run_index = next_run_index(self.session_dir, name)
            activity = cls(options, self._context(run_index))
        except (TeleoplabError, ValueError, TypeError) as exc:
            raise MessageError("bad_message", f"start {name}: {exc}") from None
        self.runner.start(activity, self.session_dir)

    def set_participant(self, participant: object) -> None:
        """Runs from now on are this participant's: their folder ``--out/<ID>/``, their index of
        the balanced design (:mod:`teleoplab.console.participants`)."""
        pid = check_participant_id(participant)
        index = self.participants.index_of(pid)
        if pid != self.participant:
            self.participant, self.session_id = pid, pid
            self.session_dir = self.out_dir / pid
            self.mappings = {"population": self.mappings["population"]}  # not the last one's fit
            self.post({"type": "mappings", "mappings": sorted(self.mappings)})
        self.participant_index = index

    def _participant_options(self, cls: type) -> dict[str, Any]:
        """``subject`` (and the design's ``subject_index``) for the activities that take them."""
        if self.participant is None:
            return {}
        known = getattr(cls, "OPTIONS", ())
        out: dict[str, Any] = {}
        if "subject" in known:
            out["subject"] = self.participant
        if "subject_index" in known:
            out["subject_index"] = self.participant_index
        return out

    def _on_stop(self, client: Client, msg: dict[str, Any]) -> None:
        self._require_running("stop")
        self.runner.stop("operator")

    def _on_clutch(self, client: Client, msg: dict[str, Any]) -> None:
        self._require_running("clutch")
        self.runner.runtime_input("clutch", msg["engaged"])

    def _on_estop(self, client: Client, msg: dict[str, Any]) -> None:
        self._require_running("estop")
        self.runner.runtime_input("estop")

    def _on_resume(self, client: Client, msg: dict[str, Any]) -> None:
        self._require_running("resume")
        if not self.runner.resume():
            raise MessageError("bad_state", "the run is not stopped: there is nothing to resume")

    def _on_answer(self, client: Client, msg: dict[str, Any]) -> None:
        # an answer is logged as an event: a flood of them must not reach the tick's log
        if client.answers.admit(time.monotonic()) != "ok":
            raise MessageError("rate_limited", f"more than {ANSWER_RATE_PER_S} answers/s")
        self._to_activity(msg)

    def _on_aperture(self, client: Client, msg: dict[str, Any]) -> None:
        self._to_activity(msg)

    def _to_activity(self, msg: dict[str, Any]) -> None:
        activity = self.runner.activity
        if activity is None:
            raise MessageError("bad_state", f"no activity is running to take {msg['type']}")
        try:
            activity.handle(msg)
        except (TeleoplabError, ValueError, TypeError) as exc:
            raise MessageError("bad_message", f"{msg['type']}: {exc}") from None
        except Exception as exc:
            traceback.print_exc(file=sys.stderr)
            raise MessageError("activity_failed", f"{type(exc).__name__}: {exc}") from None
        if msg["type"] == "answer":  # the other view's copy of the question goes
            closed = {"type": "screen_closed", "id": msg["screen"]}
            self.broadcast(closed, _encode(closed))

    def _require_running(self, what: str) -> None:
        if not self.runner.running:
            raise MessageError("bad_state", f"no activity is running to {what}")

    # -- what clients are told ------------------------------------------------------------------
    def _context(self, run_index: int) -> ActivityContext:
        return ActivityContext(
            out_dir=self.session_dir,
            files_url=f"/files/{self.session_id}/",
            run_index=run_index,
            mappings=self.mappings,
            scene=self.scene(),
            on_mappings_changed=lambda: self.post(
                {"type": "mappings", "mappings": sorted(self.mappings)}
            ),
        )

    def scene(self) -> dict[str, Any]:
        if self._scene is None:
            self._scene = self._make_scene()
        return self._scene

    def _make_scene(self) -> dict[str, Any]:
        from teleoplab.arm import PR2_RIGHT_ARM
        from teleoplab.arm.workspace import workspace_boundary

        arm = PR2_RIGHT_ARM
        return {
            "frame": "shoulder",
            "arm_links_m": [arm.upper_arm_m, arm.forearm_m],
            "view_m": list(VIEW_M),
            "target_radius_m": TARGET_RADIUS_M,
            "workspace_m": workspace_boundary(arm, 30).round(4).tolist(),
            "pad": self.feed.pad.to_json(),
        }

    def welcome(self, role: str) -> dict[str, Any]:
        from teleoplab import __version__

        activity = self.runner.activity
        if role == "participant":
            return {"type": "welcome", "role": role, "scene": self.scene(),
                    "running": activity.name if activity is not None else None}  # fmt: skip
        return {
            "type": "welcome",
            "role": role,
            "scene": self.scene(),
            "activities": self.activities,
            "mappings": sorted(self.mappings),
            "server_version": __version__,
            "session": self.session_id,
            "participant": self.participant,
            "participant_view": self.participant_client is not None,
            "paused": self.runner.paused,
            "files_url": f"/files/{self.session_id}/",
            "running": activity.name if activity is not None else None,
            "limits": {
                "max_message_bytes": MAX_MESSAGE_BYTES,
                "rate_limit_per_s": RATE_LIMIT_PER_S,
                "max_answer_bytes": MAX_ANSWER_BYTES,
                "answer_rate_per_s": ANSWER_RATE_PER_S,
                "max_samples": MAX_SAMPLES,
            },
        }

    async def shutdown(self) -> None:
        """Stop the running activity with the safe stop (ramped, log closed) and close every
        socket."""
        if self.runner.running:
            self.runner.terminate("server_shutdown")  # the safe stop: ramped, logged
            await asyncio.to_thread(self.runner.join, 10.0)
        for client in list(self.clients):
            await client.ws.close(code=1001, message=b"server shutting down")


def _encode(msg: dict[str, Any]) -> str:
    return json.dumps(msg, separators=(",", ":"), allow_nan=False)


def for_participant(msg: dict[str, Any]) -> dict[str, Any] | None:
    """What the participant's view may be sent of ``msg`` (None: nothing): the task's screens,
    the state without the mapping's name, no mapping lists, no results or log links."""
    kind = msg.get("type")
    if kind == "state":
        return {k: v for k, v in msg.items() if k not in PARTICIPANT_STATE_HIDDEN}
    if kind == "screen":
        return msg if msg.get("kind") in PARTICIPANT_SCREENS else None
    if kind == "activity_ended":
        return {"type": kind, "activity": msg.get("activity"), "reason": msg.get("reason")}
    if kind in ("mappings", "haptics"):
        return None
    return msg


def idle_state() -> dict[str, Any]:
    """The ``state`` before any run: the simulated arm at its home pose, nothing running."""
    import inspect

    from teleoplab.arm import PR2_RIGHT_ARM
    from teleoplab.runtime.backends.sim import SimRobotArm

    arm = PR2_RIGHT_ARM
    home_xy_m = inspect.signature(SimRobotArm).parameters["home_xy_m"].default
    q0, q1 = (float(q) for q in arm.ik(home_xy_m))
    elbow = [arm.upper_arm_m * math.cos(q0), arm.upper_arm_m * math.sin(q0)]
    hand = [
        elbow[0] + arm.forearm_m * math.cos(q0 + q1),
        elbow[1] + arm.forearm_m * math.sin(q0 + q1),
    ]
    return {
        "type": "state",
        "t_s": 0.0,
        "ack_seq": -1,
        "hand_m": None,
        "hand_quat_wxyz": None,
        "robot": {"joints_m": [[0.0, 0.0], elbow, hand], "command_m": hand},
        "safety": {"state": "IDLE", "estop": False, "clutch": False, "dropout": False},
        "activity": None,
        "paused": None,
    }


def _population() -> Any:
    from teleoplab.mapping import population_mapping

    return population_mapping()


__all__ = ["Client", "ConsoleHub", "for_participant"]
