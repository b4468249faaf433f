// Live traces of the haptic renderer's outputs (gripper mode): one small canvas plot per numeric
// field of the `haptics` messages, the last few seconds, y auto-ranged. A field may be a number,
// an array of samples since the previous message, or an array of per-sample arrays (several
// channels, e.g. one per voice coil); samples are spread evenly up to the message's `t_s`.

import { fieldLabel } from './units.js';

const WINDOW_S = 5;
const SKIP_FIELDS = new Set(['type', 't_s', 'rate_hz', 'dt_s', 'seq']);
const COLORS = ['#38bdf8', '#f59e0b', '#a78bfa', '#f472b6', '#34d399', '#fb7185'];

/** Rows of channel values from one field: number -> [[v]], [v..] -> [[v]..], [[a,b]..] as is. */
function rowsOf(value) {
  if (Number.isFinite(value)) return [[value]];
  if (!Array.isArray(value)) return null;
  if (value.every(Number.isFinite)) return value.map((v) => [v]);
  if (value.every((r) => Array.isArray(r) && r.every(Number.isFinite))) return value;
  return null;
}

class TracePlot {
  constructor(container, name) {
    const figure = document.createElement('figure');
    figure.className = 'trace';
    const caption = document.createElement('figcaption');
    caption.textContent = fieldLabel(name);
    this.readout = document.createElement('span');
    this.readout.className = 'readout';
    caption.append(' ', this.readout);
    this.canvas = document.createElement('canvas');
    this.canvas.dataset.testid = `trace-${name}`;
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', `${fieldLabel(name)}, last ${WINDOW_S} s`);
    figure.append(caption, this.canvas);
    container.append(figure);
    this.t = [];
    this.rows = [];
  }

  push(times, rows) {
    for (let i = 0; i < rows.length; i += 1) {
      this.t.push(times[i]);
      this.rows.push(rows[i]);
    }
    const cutoff = times[times.length - 1] - WINDOW_S;
    let drop = 0;
    while (drop < this.t.length && this.t[drop] < cutoff) drop += 1;
    if (drop) {
      this.t.splice(0, drop);
      this.rows.splice(0, drop);
    }
    const last = rows[rows.length - 1];
    this.readout.textContent = last.map((v) => v.toPrecision(3)).join(', ');
  }

  draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (this.canvas.width !== Math.round(w * dpr)) this.canvas.width = Math.round(w * dpr);
    if (this.canvas.height !== Math.round(h * dpr)) this.canvas.height = Math.round(h * dpr);
    const ctx = this.canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = '#0b0f14';
    ctx.fillRect(0, 0, w, h);
    if (this.t.length < 2) return;
    let lo = Infinity;
    let hi = -Infinity;
    for (const r of this.rows) for (const v of r) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (hi - lo < 1e-12) { hi += 0.5; lo -= 0.5; }
    const tEnd = this.t[this.t.length - 1];
    const x = (t) => w * (1 - (tEnd - t) / WINDOW_S);
    const y = (v) => h - 4 - (h - 8) * (v - lo) / (hi - lo);
    ctx.fillStyle = '#7b8794';
    ctx.font = '10px system-ui, sans-serif';
    ctx.fillText(hi.toPrecision(3), 2, 10);
    ctx.fillText(lo.toPrecision(3), 2, h - 2);
    const channels = this.rows[this.rows.length - 1].length;
    for (let c = 0; c < channels; c += 1) {
      ctx.strokeStyle = COLORS[c % COLORS.length];
      ctx.lineWidth = 1.25;
      ctx.beginPath();
      this.t.forEach((t, i) => {
        const v = this.rows[i][c];
        if (v === undefined) return;
        if (i === 0) ctx.moveTo(x(t), y(v)); else ctx.lineTo(x(t), y(v));
      });
      ctx.stroke();
    }
  }
}

export class Traces {
  constructor(container) {
    this.container = container;
    this.plots = new Map();
    this.lastT = null;
  }

  /** Add one `haptics` message's samples to the plots (new fields get a new plot). */
  push(msg) {
    const tEnd = Number.isFinite(msg.t_s) ? msg.t_s : performance.now() / 1000;
    for (const [name, value] of Object.entries(msg)) {
      if (SKIP_FIELDS.has(name)) continue;
      const rows = rowsOf(value);
      if (!rows || rows.length === 0) continue;
      if (!this.plots.has(name)) this.plots.set(name, new TracePlot(this.container, name));
      this.plots.get(name).push(this.sampleTimes(msg, tEnd, rows.length), rows);
    }
    this.lastT = tEnd;
  }

  sampleTimes(msg, tEnd, n) {
    const dt = Number.isFinite(msg.rate_hz) && msg.rate_hz > 0 ? 1 / msg.rate_hz
      : (this.lastT !== null && tEnd > this.lastT ? (tEnd - this.lastT) / n : 0.001);
    return Array.from({ length: n }, (_, i) => tEnd - (n - 1 - i) * dt);
  }

  draw() {
    for (const plot of this.plots.values()) plot.draw();
  }
}
