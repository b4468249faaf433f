// What the page shows about the link and the robot's safety: connection, role, round trip,
// running activity and its phase, the e-stop / clutch / dropout flags of `state.safety`, the
// server's last error, and whether the gripper panel is shown. DOM writes only on change.

const ERROR_SHOW_MS = 8000;
// What the operator does next in the supervisor's stopped states (runtime/safety.py).
const SAFETY_HINTS = {
  ESTOP: 'E-stopped: press Stop, then start again.',
  STOPPED: 'Stopped after a dropout: press and release Clutch (C) to resume.',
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
    if (this.activityName === null) return 'No activity is running: choose one on the right.';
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
    setText(this.role, role || '–');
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
    for (const [key, node] of Object.entries(this.flags)) setData(node, 'active', safety[key] ? 'true' : 'false');
    setText(this.supervisor, typeof safety.state === 'string' ? safety.state : '–');
    const hint = this.activityName !== null ? SAFETY_HINTS[safety.state] : undefined;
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

  /** "free ended (operator): log" under the activity controls. */
  showEnded(msg, withToken) {
    const text = `${msg.activity || 'activity'} ended (${msg.reason || 'done'})`;
    const nodes = [document.createTextNode(text)];
    if (msg.log_url) {
      const link = document.createElement('a');
      link.href = withToken(msg.log_url);
      link.textContent = 'session log';
      link.setAttribute('download', '');
      nodes.push(document.createTextNode(': '), link);
    }
    this.ended.replaceChildren(...nodes);
    this.ended.dataset.reason = String(msg.reason || '');
    this.ended.hidden = false;
    this.estopHint.hidden = true;
    setText(this.supervisor, '–');
  }

  showError(msg) {
    this.error.hidden = false;
    setData(this.error, 'code', String(msg.code || ''));
    setText(this.error, `Server: ${msg.code || 'error'}: ${msg.message || ''}`);
    clearTimeout(this.errorTimer);
    this.errorTimer = setTimeout(() => { this.error.hidden = true; }, ERROR_SHOW_MS);
  }
}
