// The pointer pad: mouse, pen and touch as the hand tracker. Every coalesced event is kept (the
// device's native rate, not the display's), stamped `performance.timeOrigin + e.timeStamp`
// (the protocol's `t_ms`); the page sends what is pending as one `pointer` message
// (docs/console-protocol.md). Positions are CSS px from the canvas's top-left corner,
// clamped to the canvas (pointer capture keeps delivering outside it). The hand's yaw, its
// turn about the vertical (+z up, counterclockwise seen from above positive, rad in [-pi, pi]),
// is the wheel's (one notch, 5 degrees) or the keys q (counterclockwise) and e (clockwise) on
// the focused view (Shift: 15 degrees); each message carries it as `yaw_rad`.

export const MAX_SAMPLES_PER_MESSAGE = 256;
// `pointerrawupdate` fires as each input arrives (secure contexts: 127.0.0.1 is one);
// `pointermove` is held back to the next animation frame. Either way coalesced events keep
// every sample at the device's native rate; the raw one saves up to a frame of latency.
const MOVE_EVENT = 'onpointerrawupdate' in window ? 'pointerrawupdate' : 'pointermove';
const KEY_STEP = 0.01; // arrow keys move the hand by 1 % of the pad (Shift: 5 %)
const KEY_DIRECTIONS = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] };
export const YAW_STEP_RAD = (5 * Math.PI) / 180; // a wheel notch or a key press (Shift: 3 x)
const KEY_TURNS = { q: 1, Q: 1, e: -1, E: -1 };

function round2(v) {
  return Math.round(v * 100) / 100;
}

export class PointerPad {
  constructor(element) {
    this.element = element;
    this.pending = [];
    this.last = null; // the latest position [x, y] px, for the arrow keys
    this.yawRad = 0; // the hand's turn about the vertical, from the wheel and the q/e keys
    this.onContact = () => {}; // (pointerType, down) for lift-to-clutch
    this.onSamples = () => {}; // new samples are pending
    this.rect = element.getBoundingClientRect();
    this.bind();
  }

  bind() {
    const el = this.element;
    el.style.touchAction = 'none';
    el.addEventListener('pointerdown', (e) => {
      try {
        el.setPointerCapture(e.pointerId);
      } catch {
        // the pointer is already gone (released before this handler ran): nothing to capture
      }
      this.rect = el.getBoundingClientRect();
      this.onContact(e.pointerType, true); // before the sample: it may be sent at once
      this.record([e]);
    });
    el.addEventListener(MOVE_EVENT, (e) => {
      const events = typeof e.getCoalescedEvents === 'function' ? e.getCoalescedEvents() : [];
      this.record(events.length ? events : [e]);
    });
    el.addEventListener('pointerup', (e) => { this.record([e]); this.onContact(e.pointerType, false); });
    el.addEventListener('keydown', (e) => { this.nudge(e); this.turnKey(e); });
    el.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
    el.addEventListener('pointercancel', (e) => { this.record([e]); this.onContact(e.pointerType, false); });
    new ResizeObserver(() => { this.rect = el.getBoundingClientRect(); }).observe(el);
    window.addEventListener('scroll', () => { this.rect = el.getBoundingClientRect(); }, { passive: true });
  }

  /** Keyboard access: with the view focused, arrow keys move the hand from its last position. */
  nudge(e) {
    const dir = KEY_DIRECTIONS[e.key];
    if (!dir) return;
    e.preventDefault();
    const { width, height } = this.rect;
    const step = (e.shiftKey ? 5 : 1) * KEY_STEP * Math.min(width, height);
    const [x, y] = this.last || [width / 2, height / 2];
    const nx = Math.min(width, Math.max(0, x + dir[0] * step));
    const ny = Math.min(height, Math.max(0, y + dir[1] * step));
    this.push(performance.timeOrigin + e.timeStamp, nx, ny, 0);
  }

  /** The wheel turns the hand: a notch away from the person counterclockwise (any delta
   * mode: one event is one step, so a trackpad's many small events turn it smoothly too). */
  wheel(e) {
    if (!e.deltaY) return;
    e.preventDefault(); // the page does not scroll under the view
    this.turn(-Math.sign(e.deltaY) * YAW_STEP_RAD * (e.shiftKey ? 3 : 1), e.timeStamp);
  }

  turnKey(e) {
    const sign = KEY_TURNS[e.key];
    if (!sign || e.ctrlKey || e.metaKey || e.altKey) return;
    e.preventDefault();
    this.turn(sign * YAW_STEP_RAD * (e.shiftKey ? 3 : 1), e.timeStamp);
  }

  /** Turn by `deltaRad`, wrapped to [-pi, pi]; a sample at the last position carries it. */
  turn(deltaRad, timeStamp) {
    const yaw = this.yawRad + deltaRad;
    this.yawRad = Math.atan2(Math.sin(yaw), Math.cos(yaw));
    const { width, height } = this.rect;
    const [x, y] = this.last || [width / 2, height / 2];
    this.push(performance.timeOrigin + timeStamp, x, y, 0);
  }

  push(tMs, x, y, buttons) {
    this.last = [x, y];
    this.pending.push([tMs, round2(x), round2(y), buttons]);
    this.onSamples();
  }

  get hasSamples() {
    return this.pending.length > 0;
  }

  record(events) {
    const { left, top, width, height } = this.rect;
    for (const e of events) {
      const x = Math.min(width, Math.max(0, e.clientX - left));
      const y = Math.min(height, Math.max(0, e.clientY - top));
      this.push(performance.timeOrigin + e.timeStamp, x, y, e.buttons);
    }
  }

  /** The canvas's CSS size `[w, h]` in px, the frame of the samples. */
  sizePx() {
    return [round2(this.rect.width), round2(this.rect.height)];
  }

  /** Take the samples gathered since the last call, in chunks of at most 256. */
  drain() {
    const chunks = [];
    for (let i = 0; i < this.pending.length; i += MAX_SAMPLES_PER_MESSAGE) {
      chunks.push(this.pending.slice(i, i + MAX_SAMPLES_PER_MESSAGE));
    }
    this.pending = [];
    return chunks;
  }
}
