// Server-driven screens (docs/console-protocol.md, "Screen data"): one renderer per `kind`
// builds the screen's DOM; answers go back through `ctx.answer(data)` as `answer` messages with
// the screen's id. The calibration and washout progress are banners above the view (the person
// must see the robot to mimic it); every other screen is a dialog over the view.

import { fieldLabel } from './units.js';

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (key === 'testid') node.dataset.testid = value;
    else if (key === 'text') node.textContent = value;
    else if (key.startsWith('on')) node.addEventListener(key.slice(2), value);
    else if (value !== false && value !== null && value !== undefined) node.setAttribute(key, value === true ? '' : value);
  }
  node.append(...children);
  return node;
}

function formatValue(v) {
  if (typeof v === 'number') return Number.isInteger(v) ? String(v) : v.toPrecision(4);
  if (typeof v === 'boolean') return v ? 'yes' : 'no';
  if (Array.isArray(v)) return v.map(formatValue).join(', ');
  if (v === null || v === undefined) return '–';
  return String(v);
}

// The calibration report's keys (activities/calibration_fit.py, report_summary) in plain words;
// fractions are shown as percentages.
const REPORT_LABELS = {
  model: 'mapping model used',
  heldout_test: 'motion held out to test the fit (number)',
  heldout_error_mm: 'error on the held-out motion (mm)',
  area_scale: 'robot area reached per unit of hand area (×)',
  overall_rotation_deg: 'overall rotation (°)',
  bijective: 'one-to-one (no folds in the mapping)',
  robot_workspace_covered: 'robot workspace reachable (%)',
  human_workspace_used: 'your workspace used (%)',
  kept_s: 'recording kept after trimming (s)',
};
const REPORT_PERCENT = new Set(['robot_workspace_covered', 'human_workspace_used']);

/** A fit report as `[label, value]` rows; nested objects give "error on the held-out motion (mm): affine". */
function reportRows(report, prefix = '') {
  const rows = [];
  for (const [key, value] of Object.entries(report || {})) {
    if (REPORT_SHOWN_APART.has(key) && !prefix) continue;
    const name = prefix ? key : (REPORT_LABELS[key] || fieldLabel(key));
    const label = prefix ? `${prefix}: ${name}` : name;
    if (value && typeof value === 'object' && !Array.isArray(value)) rows.push(...reportRows(value, label));
    else if (REPORT_PERCENT.has(key) && typeof value === 'number') rows.push([label, `${(100 * value).toFixed(1)}`]);
    else rows.push([label, formatValue(value)]);
  }
  return rows;
}

/** Why the model used need not be the one with the smallest held-out error. */
function modelNote(report) {
  const errors = report.heldout_error_mm || {};
  const names = Object.keys(errors).filter((k) => Number.isFinite(errors[k]));
  if (!report.model || names.length < 2) return '';
  const best = names.reduce((a, b) => (errors[b] < errors[a] ? b : a));
  if (best === report.model || !(report.model in errors)) return '';
  return el('p', { class: 'small', testid: 'calibration-model-note', text:
    `The ${report.model} model is used although ${best} has a smaller held-out error `
    + `(${formatValue(errors[best])} vs ${formatValue(errors[report.model])} mm): it is the study's mapping `
    + '(chapter 2), and the verdict above says whether its fit is good enough.' });
}
const REPORT_SHOWN_APART = new Set(['lines', 'verdict', 'go']); // shown as the verdict line

function calibrationProgress(data) {
  const fitting = data.motion === null;
  const index = Number.isFinite(data.index) ? data.index + 1 : '?';
  const repeat = Number.isFinite(data.repeat) ? ` (viewing ${data.repeat + 1})` : '';
  // a trial is one viewing of one motion: 3.3.1's "four to six times [...] twice consecutively, for eight total trials"
  const text = fitting ? 'Calibration: fitting your mapping…'
    : `Calibration: follow the robot's hand. Trial ${index} of ${data.count ?? '?'}: ${data.description || data.motion || ''}${repeat}`;
  const fraction = Math.max(0, Math.min(1, Number(data.fraction) || 0));
  return el('div', { class: 'banner' },
    el('span', { testid: 'calibration-progress-text', text }),
    el('progress', { testid: 'calibration-progress', max: '1', value: String(fraction),
      'aria-label': 'calibration progress' }),
    el('span', { class: 'small', 'data-role': 'percent', text: `${Math.round(100 * fraction)} %` }));
}

/** The mimicking washout after a mapping's sets and surveys (3.3.4): what to do, how far. */
function washoutProgress(data) {
  const count = Number.isFinite(data.count) ? data.count : '?';
  const index = Number.isFinite(data.index) ? data.index + 1 : '?';
  const after = data.mapping_label ? ` after ${data.mapping_label}` : '';
  const text = `Washout${after}: follow the robot's hand with yours, as closely as possible using only comfortable and natural movements. Segment ${index} of ${count}; the targeting goes on by itself afterwards.`;
  const fraction = Math.max(0, Math.min(1, Number(data.fraction) || 0));
  return el('div', { class: 'banner' },
    el('span', { testid: 'washout-progress-text', text }),
    data.note ? el('span', { testid: 'washout-note', class: 'verdict bad', role: 'alert', text: data.note }) : '',
    el('progress', { testid: 'washout-progress', max: '1', value: String(fraction),
      'aria-label': 'washout progress' }),
    el('span', { class: 'small', 'data-role': 'percent', text: `${Math.round(100 * fraction)} %` }));
}

/** While a progress banner shows, the state's `progress` (0..1) moves its bar. */
function updateProgressBar(root, state) {
  if (!Number.isFinite(state.progress)) return;
  const bar = root.querySelector('progress');
  const fraction = Math.max(0, Math.min(1, state.progress));
  if (bar && Number(bar.value) !== fraction) {
    bar.value = fraction;
    root.querySelector('[data-role="percent"]').textContent = `${Math.round(100 * fraction)} %`;
  }
}

function choiceButtons(choices, ctx) {
  return el('div', { class: 'buttons actions' }, ...choices.map((choice) => el('button', {
    type: 'button', testid: `choice-${choice}`, onclick: () => ctx.answer({ choice }),
    text: choice === 'keep' ? 'Keep this mapping' : choice === 'redo' ? 'Redo calibration' : choice,
  })));
}

function calibrationResult(data, ctx) {
  const report = data.report || {};
  const rows = reportRows(report).map(([k, v]) => el('tr', {}, el('th', { scope: 'row', text: k }), el('td', { text: v })));
  const verdict = report.verdict ? el('p', { testid: 'calibration-verdict', class: report.go === false ? 'verdict bad' : 'verdict', text: report.verdict }) : '';
  const printed = Array.isArray(report.lines) ? el('details', {}, el('summary', { text: 'Printed report' }),
    el('pre', { class: 'printed', text: report.lines.join('\n') })) : '';
  return el('div', {},
    el('h2', { text: 'Calibration result' }),
    data.error ? el('p', { testid: 'calibration-error', class: 'verdict bad', role: 'alert', text: `The fit failed: ${data.error}` }) : '',
    data.figure_url ? el('img', { testid: 'calibration-figure', src: ctx.withToken(data.figure_url),
      alt: 'Your workspace warped by the fitted mapping' }) : '',
    verdict,
    modelNote(report),
    rows.length ? el('table', { testid: 'calibration-report', class: 'report' },
      el('caption', { text: 'Fit report' }), el('tbody', {}, ...rows)) : '',
    printed,
    data.report_url ? el('p', { class: 'small' }, el('a', { href: ctx.withToken(data.report_url), target: '_blank', rel: 'noopener', text: 'full report (JSON)' })) : '',
    choiceButtons(data.choices || ['keep', 'redo'], ctx));
}

function rest(data, ctx) {
  const seconds = Math.max(0, Number(data.seconds) || 0);
  const deadline = performance.now() + 1000 * seconds;
  const countdown = el('span', { testid: 'rest-countdown', text: String(Math.ceil(seconds)) });
  const button = el('button', { type: 'button', testid: 'rest-continue', disabled: seconds > 0,
    onclick: () => ctx.answer({ continue: true }), text: 'Continue' });
  const tick = () => {
    const left = Math.max(0, (deadline - performance.now()) / 1000);
    countdown.textContent = String(Math.ceil(left));
    if (left <= 0) button.disabled = false;
    else if (countdown.isConnected) setTimeout(tick, 200);
  };
  setTimeout(tick, 0);
  return el('div', {},
    el('h2', { text: 'Rest' }),
    Number.isFinite(data.set) ? el('p', { text: `Set ${data.set}${Number.isFinite(data.n_sets) ? ` of ${data.n_sets}` : ''} is done.` }) : '',
    el('p', {}, 'Rest for as long as you like. Time left (s): ', countdown),
    el('div', { class: 'buttons actions' }, button));
}

function tlx(data, ctx) {
  const ratings = {};
  const submit = el('button', { type: 'button', testid: 'tlx-submit', disabled: true,
    onclick: () => ctx.answer({ ratings: { ...ratings } }), text: 'Submit ratings' });
  const scales = data.scales || [];
  const items = scales.map((s) => {
    const id = `tlx-${s.name}`;
    const output = el('output', { testid: `${id}-value`, for: id, text: 'not rated' });
    const input = el('input', { id, testid: id, type: 'range', min: '0', max: '100', step: '5',
      value: '50', 'aria-describedby': `${id}-desc`, class: 'unrated', 'aria-valuetext': 'not rated',
      oninput: (e) => {
        e.target.classList.remove('unrated');
        e.target.removeAttribute('aria-valuetext');
        ratings[s.name] = Number(e.target.value);
        output.textContent = e.target.value;
        submit.disabled = scales.some((x) => !(x.name in ratings));
      } });
    return el('div', { class: 'tlx-item' },
      el('label', { for: id }, el('strong', { text: s.title || s.name }), ' (0–100): ', output),
      el('p', { id: `${id}-desc`, class: 'small', text: s.description || '' }),
      input,
      el('div', { class: 'ends', 'aria-hidden': 'true' }, el('span', { text: s.low || '' }), el('span', { text: s.high || '' })));
  });
  return el('div', {},
    el('h2', {}, 'Workload (NASA-TLX): ', el('span', { testid: 'tlx-mapping', text: data.mapping_label || '' })),
    el('p', { class: 'small', text: 'Rate the task you just did on each scale (move every slider).' }),
    ...items, el('div', { class: 'buttons actions' }, submit));
}

function preference(data, ctx) {
  const labels = data.labels || [];
  const submit = el('button', { type: 'button', testid: 'preference-submit', disabled: true, text: 'Submit' });
  const options = labels.map((label, i) => el('label', { class: 'option' },
    el('input', { type: 'radio', name: 'preference', value: label, testid: `preference-option-${i}`,
      onchange: () => { submit.disabled = false; } }), ` ${label}`));
  submit.addEventListener('click', () => {
    const picked = options.map((o) => o.querySelector('input')).find((i) => i.checked);
    if (picked) ctx.answer({ choice: picked.value });
  });
  return el('div', {},
    el('h2', { text: 'Which motion mapping did you prefer?' }),
    el('fieldset', {}, el('legend', { text: 'Mappings, in the order you used them' }), ...options),
    el('div', { class: 'buttons actions' }, submit));
}

// The results page opens in its own tab: the server forbids framing (X-Frame-Options: DENY),
// so its figures are shown here as images, each with the sentence that says what it found.
function results(data, ctx) {
  const url = ctx.withToken(data.url);
  const figures = Array.isArray(data.figures) ? data.figures : [];
  return el('div', { class: 'results' },
    el('h2', { text: 'Your results' }),
    el('p', {}, el('a', { testid: 'results-link', href: url, target: '_blank', rel: 'noopener', text: 'Open the full results page (new tab)' })),
    figures.length ? el('div', { testid: 'results-figures', class: 'figures' }, ...figures.map((f) => el('figure', {},
      el('a', { href: ctx.withToken(f.url), target: '_blank', rel: 'noopener' },
        el('img', { src: ctx.withToken(f.url), alt: f.sentence || 'results figure' })),
      el('figcaption', { text: f.sentence || '' })))) : '',
    el('div', { class: 'buttons actions' }, el('button', { type: 'button', testid: 'screen-close', onclick: ctx.close, text: 'Close' })));
}

function message(data, ctx) {
  return el('div', {},
    el('p', { testid: 'message-text', class: 'message', text: data.text ?? '' }),
    el('div', { class: 'buttons actions' }, el('button', { type: 'button', testid: 'screen-close', onclick: ctx.close, text: 'OK' })));
}

/** kind -> live update from each `state` while that screen shows */
const UPDATERS = { calibration_progress: updateProgressBar, washout_progress: updateProgressBar };

/** kind -> [renderer, placement] */
export const SCREENS = {
  calibration_progress: [calibrationProgress, 'banner'],
  calibration_result: [calibrationResult, 'overlay'],
  washout_progress: [washoutProgress, 'banner'],
  rest: [rest, 'overlay'],
  tlx: [tlx, 'overlay'],
  preference: [preference, 'overlay'],
  results: [results, 'overlay'],
  message: [message, 'overlay'],
};

const STAY_AFTER_END = new Set(['results', 'message']);

export class ScreenHost {
  /**
   * @param {{banner: HTMLElement, overlay: HTMLElement}} slots where screens go
   * @param {(id: string, data: object) => void} onAnswer sends an `answer`
   * @param {(url: string) => string} withToken adds the page's token to a link
   * @param {(screen: object|null) => void} onChange the current screen changed
   */
  constructor(slots, onAnswer, withToken, onChange) {
    this.slots = slots;
    this.onAnswer = onAnswer;
    this.withToken = withToken;
    this.onChange = onChange;
    this.current = null;
    this.root = null;
    this.focusAfter = null; // where focus goes when a dialog closes
  }

  show(screen) {
    this.clear();
    const entry = screen && SCREENS[screen.kind];
    if (!entry) {
      if (screen && screen.kind && screen.kind !== 'none') console.warn('console: unknown screen kind', screen.kind);
      return;
    }
    const [render, placement] = entry;
    const ctx = {
      answer: (data) => { this.onAnswer(screen.id, data); this.clear(); },
      close: () => this.clear(),
      withToken: this.withToken,
    };
    const body = render(screen.data || {}, ctx);
    const root = el('section', { testid: `screen-${screen.kind}`, class: `screen ${placement}-screen`,
      'data-screen-id': screen.id, 'aria-live': placement === 'banner' ? 'polite' : null,
      role: placement === 'overlay' ? 'dialog' : 'status', 'aria-label': screen.kind.replaceAll('_', ' ') }, body);
    this.slots[placement].replaceChildren(root);
    this.root = root;
    this.current = screen;
    this.onChange(screen);
    if (placement === 'overlay') {
      const first = root.querySelector('button:not([disabled]), input, a, select');
      if (first) first.focus();
    }
  }

  /** Let the current screen follow the live state (e.g. the calibration's progress). */
  update(state) {
    const update = this.current && UPDATERS[this.current.kind];
    if (update && this.root) update(this.root, state);
  }

  /** The activity ended: its banner and any question it asked go (no one would take the
   * answer: keep/redo, a rest, a survey); what it tells (the results, a message) stays. */
  endActivity() {
    if (this.current && !STAY_AFTER_END.has(this.current.kind)) this.clear();
  }

  clear() {
    const hadFocus = this.slots.overlay.contains(document.activeElement);
    this.root = null;
    if (hadFocus && this.focusAfter) this.focusAfter.focus(); // keyboard users land on the view
    this.slots.banner.replaceChildren();
    this.slots.overlay.replaceChildren();
    if (this.current !== null) {
      this.current = null;
      this.onChange(null);
    }
  }
}
