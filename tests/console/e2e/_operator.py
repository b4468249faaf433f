"""A synthetic person at the console page: sees what the page shows, moves the real pointer.

Everything goes through the browser as a person's input would: `page.mouse.move` (trusted
pointer events over the view canvas, several steps per move so the page sees a stroke) and
clicks on the page's controls (docs/console-protocol.md, "Page test hooks"). What the person
"sees" is read from `window.teleoplab` (the state and screen the page draws). The person
never uses the server's mapping: to calibrate it mimics the robot hand at a smaller size
(as people do, 2.2), and to reach a target it holds its hand still until the target's
flash is over (3.3.2), then corrects by what it sees, like the reaching operator of 3.3 (a
visual feedback loop with a Jacobian it learns from its own moves). After using one of the
page's controls it puts the pointer back where its hand was, as a pen is set back down.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

# The person's own similarity to the robot while mimicking: hand = MIMIC_SCALE * robot hand
# (shoulder frames). Chosen so the chapter 3 motions fit in the console's default pad.
MIMIC_SCALE = 0.72
# A small rotation so the fitted mapping is not the identity of any mapping the server has.
MIMIC_ROTATION_RAD = 0.05
# A person's visual update rate while following (~30 Hz; a look and a move take a frame each,
# as CDP input waits for one). Slower than the display keeps the test's own CPU use small.
LOOP_PERIOD_S = 1 / 30
# A hand is never perfectly still: physiological tremor of about a millimetre (also what keeps
# a browser's pointer events coming while the robot waits, as a real hand on a pad does).
TREMOR_M = 0.001
MAX_REACH_STEP_M = 0.04
# 3.3.2: the target shows for 0.25 s and "once the target disappeared from the screen, the
# subject moved"; a person starts a visual reaction time after that cue (simple reaction time
# to vision about 180-200 ms, commonly cited) ...
VISUAL_REACTION_S = 0.2
# ... and only with the hand settled: still this long since its last move (3.3.2: the hand is
# held still between targets; 3.4.1 cuts the reach where the hand's speed rises above δ, so
# each trial must open with the hand still).
SETTLED_S = 0.3

ACKED_JS = "() => { const t = window.teleoplab; return t.state && t.state.ack_seq >= t.seq; }"
# the page no longer draws this target (its 0.25 s are over, or the run ended)
TARGET_GONE_JS = """t => { const s = window.teleoplab.state;
  return !s || !s.target_m || s.target_m[0] !== t[0] || s.target_m[1] !== t[1]; }"""
SNAPSHOT_JS = """() => {
  const t = window.teleoplab || {};
  return {state: t.state || null, screen: t.screen || null, connected: !!t.connected,
          errors: t.errors || [], welcome: t.welcome || null};
}"""


@dataclass
class Snapshot:
    state: dict[str, Any] | None
    screen: dict[str, Any] | None
    connected: bool
    errors: list[dict[str, Any]]

    @property
    def kind(self) -> str | None:
        return None if self.screen is None else self.screen.get("kind")

    def robot_hand_m(self) -> np.ndarray | None:
        if not self.state or not self.state.get("robot"):
            return None
        return np.asarray(self.state["robot"]["joints_m"][-1], dtype=float)

    def command_m(self) -> np.ndarray | None:
        if not self.state or not self.state.get("robot"):
            return None
        return np.asarray(self.state["robot"]["command_m"], dtype=float)


class PadGeometry:
    """The page's pointer pad as the protocol states it (scene.pad: region_m, contain, y up).

    The inverse of the server's PointerPad.to_m, written from the contract, so a person can
    put the hand where they want it; the server alone turns pixels into metres.
    """

    def __init__(self, pad: dict[str, Any], box: dict[str, float]) -> None:
        self.x0, self.x1, self.y0, self.y1 = (float(v) for v in pad["region_m"])
        self.box = box
        w, h = box["width"], box["height"]
        self.scale_px_per_m = min(w / (self.x1 - self.x0), h / (self.y1 - self.y0))

    def to_page_px(self, hand_m: np.ndarray) -> tuple[float, float]:
        w, h = self.box["width"], self.box["height"]
        x_px = 0.5 * w + (hand_m[0] - 0.5 * (self.x0 + self.x1)) * self.scale_px_per_m
        y_px = 0.5 * h - (hand_m[1] - 0.5 * (self.y0 + self.y1)) * self.scale_px_per_m
        return (self.box["x"] + x_px, self.box["y"] + y_px)

    def clip(self, hand_m: np.ndarray) -> np.ndarray:
        """Keep the hand inside the pad (a person stays on the tablet)."""
        return np.array(
            [np.clip(hand_m[0], self.x0, self.x1), np.clip(hand_m[1], self.y0, self.y1)]
        )


class SyntheticPerson:
    def __init__(self, page: Any) -> None:
        self.page = page
        page.wait_for_function("() => window.teleoplab && window.teleoplab.connected === true")
        welcome = page.evaluate("() => window.teleoplab.welcome")
        self.scene = welcome["scene"]
        box = page.get_by_test_id("view-canvas").bounding_box()
        assert box and box["width"] > 100 and box["height"] > 100, f"view canvas too small: {box}"
        self.pad = PadGeometry(self.scene["pad"], box)
        self.hand_m = np.array(
            [0.5 * (self.pad.x0 + self.pad.x1), 0.5 * (self.pad.y0 + self.pad.y1)]
        )
        self.moves = 0
        self.last_move_s = -np.inf  # time.monotonic() of the hand's last move
        self.rng = np.random.default_rng(8)
        self.clutches = 0
        self.resumes = 0  # Resume pressed after an e-stop paused the targeting run
        self.regrips = 0
        self._last_clutch_s = -np.inf

    # -- seeing and acting ------------------------------------------------------------------
    def look(self) -> Snapshot:
        snap = self.page.evaluate(SNAPSHOT_JS)
        return Snapshot(snap["state"], snap["screen"], snap["connected"], snap["errors"])

    def look_acked(self, timeout_s: float = 0.3) -> Snapshot:
        """What the page shows once the server has consumed the last move (ack_seq)."""
        with contextlib.suppress(PlaywrightTimeoutError):
            self.page.wait_for_function(ACKED_JS, timeout=timeout_s * 1000)
        return self.look()

    def move_hand(self, hand_m: np.ndarray, steps: int = 2) -> None:
        self.hand_m = self.pad.clip(np.asarray(hand_m, dtype=float))
        x, y = self.pad.to_page_px(self.hand_m)
        self.page.mouse.move(x, y, steps=steps)
        self.moves += 1
        self.last_move_s = time.monotonic()

    def put_hand_back(self) -> None:
        """After using a control, the pointer goes back down where the hand was, at once (a
        pen or finger set back on its spot): one event at the same position, so the hand
        does not jump. (Dragged back from the button, the pad would see the hand leap there
        and stroke back: a mapped jump the supervisor rejects, and no still hand at the
        start of the next trial, which 3.4.1 needs.)"""
        x, y = self.pad.to_page_px(self.hand_m)
        self.page.mouse.move(x, y, steps=1)

    def run_over(self, snap: Snapshot) -> bool:
        """The page shows the run ended (nothing running) or the robot e-stopped."""
        state = snap.state or {}
        return state.get("activity") is None or bool((state.get("safety") or {}).get("estop"))

    def wait_until_driver(self) -> None:
        self.page.wait_for_function(
            "() => window.teleoplab && window.teleoplab.connected && window.teleoplab.role"
        )
        assert self.page.evaluate("() => window.teleoplab.role") == "driver"

    def regrip(self) -> None:
        """Hold the clutch (C) while the hand goes halfway back to the pad's centre, let go:
        the robot holds meanwhile and the mapping's origin is re-latched on release."""
        centre = np.array([0.5 * (self.pad.x0 + self.pad.x1), 0.5 * (self.pad.y0 + self.pad.y1)])
        self.regrips += 1
        self.page.keyboard.down("c")
        self.look_acked()
        self.move_hand(0.5 * (self.hand_m + centre), steps=4)
        self.look_acked()
        self.page.keyboard.up("c")
        self.page.wait_for_timeout(50)

    def follow_safety_hint(self, snap: Snapshot) -> bool:
        """The supervisor STOPPED the robot after a dropout (the pointer went silent, e.g. a
        starved machine): as the page says, clutch (hold C, let go) to resume. True if the
        person clutched."""
        state = snap.state or {}
        safety = state.get("safety") or {}
        now = time.monotonic()
        if now - self._last_clutch_s <= 0.5:
            return False
        if state.get("paused") and state.get("activity") == "targeting":  # as the page says
            self._last_clutch_s = now
            self.resumes += 1
            self.click("resume")
            return True
        if safety.get("state") != "STOPPED" or state.get("paused") or state.get("waiting_for_hand"):
            return False
        self._last_clutch_s = now
        self.clutches += 1
        self.page.keyboard.down("c")
        self.page.wait_for_timeout(60)
        self.page.keyboard.up("c")
        return True

    def click(self, test_id: str) -> None:
        self.press(self.page.get_by_test_id(test_id))

    def press(self, control: Any, *, check: bool = False) -> None:
        """Click (or check) one of the page's controls, then put the hand back on the pad."""
        if check:
            control.check()
        else:
            control.click()
        self.put_hand_back()

    def wait_screen(self, kind: str, timeout_s: float = 20.0) -> dict[str, Any]:
        self.page.wait_for_function(
            "k => window.teleoplab.screen && window.teleoplab.screen.kind === k",
            arg=kind,
            timeout=timeout_s * 1000,
        )
        return self.page.evaluate("() => window.teleoplab.screen")

    # -- calibration: mimic the robot hand ---------------------------------------------------
    def mimic_hand_for(self, robot_hand_m: np.ndarray) -> np.ndarray:
        c, s = np.cos(MIMIC_ROTATION_RAD), np.sin(MIMIC_ROTATION_RAD)
        tremor = self.rng.normal(0.0, TREMOR_M, 2)
        return MIMIC_SCALE * np.array([[c, -s], [s, c]]) @ robot_hand_m + tremor

    def mimic_until(self, done: Callable[[Snapshot], bool], timeout_s: float) -> Snapshot:
        """Follow the robot hand (at the person's size) until `done(what the page shows)`."""
        deadline = time.monotonic() + timeout_s
        while (now := time.monotonic()) < deadline:
            snap = self.look()
            if done(snap):
                return snap
            self.follow_safety_hint(snap)
            robot = snap.robot_hand_m()
            if robot is not None:
                self.move_hand(self.mimic_hand_for(robot), steps=1)  # following: one event a look
            time.sleep(max(0.0, now + LOOP_PERIOD_S - time.monotonic()))
        raise AssertionError(f"mimicry for {timeout_s} s did not end: the page shows {self.look()}")

    # -- targeting: reach by what the robot does ----------------------------------------------
    def wait_to_reach(self, target_m: np.ndarray, timeout_s: float = 2.0) -> None:
        """Hold the hand still until the reach may start, as in 3.3.2: the page has stopped
        showing the target (its 0.25 s flash), a visual reaction time has passed since, and
        the hand has been still for SETTLED_S. Tied to what the page shows, not to a fixed
        delay: a late page shows the cue late, so the hand waits longer, never shorter."""
        with contextlib.suppress(PlaywrightTimeoutError):
            self.page.wait_for_function(
                TARGET_GONE_JS, arg=[float(v) for v in target_m], timeout=timeout_s * 1000,
                polling=10,
            )  # fmt: skip
        start_s = max(time.monotonic() + VISUAL_REACTION_S, self.last_move_s + SETTLED_S)
        time.sleep(max(0.0, start_s - time.monotonic()))

    def reach(self, target_m: np.ndarray, radius_m: float, timeout_s: float = 4.0) -> bool:
        """Move the robot hand onto `target_m` by visual feedback, then hold still.

        The robot's command (the mapping's output, seen at once) is the visual cue; the person
        learns the local hand->robot Jacobian from its own moves (Broyden's update) and steps
        toward the target with it, as a person corrects sub-movements (3.3, Meyer et al. 1988).
        """
        jac = np.eye(2) * 1.4  # first guess: robot moves a bit more than the hand
        snap = self.look()
        if self.follow_safety_hint(snap):  # the robot stopped meanwhile: resume it first
            snap = self.look_acked()
        robot = snap.command_m()
        deadline = time.monotonic() + timeout_s
        while robot is not None and time.monotonic() < deadline and not self.run_over(snap):
            error = target_m - robot
            if np.linalg.norm(error) < 0.3 * radius_m:
                return True
            if abs(np.linalg.det(jac)) < 0.05:  # a bad estimate (a jerky look): start again
                jac = np.eye(2) * 1.4
            step = np.linalg.solve(jac, error)
            # at most 4 cm of hand a move, drawn as a stroke of 1 cm events: a hand moves
            # smoothly, and the supervisor rejects a mapped jump of over 10 cm as a glitch
            step *= min(1.0, MAX_REACH_STEP_M / max(np.linalg.norm(step), 1e-9))
            wanted = self.hand_m + 0.8 * step
            if np.linalg.norm(wanted - self.pad.clip(wanted)) > 0.002:
                # at the pad's edge: lift and re-grip (clutch), as with a mouse at the mat's
                self.regrip()
                snap = self.look_acked()
                robot = snap.command_m()
                continue
            before_hand, before_robot = self.hand_m.copy(), robot
            self.move_hand(wanted, steps=4)
            snap = self.look_acked()
            self.follow_safety_hint(snap)
            robot = snap.command_m()
            if robot is None:
                break
            dh, dr = self.hand_m - before_hand, robot - before_robot
            if np.linalg.norm(dh) > 2e-3:  # learn only from moves well above the tremor
                jac += np.outer(dr - jac @ dh, dh) / (dh @ dh)
        return False
