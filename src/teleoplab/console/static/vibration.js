// The vibrotactile signal (gripper mode `vibration` messages: coil force in N at `rate_hz`)
// rendered where the browser offers it:
// - WebAudio, for a voice-coil tactor wired to the headphone jack: each chunk becomes an
//   AudioBuffer at the signal's own rate (WebAudio allows 3 kHz and up; slower signals are
//   upsampled linearly) and is scheduled back to back on the audio clock, so chunks play gaplessly
//   behind a short jitter buffer. Off until the user clicks (browser autoplay rules).
// - Gamepad API rumble: `vibrationActuator.playEffect('dual-rumble')` with the chunk's peak
//   envelope; each effect lasts one chunk (plus a little overlap) and the next one replaces it.

const MIN_BUFFER_RATE_HZ = 3000;
const LEAD_S = 0.06; // jitter buffer ahead of the audio clock
const MAX_AHEAD_S = 0.4; // drop chunks rather than let latency grow past this
const RUMBLE_OVERLAP_MS = 20;

/** Upsample by an integer factor with linear interpolation so the rate reaches 3 kHz. */
export function toBufferRate(samples, rateHz) {
  if (rateHz >= MIN_BUFFER_RATE_HZ) return { data: Float32Array.from(samples), rateHz };
  const k = Math.ceil(MIN_BUFFER_RATE_HZ / rateHz);
  const out = new Float32Array(samples.length * k);
  for (let i = 0; i < samples.length; i += 1) {
    const a = samples[i];
    const b = i + 1 < samples.length ? samples[i + 1] : a;
    for (let j = 0; j < k; j += 1) out[i * k + j] = a + (b - a) * (j / k);
  }
  return { data: out, rateHz: rateHz * k };
}

export class AudioVibration {
  constructor() {
    this.ctx = null;
    this.enabled = false;
    this.nextTime = 0;
    this.buffers = 0;
    this.fullScaleN = 1;
  }

  /** Must run inside a user gesture (click) the first time. */
  async setEnabled(on) {
    this.enabled = on;
    if (on && !this.ctx) this.ctx = new AudioContext();
    if (this.ctx) await (on ? this.ctx.resume() : this.ctx.suspend());
  }

  play(msg) {
    if (!this.enabled || !this.ctx || !Array.isArray(msg.samples) || msg.samples.length === 0) return;
    if (!(msg.rate_hz > 0)) return;
    const scaled = msg.samples.map((f) => Math.max(-1, Math.min(1, f / this.fullScaleN)));
    const { data, rateHz } = toBufferRate(scaled, msg.rate_hz);
    const buffer = this.ctx.createBuffer(1, data.length, rateHz);
    buffer.copyToChannel(data, 0);
    const now = this.ctx.currentTime;
    if (this.nextTime < now + 0.005) this.nextTime = now + LEAD_S; // underrun: rebuild the lead
    if (this.nextTime > now + MAX_AHEAD_S) return;
    const source = this.ctx.createBufferSource();
    source.buffer = buffer;
    source.connect(this.ctx.destination);
    source.start(this.nextTime);
    this.nextTime += buffer.duration;
    this.buffers += 1;
  }

  status() {
    return {
      enabled: this.enabled,
      sample_rate_hz: this.ctx ? this.ctx.sampleRate : null,
      scheduled_s: this.ctx ? Math.max(0, this.nextTime - this.ctx.currentTime) : 0,
      buffers: this.buffers,
    };
  }
}

function rumblePads() {
  const pads = navigator.getGamepads ? Array.from(navigator.getGamepads()) : [];
  return pads.filter((p) => p && p.vibrationActuator);
}

export class GamepadRumble {
  constructor() {
    this.enabled = false;
    this.effects = 0;
    this.fullScaleN = 1;
  }

  padNames() {
    return rumblePads().map((p) => p.id);
  }

  play(msg) {
    if (!this.enabled || !Array.isArray(msg.samples) || !(msg.rate_hz > 0)) return;
    const pads = rumblePads();
    if (pads.length === 0 || msg.samples.length === 0) return;
    const peak = msg.samples.reduce((m, f) => Math.max(m, Math.abs(f)), 0);
    const magnitude = Math.min(1, peak / this.fullScaleN);
    const duration = (1000 * msg.samples.length) / msg.rate_hz + RUMBLE_OVERLAP_MS;
    for (const pad of pads) {
      pad.vibrationActuator.playEffect('dual-rumble', {
        startDelay: 0, duration, weakMagnitude: magnitude, strongMagnitude: magnitude,
      }).catch(() => {});
    }
    this.effects += 1;
  }

  status() {
    return { enabled: this.enabled, gamepads: this.padNames(), effects: this.effects };
  }
}
