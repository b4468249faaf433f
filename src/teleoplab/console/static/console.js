// The operator console page (docs/console-protocol.md): connects to /ws, draws the server's
// state in the overhead view at the display's rate, sends the pointer's samples once per
// animation frame, and shows the server's screens. It never computes the mapping or the robot.

import { Connection, nowMs, withToken } from './connection.js';
import { Controls } from './controls.js';
import { PointerPad } from './pointer.js';
import { ScreenHost } from './screens.js';
import { Traces } from './traces.js';
import { AudioVibration, GamepadRumble } from './vibration.js';
import { OverheadView } from './view.js';
import { StatusBar } from './status.js';

const RECENT = 100;
const role = new URLSearchParams(location.search).get('role') === 'viewer' ? 'viewer' : 'driver';
const $ = (testid) => document.querySelector(`[data-testid="${testid}"]`);

const STATE_BASE_KEYS = ['type', 't_s', 'ack_seq', 'hand_m', 'robot', 'safety'];

/** The last state without the ended activity's keys (its target is no longer drawn). */
function idleState(state) {
  const idle = Object.fromEntries(STATE_BASE_KEYS.filter((k) => k in state).map((k) => [k, state[k]]));
  return { ...idle, activity: null };
}

// The server may deliver the ended run's last state after `activity_ended` (it queues states
// apart from other messages); such a state would bring the ended activity back on screen.
let endedRun = null;
function isStaleAfterEnd(msg) {
  if (endedRun === null) return false;
  if (msg.activity === endedRun.activity && msg.t_s >= endedRun.t_s) return true;
  endedRun = null; // a state of a new run (its clock starts again)
  return false;
}

function pushRecent(list, value, cap = RECENT) {
  list.push(value);
  if (list.length > cap) list.splice(0, list.length - cap);
}

// The end-to-end tests' window into the page (docs/console-protocol.md, "Page test hooks").
const hooks = {
  connected: false, role: null, welcome: null, state: null, screen: null,
  rtt_ms: [], pointer_rtt_ms: [], seq: 0, samples_sent: 0, frames: 0, errors: [],
  haptics: null, vibration: null, audio: null, rumble: null, aperture: 1, clutch: false,
  ended: null,
};
window.teleoplab = hooks;

const view = new OverheadView($('view-canvas'));
const pad = new PointerPad($('view-canvas'));
const traces = new Traces($('traces'));
const audio = new AudioVibration();
const rumble = new GamepadRumble();
const status = new StatusBar($);
const sentAt = new Map(); // seq -> performance.now() when sent, for pointer_rtt_ms

let connection = null;

function send(msg) {
  return connection !== null && connection.send(msg);
}

function sendWithSeq(msg) {
  if (!hooks.connected || hooks.role !== 'driver') return false;
  hooks.seq += 1;
  if (!send({ ...msg, seq: hooks.seq })) return false;
  sentAt.set(hooks.seq, performance.now());
  if (sentAt.size > 1000) sentAt.delete(sentAt.keys().next().value);
  return true;
}

const screens = new ScreenHost(
  { banner: document.getElementById('banner-slot'), overlay: document.getElementById('overlay-slot') },
  (id, data) => send({ type: 'answer', screen: id, data }),
  withToken,
  (screen) => { hooks.screen = screen; },
);
screens.focusAfter = $('view-canvas');

const controls = new Controls($, {
  send,
  started: (activity) => status.setStarting(activity),
  setAperture: (value) => { hooks.aperture = value; apertureDirty = true; },
  setClutch: (engaged) => {
    if (engaged === hooks.clutch) return;
    if (engaged && !status.activityName) return; // the runtime's clutch exists only in a run
    hooks.clutch = engaged;
    send({ type: 'clutch', engaged });
  },
  setAudio: async (on) => { await audio.setEnabled(on); hooks.audio = audio.status(); },
  setRumble: (on) => { rumble.enabled = on; hooks.rumble = rumble.status(); },
  setFullScale: (n) => { audio.fullScaleN = n; rumble.fullScaleN = n; },
  gripperActive: () => status.gripperShown,
});
let apertureDirty = false;

// Lift to clutch (touch): a finger lifted and put down elsewhere would be a jump of the hand
// (the supervisor rejects jumps and then stops the robot). So lifting engages the clutch, and
// it is released once the runtime has consumed the first sample at the new place (ack_seq), so
// the re-latch uses the new position and the robot does not move (runtime/safety.py, Clutch).
let liftReleaseAfterSeq = null;
pad.onContact = (pointerType, down) => {
  if (!controls.liftClutches(pointerType)) return;
  if (!down) {
    liftReleaseAfterSeq = null;
    controls.holdClutch('lift', true);
  } else if (controls.clutchHeld.lift) {
    liftReleaseAfterSeq = Infinity; // set to the seq of the frame's pointer message
  }
};

function releaseLiftClutch(ackSeq) {
  if (liftReleaseAfterSeq !== null && Number.isInteger(ackSeq) && ackSeq >= liftReleaseAfterSeq) {
    liftReleaseAfterSeq = null;
    controls.holdClutch('lift', false);
  }
}

function ackPointer(ackSeq) {
  if (!Number.isInteger(ackSeq)) return;
  const now = performance.now();
  for (const [seq, t] of sentAt) {
    if (seq > ackSeq) break;
    pushRecent(hooks.pointer_rtt_ms, now - t);
    sentAt.delete(seq);
  }
}

// One handler per server message type (no if/elif chain).
const HANDLERS = {
  welcome(msg) {
    hooks.welcome = msg;
    hooks.role = msg.role;
    hooks.connected = true;
    view.setScene(msg.scene);
    controls.setWelcome(msg);
    status.setRole(msg.role);
    status.setActivity(msg.running);
    controls.setEnabled(true, msg.role);
    controls.paused = Boolean(msg.paused);
    controls.setRunning(Boolean(msg.running));
    if (msg.participant && !$('participant-id').value) $('participant-id').value = msg.participant;
    $('session-id').textContent = msg.session || '–';
    $('participant-view').textContent = msg.participant_view ? 'open' : 'not open';
  },
  state(msg) {
    if (isStaleAfterEnd(msg)) return;
    const startedGripper = msg.activity === 'gripper' && (!hooks.state || hooks.state.activity !== 'gripper');
    if (startedGripper) apertureDirty = true; // the device starts from the slider's aperture
    hooks.state = msg;
    controls.paused = Boolean(msg.paused);
    controls.setRunning(msg.activity != null);
    ackPointer(msg.ack_seq);
    releaseLiftClutch(msg.ack_seq);
    status.setState(msg);
    screens.update(msg);
  },
  activity_ended(msg) {
    hooks.ended = msg;
    endedRun = { activity: msg.activity, t_s: hooks.state ? hooks.state.t_s : -Infinity };
    if (hooks.state) hooks.state = idleState(hooks.state);
    status.setActivity(null);
    controls.setRunning(false);
    status.showEnded(msg, withToken);
    screens.endActivity();
  },
  mappings(msg) {
    controls.setMappings(msg.mappings);
  },
  screen(msg) {
    screens.show(msg);
  },
  screen_closed(msg) { // answered on the other view
    if (screens.current && screens.current.id === msg.id) screens.clear();
  },
  haptics(msg) {
    hooks.haptics = msg;
    traces.push(msg);
    status.sawHaptics();
  },
  vibration(msg) {
    hooks.vibration = msg;
    audio.play(msg);
    rumble.play(msg);
    hooks.audio = audio.status();
    hooks.rumble = rumble.status();
  },
  error(msg) {
    pushRecent(hooks.errors, msg, 50);
    status.setStarting(null);
    status.showError(msg);

  },
  pong(msg) {
    if (!Number.isFinite(msg.t_ms)) return;
    pushRecent(hooks.rtt_ms, nowMs() - msg.t_ms);
    status.setRtt(hooks.rtt_ms);
  },
};

function onStatus(connState) {
  if (connState !== 'open') {
    hooks.connected = false;
    controls.setEnabled(false, hooks.role);
    controls.releaseClutch();
  }
  status.setConnection(connState);
}

// Pointer samples go out as they arrive, at most one message per 8 ms (125/s, above Vicon's
// 120 Hz of 3.2.2 and well under the server's 500 messages/s), and at the latest with the next
// animation frame: waiting for the frame would add up to 16.7 ms to the 10 ms round trip.
const POINTER_MIN_GAP_MS = 8;
let lastPointerSendMs = -Infinity;
let pointerTimer = null;

function flushPointer() {
  if (!pad.hasSamples) return;
  if (!hooks.connected || hooks.role !== 'driver') {
    pad.drain();
    return;
  }
  const canvasPx = pad.sizePx();
  for (const samples of pad.drain()) {
    if (sendWithSeq({ type: 'pointer', canvas_px: canvasPx, yaw_rad: pad.yawRad, samples })) hooks.samples_sent += samples.length;
    if (liftReleaseAfterSeq === Infinity) liftReleaseAfterSeq = hooks.seq;
  }
  lastPointerSendMs = performance.now();
}

pad.onSamples = () => {
  const waitMs = lastPointerSendMs + POINTER_MIN_GAP_MS - performance.now();
  if (waitMs <= 0) flushPointer();
  else if (pointerTimer === null) pointerTimer = setTimeout(() => { pointerTimer = null; flushPointer(); }, waitMs);
};

// Display-rate loop: send what is pending (pointer, aperture), then draw the latest state.
function frame() {
  flushPointer();
  if (apertureDirty && sendWithSeq({ type: 'aperture', value: hooks.aperture })) apertureDirty = false;
  view.draw(hooks.state, status.idleText(hooks.connected));
  if (status.gripperShown) traces.draw();
  hooks.frames += 1;
  requestAnimationFrame(frame);
}

window.addEventListener('gamepadconnected', () => { hooks.rumble = rumble.status(); controls.setGamepads(rumble.padNames()); });
window.addEventListener('gamepaddisconnected', () => { hooks.rumble = rumble.status(); controls.setGamepads(rumble.padNames()); });

// A reload or a closed tab stops the robot and pauses the run (it resumes): ask first.
window.addEventListener('beforeunload', (e) => {
  if (hooks.role === 'driver' && status.activityName) { e.preventDefault(); e.returnValue = ''; }
});

hooks.audio = audio.status();
hooks.rumble = rumble.status();
controls.setEnabled(false, null);
connection = new Connection(role, (msg) => { const h = HANDLERS[msg.type]; if (h) h(msg); }, onStatus);
connection.connect();
requestAnimationFrame(frame);
