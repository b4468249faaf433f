// The pointer pad: mouse, pen and touch as the hand tracker. Every coalesced event is kept (the
// device's native rate, not the display's), stamped `performance.timeOrigin + e.timeStamp`
// (the protocol's `t_ms`), and the samples of one animation frame go out as one `pointer`
// message (docs/console-protocol.md). Positions are CSS px from the canvas's top-left corner,
// clamped to the canvas (pointer capture keeps delivering outside it).

export const MAX_SAMPLES_PER_MESSAGE = 256;

function round2(v) {
  return Math.round(v * 100) / 100;
}

export class PointerPad {
  constructor(element) {
    this.element = element;
    this.pending = [];
    this.rect = element.getBoundingClientRect();
    this.bind();
  }

  bind() {
    const el = this.element;
    el.style.touchAction = 'none';
    el.addEventListener('pointerdown', (e) => {
      el.setPointerCapture(e.pointerId);
      this.rect = el.getBoundingClientRect();
      this.record([e]);
    });
    el.addEventListener('pointermove', (e) => {
      const events = typeof e.getCoalescedEvents === 'function' ? e.getCoalescedEvents() : [];
      this.record(events.length ? events : [e]);
    });
    el.addEventListener('pointerup', (e) => this.record([e]));
    el.addEventListener('pointercancel', (e) => this.record([e]));
    new ResizeObserver(() => { this.rect = el.getBoundingClientRect(); }).observe(el);
    window.addEventListener('scroll', () => { this.rect = el.getBoundingClientRect(); }, { passive: true });
  }

  record(events) {
    const { left, top, width, height } = this.rect;
    for (const e of events) {
      const x = Math.min(width, Math.max(0, e.clientX - left));
      const y = Math.min(height, Math.max(0, e.clientY - top));
      this.pending.push([performance.timeOrigin + e.timeStamp, round2(x), round2(y), e.buttons]);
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
