// The participant's view (/participant): only the task. The overhead view, the instruction of
// the current step in plain words, and the surveys; the server sends this page nothing that
// names a mapping (console/hub.py, for_participant). Its pointer is the hand tracker.

import { Connection, withToken } from './connection.js';
import { PointerPad } from './pointer.js';
import { ScreenHost } from './screens.js';
import { OverheadView } from './view.js';

const $ = (testid) => document.querySelector(`[data-testid="${testid}"]`);
const POINTER_MIN_GAP_MS = 8; // as the console's page (console.js)

/** What the person does now, from the state's activity and phase. */
export function instruction(state, connected, finished = false) {
  if (!connected) return 'Connecting to the experiment… please wait.';
  if ((!state || !state.activity) && finished) return 'Thank you: this part is done. Please wait: the experimenter will start the next part.';
  if (!state || !state.activity) return 'Please wait: the experimenter will start the next part.';
  if (state.paused) return 'The robot is stopped. Please wait: the experimenter will continue in a moment.';
  if (state.waiting_for_hand) return 'Move the pointer over the black view to take control of the robot.';
  const TEXT = {
    calibration: 'Watch the robot\'s hand and copy its movement with your own hand, as if you were the robot.',
    free: 'Move your hand: the robot\'s hand follows.',
    gripper: 'Move your hand to move the robot. Scroll the mouse wheel to open and close the gripper.',
  };
  if (state.activity !== 'targeting') return TEXT[state.activity] || 'Follow the experimenter\'s instructions.';
  const PHASES = {
    targeting: 'Reach for the green disc with the robot\'s hand and hold still there. '
      + 'The disc disappears after a quarter of a second: keep going to where it was.',
    rest: 'Rest. Press Continue when you are ready.',
    switching: 'Hold still: the next part starts in a moment.',
    resuming: 'Hold still: the task goes on in a moment.',
    washout: 'Watch the robot\'s hand and copy its movement with your own hand.',
    tlx: 'Please answer the questions about the part you just did.',
    preference: 'Please say which part you preferred.',
    results: 'Thank you: this part is done.',
    done: 'Thank you: this part is done.',
  };
  return PHASES[state.phase] || 'Please wait.';
}

const hooks = { connected: false, role: null, state: null, screen: null, seq: 0, errors: [], finished: false };
window.teleoplab = hooks;

const view = new OverheadView($('view-canvas'));
const pad = new PointerPad($('view-canvas'));
let connection = null;
const send = (msg) => connection !== null && connection.send(msg);
const screens = new ScreenHost(
  { banner: document.getElementById('banner-slot'), overlay: document.getElementById('overlay-slot') },
  (id, data) => send({ type: 'answer', screen: id, data }),
  withToken,
  (screen) => { hooks.screen = screen; },
);
screens.focusAfter = $('view-canvas');

function setInstruction() {
  const text = instruction(hooks.state, hooks.connected, hooks.finished);
  const node = $('instruction');
  if (node.textContent !== text) node.textContent = text;
}

const HANDLERS = {
  welcome(msg) {
    hooks.role = msg.role;
    hooks.connected = true;
    view.setScene(msg.scene);
    setInstruction();
  },
  state(msg) {
    if (msg.activity) hooks.finished = false;
    hooks.state = msg;
    screens.update(msg);
    setInstruction();
  },
  screen(msg) { screens.show(msg); },
  screen_closed(msg) { if (screens.current && screens.current.id === msg.id) screens.clear(); },
  activity_ended(msg) {
    hooks.finished = msg.reason === 'done';
    if (hooks.state) hooks.state = { ...hooks.state, activity: null, paused: null };
    screens.endActivity();
    setInstruction();
  },
  error(msg) { hooks.errors.push(msg); },
};

let lastSend = -Infinity;
let timer = null;
function flushPointer() {
  if (!pad.hasSamples) return;
  if (!hooks.connected || hooks.role !== 'participant') { pad.drain(); return; }
  const canvasPx = pad.sizePx();
  for (const samples of pad.drain()) {
    hooks.seq += 1;
    send({ type: 'pointer', seq: hooks.seq, canvas_px: canvasPx, yaw_rad: pad.yawRad, samples });
  }
  lastSend = performance.now();
}
pad.onSamples = () => {
  const wait = lastSend + POINTER_MIN_GAP_MS - performance.now();
  if (wait <= 0) flushPointer();
  else if (timer === null) timer = setTimeout(() => { timer = null; flushPointer(); }, wait);
};

let clutch = false;
function setClutch(on) {
  if (on === clutch || !(hooks.state && hooks.state.activity)) return;
  clutch = on;
  send({ type: 'clutch', engaged: on });
}
const estop = () => send({ type: 'estop' });
$('estop').addEventListener('click', estop);
window.addEventListener('keydown', (e) => {
  if (e.key === 'Escape') { e.preventDefault(); estop(); }
  if ((e.key === 'c' || e.key === 'C') && !e.repeat && !e.ctrlKey && !e.metaKey) setClutch(true);
});
window.addEventListener('keyup', (e) => { if (e.key === 'c' || e.key === 'C') setClutch(false); });
window.addEventListener('blur', () => setClutch(false));

let aperture = 1;
$('view-canvas').addEventListener('wheel', (e) => {
  if (!(hooks.state && hooks.state.activity === 'gripper')) return;
  e.preventDefault();
  aperture = Math.max(0, Math.min(1, aperture - e.deltaY / 1000));
  hooks.seq += 1;
  send({ type: 'aperture', seq: hooks.seq, value: aperture });
}, { passive: false });

// A reload or a closed tab stops the robot and pauses the run: ask first while one runs.
window.addEventListener('beforeunload', (e) => {
  if (hooks.state && hooks.state.activity) { e.preventDefault(); e.returnValue = ''; }
});

function frame() {
  flushPointer();
  view.draw(hooks.state, hooks.state && hooks.state.activity ? '' : ' ');
  requestAnimationFrame(frame);
}

connection = new Connection('participant', (msg) => { const h = HANDLERS[msg.type]; if (h) h(msg); }, (s) => {
  if (s !== 'open') { hooks.connected = false; setClutch(false); }
  const node = $('conn-status');
  node.dataset.state = s;
  node.textContent = { connecting: 'connecting…', open: 'connected', closed: 'reconnecting…' }[s] || s;
  setInstruction();
});
connection.connect();
requestAnimationFrame(frame);
