// What the page shows about the link and the robot's safety: connection, role, round trip,
// running activity and its phase, the e-stop / clutch / dropout flags of `state.safety`, the
// server's last error, and whether the gripper panel is shown. DOM writes only on change.

const ERROR_SHOW_MS = 8000;
const HAPTICS_FRESH_MS = 2000;

function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}

function setData(node, key, value) {
  if (node.dataset[key] !== value) node.dataset[key] = value;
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
    this.gripperPanel = $('gripper-panel');
    this.errorTimer = null;
    this.activityName = null;
    this.hapticsAt = -Infinity;
    this.lastRttUpdate = 0;
  }

  setConnection(state) {
    setData(this.conn, 'state', state);
    setText(this.conn, { connecting: 'connecting…', open: 'connected', closed: 'disconnected, retrying' }[state] || state);
  }

  /** Before any state arrives: the activity `welcome` says is running. */
  setActivity(name) {
    this.activityName = name || null;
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
    setText(this.activity, this.activityName || 'none');
    setData(this.activity, 'phase', typeof msg.phase === 'string' ? msg.phase : '');
    this.activity.title = typeof msg.phase === 'string' ? `phase: ${msg.phase}` : '';
    const safety = msg.safety || {};
    for (const [key, node] of Object.entries(this.flags)) setData(node, 'active', safety[key] ? 'true' : 'false');
    setText(this.supervisor, typeof safety.state === 'string' ? safety.state : '–');
    const estopped = Boolean(safety.estop) && this.activityName !== null;
    if (this.estopHint.hidden === estopped) this.estopHint.hidden = !estopped;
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

  showError(msg) {
    this.error.hidden = false;
    setData(this.error, 'code', String(msg.code || ''));
    setText(this.error, `Server: ${msg.code || 'error'}: ${msg.message || ''}`);
    clearTimeout(this.errorTimer);
    this.errorTimer = setTimeout(() => { this.error.hidden = true; }, ERROR_SHOW_MS);
  }
}
