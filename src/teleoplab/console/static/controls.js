// The operator's controls: start an activity (mapping and hand tracker as `start` options),
// stop, clutch (held: button, or the C key), e-stop (button or Escape anywhere), the gripper's
// aperture (slider and mouse wheel over the view) and the vibration outputs' toggles.

const WHEEL_STEP_PER_PX = 1 / 1000; // one 100 px wheel notch = 10 % aperture
const WHEEL_MODE_PX = [1, 16, 400]; // deltaMode pixel / line / page in px

/** welcome.mappings may be names or {name, label} objects. */
function mappingOption(m) {
  const name = typeof m === 'string' ? m : m.name;
  const label = typeof m === 'string' ? m : (m.label || m.name);
  const option = document.createElement('option');
  option.value = name;
  option.textContent = label;
  return option;
}

const PARTICIPANT_ID = /^[A-Za-z0-9][A-Za-z0-9_-]{0,31}$/; // console/participants.py
const NEEDS_PARTICIPANT = new Set(['calibration', 'targeting']);
const ARM_LENGTH_M = [0.3, 1.2]; // the calibration's accepted range (activities/calibration.py)

/** The start options of `activity`, or `{error, field}` saying what to fix (checked here, so
 * a mistake is said at once and in plain words, not sent to the server). */
export function checkStart(activity, values) {
  const options = {};
  const id = (values.participant || '').trim();
  if (id && !PARTICIPANT_ID.test(id)) {
    return { error: 'The participant ID may have only letters, digits, - and _ (at most 32), such as P07.', field: 'participant-id' };
  }
  if (!id && NEEDS_PARTICIPANT.has(activity)) {
    return { error: 'Enter the participant ID first (such as P07): it names their folder and picks their mapping order.', field: 'participant-id' };
  }
  if (id) options.participant = id;
  if (values.tracker === 'lsl') {
    options.tracker = 'lsl';
    if ((values.lslStream || '').trim()) options.lsl_stream = values.lslStream.trim();
  }
  if (activity === 'free' && values.mapping) options.mapping = values.mapping;
  if (activity === 'calibration' && (values.armLength || '') !== '') {
    const armLength = Number(values.armLength);
    if (!(armLength >= ARM_LENGTH_M[0] && armLength <= ARM_LENGTH_M[1])) {
      return { error: `The arm length must be between ${ARM_LENGTH_M[0]} and ${ARM_LENGTH_M[1]} m (shoulder to hand), or empty.`, field: 'arm-length' };
    }
    options.arm_length_m = armLength;
  }
  return { options };
}

function isTextEntry(target) {
  return target instanceof HTMLInputElement && ['text', 'number', 'search'].includes(target.type);
}

export class Controls {
  constructor($, actions) {
    this.$ = $;
    this.actions = actions;
    this.mapping = $('mapping-select');
    this.tracker = $('tracker-select');
    this.lslStream = $('lsl-stream');
    this.armLength = $('arm-length');
    this.participant = $('participant-id');
    this.paused = false;
    this.starts = Array.from(document.querySelectorAll('[data-testid^="start-"]'));
    this.driver = false;
    this.running = false;
    this.driverOnly = [...this.starts, $('clutch'), this.mapping, this.tracker, this.armLength, this.participant, $('aperture-slider')];
    this.available = null;
    this.clutchHeld = { button: false, key: false, lift: false };
    this.aperture = 1; // 0..1, 1 = fully open (the slider shows it in whole %)
    this.bindActivity();
    this.bindSafety();
    this.bindGripper();
  }

  bindActivity() {
    for (const button of this.starts) {
      const activity = button.dataset.activity;
      button.addEventListener('click', () => {
        const checked = this.startOptions(activity);
        this.showFormError(checked.error, checked.field);
        if (checked.error) return;
        if (this.actions.send({ type: 'start', activity, options: checked.options })) {
          this.actions.started(activity);
          this.$('stop').disabled = false;
          this.$('stop').focus(); // the start buttons are disabled while it runs
        }
      });
    }
    this.$('stop').addEventListener('click', () => this.actions.send({ type: 'stop' }));
    this.$('resume').addEventListener('click', () => this.actions.send({ type: 'resume' }));
    this.tracker.addEventListener('change', () => this.updateLslInput());
  }

  /** Only what the person chose: server defaults stay the server's (docs/console-protocol.md). */
  startOptions(activity) {
    return checkStart(activity, {
      participant: this.participant.value, tracker: this.tracker.value, lslStream: this.lslStream.value,
      mapping: this.mapping.value, armLength: this.armLength.value,
    });
  }

  showFormError(text, field) {
    const node = this.$('form-error');
    node.textContent = text || '';
    node.hidden = !text;
    for (const id of ['participant-id', 'arm-length']) this.$(id).removeAttribute('aria-invalid');
    if (text && field) {
      this.$(field).setAttribute('aria-invalid', 'true');
      this.$(field).focus();
    }
  }

  bindSafety() {
    const clutch = this.$('clutch');
    const hold = (on) => (e) => { if (!clutch.disabled) { e.preventDefault(); this.holdClutch('button', on); } };
    clutch.addEventListener('pointerdown', (e) => { clutch.setPointerCapture(e.pointerId); hold(true)(e); });
    clutch.addEventListener('pointerup', hold(false));
    clutch.addEventListener('pointercancel', hold(false));
    clutch.addEventListener('keydown', (e) => { if ((e.key === ' ' || e.key === 'Enter') && !e.repeat) hold(true)(e); });
    clutch.addEventListener('keyup', (e) => { if (e.key === ' ' || e.key === 'Enter') hold(false)(e); });
    this.$('estop').addEventListener('click', () => this.estop());
    this.$('estop-compact').addEventListener('click', () => this.estop());
    window.addEventListener('keydown', (e) => {
      if (e.key === 'Escape') { e.preventDefault(); this.estop(); }
      const plainC = (e.key === 'c' || e.key === 'C') && !e.ctrlKey && !e.metaKey && !e.altKey; // not Ctrl+C
      if (plainC && !e.repeat && !isTextEntry(e.target) && !clutch.disabled) this.holdClutch('key', true);
    });
    window.addEventListener('keyup', (e) => { if (e.key === 'c' || e.key === 'C') this.holdClutch('key', false); });
    window.addEventListener('blur', () => this.releaseClutch()); // a key released elsewhere never arrives
  }

  /** Lift to clutch is on (touch only: a finger, unlike a hovering pen, is not tracked in the air). */
  liftClutches(pointerType) {
    return pointerType === 'touch' && this.$('lift-clutch').checked;
  }

  estop() {
    this.actions.send({ type: 'estop' });
  }

  holdClutch(source, on) {
    this.clutchHeld[source] = on;
    const engaged = this.clutchHeld.button || this.clutchHeld.key || this.clutchHeld.lift;
    this.$('clutch').setAttribute('aria-pressed', String(engaged));
    this.actions.setClutch(engaged);
  }

  releaseClutch() {
    this.holdClutch('button', false);
    this.holdClutch('key', false);
    this.holdClutch('lift', false);
  }

  bindGripper() {
    const slider = this.$('aperture-slider');
    slider.addEventListener('input', () => this.setAperture(Number(slider.value) / 100));
    this.$('view-canvas').addEventListener('wheel', (e) => {
      if (!this.actions.gripperActive() || slider.disabled) return;
      e.preventDefault();
      const px = e.deltaY * WHEEL_MODE_PX[e.deltaMode || 0];
      this.setAperture(this.aperture - px * WHEEL_STEP_PER_PX); // not the slider's whole percent: a trackpad scrolls a few px at a time
    }, { passive: false });
    this.bindToggle('audio-toggle', 'Audio', (on) => this.actions.setAudio(on));
    this.bindToggle('rumble-toggle', 'Rumble', (on) => this.actions.setRumble(on));
    const fullScale = this.$('audio-full-scale');
    fullScale.addEventListener('change', () => {
      const n = Number(fullScale.value);
      if (n > 0) this.actions.setFullScale(n);
    });
  }

  bindToggle(testid, label, apply) {
    const button = this.$(testid);
    button.addEventListener('click', async () => {
      const on = button.getAttribute('aria-pressed') !== 'true';
      button.setAttribute('aria-pressed', String(on));
      button.textContent = `${label}: ${on ? 'on' : 'off'}`;
      await apply(on);
    });
  }

  setAperture(value) {
    const clamped = Math.max(0, Math.min(1, value));
    this.aperture = clamped;
    const percent = Math.round(clamped * 100);
    this.$('aperture-slider').value = String(percent);
    this.$('aperture-value').textContent = String(percent);
    this.actions.setAperture(clamped);
  }

  /** Fill the mapping choice, keeping the current one if it is still offered. */
  setMappings(list) {
    const previous = this.mapping.value;
    const mappings = Array.isArray(list) ? list : [];
    this.mapping.replaceChildren(...mappings.map(mappingOption));
    if (mappings.some((m) => (typeof m === 'string' ? m : m.name) === previous)) this.mapping.value = previous;
  }

  setWelcome(msg) {
    this.setMappings(msg.mappings);
    this.available = Array.isArray(msg.activities)
      ? new Set(msg.activities.map((a) => (typeof a === 'string' ? a : a.name))) : null;
    const streams = Array.isArray(msg.lsl_streams) ? msg.lsl_streams : [];
    document.getElementById('lsl-streams').replaceChildren(...streams.map((s) => {
      const option = document.createElement('option');
      option.value = typeof s === 'string' ? s : s.name;
      return option;
    }));
  }

  setEnabled(connected, role) {
    this.driver = connected && role === 'driver';
    for (const node of this.driverOnly) node.disabled = !this.driver;
    this.refreshStarts();
    this.$('estop').disabled = !this.driver; // the server takes e-stop from the driver only
    this.$('estop-compact').disabled = !this.driver;
    this.updateLslInput();
  }

  /** A run is going on (or still closing after Stop): no Start until the server says it ended. */
  setRunning(running) {
    this.running = Boolean(running);
    this.refreshStarts();
    this.$('stop').disabled = !this.driver || !this.running; // nothing to stop otherwise
    this.setPaused(this.running && this.paused);
  }

  /** The run is paused (an e-stop, a lost page): Resume is what to do. */
  setPaused(paused) {
    this.paused = Boolean(paused);
    this.$('resume').disabled = !this.driver || !this.paused;
  }

  refreshStarts() {
    for (const button of this.starts) {
      const unavailable = Boolean(this.available && !this.available.has(button.dataset.activity));
      button.disabled = !this.driver || this.running || unavailable;
    }
  }

  updateLslInput() {
    this.lslStream.disabled = this.tracker.disabled || this.tracker.value !== 'lsl';
  }

  setGamepads(names) {
    this.$('gamepad-status').textContent = names.length ? names.join('; ') : 'none (press a button on the pad)';
  }
}
