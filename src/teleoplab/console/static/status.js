// What the page shows about the link and the robot's safety: connection, role, round trip,
// running activity and its phase, the e-stop / clutch / dropout flags of `state.safety`, the
// server's last error, and whether the gripper panel is shown. DOM writes only on change.

const ERROR_SHOW_MS = 8000;
// What the operator does next in the supervisor's stopped states (runtime/safety.py).
const SAFETY_HINTS = {
  ESTOP: 'E-stopped. Press Resume the run to go on from the current trial, or Stop to end it.',
  STOPPED: 'The robot stopped because the hand was lost: hold and release Clutch (C) to go on.',
};
const WAITING_FOR_HAND = 'Waiting for the hand: move the pointer over the view (or the participant view). No clutch is needed.';

// How a run ended, in plain words (console/runner.py's reasons).
const END_REASONS = {
  operator: 'stopped with the Stop button',
  done: 'finished',
  failed: 'failed (the message above says why)',
  server_shutdown: 'ended because the console server was shut down',
};

// What the experimenter can do about each server error (docs/console-protocol.md, error codes).
const ERROR_ADVICE = {
  bad_state: 'This does not fit what is running now; wait for the run to end or press Stop first.',
  not_driver: 'This page only watches: the console that drives is open elsewhere. Close it, and this page takes over.',
  busy: 'Another page of this kind is open already; close it first.',
  bad_message: 'Check the values entered and try again.',
  rate_limited: 'The page sent too much at once; it goes on by itself.',
  activity_failed: 'The run stopped because of a fault; start it again, and report the message if it repeats.',
  internal_error: 'A fault in the console server; report the message.',
};
const HAPTICS_FRESH_MS = 2000;

function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}

function setData(node, key, value) {
  if (node.dataset[key] !== value) node.dataset[key] = value;
}

/** "Mapping 2 (2 of 3) · set 1 · target 5 of 40 · tracing · 34 %" from the state's activity keys. */
export function progressText(state) {
  const parts = [];
  if (state.mapping_label) {
    const of = Number.isFinite(state.mapping_position) && Number.isFinite(state.mappings)
      ? ` (${state.mapping_position} of ${state.mappings})` : '';
    parts.push(`${state.mapping_label}${of}`);
  }
  if (Number.isFinite(state.set)) parts.push(`set ${state.set}`);
  if (Number.isFinite(state.trial)) {
    parts.push(Number.isFinite(state.targets_per_set) ? `target ${state.trial} of ${state.targets_per_set}` : `target ${state.trial}`);
  }
  if (typeof state.phase === 'string') parts.push(state.phase);
  if (Number.isFinite(state.progress)) parts.push(`${Math.round(100 * state.progress)} %`);
  return parts.join(' · ');
}

function median(values) {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
}

export class StatusBar {
  constructor($) {
    this.conn = $('conn-status');
    this.role = $('role');
    this.rtt = $('rtt');
    this.activity = $('activity');
    this.flags = { estop: $('safety-estop'), clutch: $('safety-clutch'), dropout: $('safety-dropout') };
    this.error = $('error-banner');
    this.supervisor = $('safety-state');
    this.estopHint = $('safety-hint');
    this.ended = $('activity-ended');
    this.progress = $('activity-progress');
    this.gripperPanel = $('gripper-panel');
    this.errorTimer = null;
    this.activityName = null;
    this.hapticsAt = -Infinity;
    this.lastRttUpdate = 0;
    this.starting = null;
  }

  setConnection(state) {
    setData(this.conn, 'state', state);
    setText(this.conn, { connecting: 'connecting…', open: 'connected', closed: 'disconnected, retrying' }[state] || state);
  }

  /** Start was sent: say so until the run's first state (the server builds the arm first). */
  setStarting(name) {
    this.starting = name;
    if (name) setText(this.activity, `${name} (starting…)`);
    else setText(this.activity, this.activityName || 'none');
  }

  /** What the empty view says (nothing is drawn before an activity runs). */
  idleText(connected) {
    if (!connected) return 'Not connected to the console server: retrying…';
    if (this.starting) return `Starting ${this.starting}…`;
    if (this.activityName === null) return 'No activity is running: start one in the controls panel.';
    return '';
  }

  /** Before any state arrives: the activity `welcome` says is running. */
  setActivity(name) {
    this.activityName = name || null;
    if (!this.activityName) setText(this.progress, '');
    setText(this.activity, this.activityName || 'none');
    this.updateGripperPanel();
  }

  setRole(role) {
    setText(this.role, role === 'viewer' ? 'viewer (the console that drives is open elsewhere)' : (role || '–'));
  }

  setRtt(list) {
    const now = performance.now();
    if (now - this.lastRttUpdate < 250 || list.length === 0) return; // readable, not flickering
    this.lastRttUpdate = now;
    setText(this.rtt, median(list.slice(-20)).toFixed(1));
  }

  setState(msg) {
    this.activityName = msg.activity || null;
    if (this.activityName) this.starting = null;
    if (this.activityName && !this.ended.hidden) this.ended.hidden = true;
    setText(this.activity, this.activityName || 'none');
    setData(this.activity, 'phase', typeof msg.phase === 'string' ? msg.phase : '');
    this.activity.title = typeof msg.phase === 'string' ? `phase: ${msg.phase}` : '';
    setText(this.progress, this.activityName ? progressText(msg) : '');
    const safety = msg.safety || {};
    const running = this.activityName !== null; // a past run's e-stop is not a live alarm
    for (const [key, node] of Object.entries(this.flags)) setData(node, 'active', running && safety[key] ? 'true' : 'false');
    setText(this.supervisor, typeof safety.state === 'string' ? safety.state : '–');
    let hint = this.activityName !== null ? SAFETY_HINTS[safety.state] : undefined;
    if (this.activityName !== null && msg.paused) {
      hint = `${msg.paused.cause} Press Resume the run to go on from the current trial, or Stop to end it.`;
    } else if (this.activityName !== null && msg.waiting_for_hand && safety.state !== 'ESTOP') hint = WAITING_FOR_HAND;
    setText(this.estopHint, hint || '');
    if (this.estopHint.hidden === Boolean(hint)) this.estopHint.hidden = !hint;
    this.updateGripperPanel();
  }

  sawHaptics() {
    this.hapticsAt = performance.now();
    this.updateGripperPanel();
  }

  get gripperShown() {
    return this.activityName === 'gripper' || performance.now() - this.hapticsAt < HAPTICS_FRESH_MS;
  }

  updateGripperPanel() {
    const hidden = !this.gripperShown;
    if (this.gripperPanel.hidden !== hidden) this.gripperPanel.hidden = hidden;
  }

  /** "free teleoperation: stopped with the Stop button. Its log, all runs" under the controls. */
  showEnded(msg, withToken) {
    const why = END_REASONS[msg.reason] || String(msg.reason || 'ended');
    const text = `${msg.activity || 'The activity'}: ${why}.`;
    const nodes = [document.createTextNode(text)];
    if (msg.log_url) {
      const link = document.createElement('a');
      link.href = withToken(msg.log_url);
      link.textContent = 'its session log';
      link.setAttribute('download', '');
      const folder = document.createElement('a');
      folder.href = withToken(msg.log_url.replace(/[^/]*$/, ''));
      folder.textContent = 'its folder';
      const all = document.createElement('a');
      all.href = withToken('/sessions');
      all.textContent = 'all sessions and results';
      nodes.push(document.createTextNode(' '), link, document.createTextNode(' · '), folder,
        document.createTextNode(' · '), all);
    }
    for (const node of Object.values(this.flags)) setData(node, 'active', 'false'); // nothing runs
    this.ended.replaceChildren(...nodes);
    this.ended.dataset.reason = String(msg.reason || '');
    this.ended.hidden = false;
    this.estopHint.hidden = true;
    setText(this.supervisor, '–');
  }

  showError(msg) {
    this.error.hidden = false;
    setData(this.error, 'code', String(msg.code || ''));
    const advice = ERROR_ADVICE[msg.code] || '';
    setText(this.error, `${msg.message || 'The server refused this.'} ${advice}`.trim());
    clearTimeout(this.errorTimer);
    this.errorTimer = setTimeout(() => { this.error.hidden = true; }, ERROR_SHOW_MS);
  }
}
