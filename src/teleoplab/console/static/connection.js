// The page's WebSocket to the console server (docs/console-protocol.md, "WebSocket /ws"):
// hello on open, a ping at least every 50 ms (the server's held-pointer rule needs a fresh
// message every 75 ms), reconnect with exponential backoff.

// Twice the contract's rate: browser timers slip by 30 ms and more on a loaded machine
// (measured: setInterval(50) gaps up to 83 ms at load 9 on 2 cores), which alone would trip
// the 75 ms rule and stop the robot; 25 ms keeps three pings inside it (40 messages/s).
const PING_INTERVAL_MS = 25;
const BACKOFF_FIRST_MS = 250;
const BACKOFF_MAX_MS = 5000;

/** Wall-clock milliseconds on the same clock as pointer event time stamps. */
export function nowMs() {
  return performance.timeOrigin + performance.now();
}

/** The page's own `?token=` (null if absent), to be copied to /ws and /files links. */
export function pageToken() {
  return new URLSearchParams(location.search).get('token');
}

/** `url` (absolute or relative to the page) with the page's token added when it has one. */
export function withToken(url) {
  const token = pageToken();
  const resolved = new URL(url, location.href);
  if (token && resolved.origin === location.origin) resolved.searchParams.set('token', token);
  return resolved.href;
}

function wsUrl() {
  const url = new URL('/ws', location.href);
  url.protocol = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const token = pageToken();
  if (token) url.searchParams.set('token', token);
  return url.href;
}

export class Connection {
  /**
   * @param {string} role "driver" or "viewer", sent in `hello`
   * @param {(msg: object) => void} onMessage every parsed server message
   * @param {(status: string) => void} onStatus "connecting" | "open" | "closed"
   */
  constructor(role, onMessage, onStatus) {
    this.role = role;
    this.onMessage = onMessage;
    this.onStatus = onStatus;
    this.ws = null;
    this.failures = 0;
    this.pingTimer = null;
  }

  connect() {
    this.onStatus('connecting');
    const ws = new WebSocket(wsUrl());
    this.ws = ws;
    ws.onopen = () => {
      this.failures = 0;
      this.onStatus('open');
      this.send({ type: 'hello', role: this.role });
    };
    ws.onmessage = (event) => this.dispatch(event.data);
    ws.onclose = () => this.scheduleReconnect(ws);
    ws.onerror = () => ws.close();
  }

  dispatch(text) {
    let msg;
    try {
      msg = JSON.parse(text);
    } catch (err) {
      console.warn('console: unparsable server message', err);
      return;
    }
    if (!msg || typeof msg.type !== 'string') return;
    if (msg.type === 'welcome') this.startPinging();
    this.onMessage(msg);
  }

  /** From `welcome` on (the server answers pings only after hello is done). */
  startPinging() {
    clearInterval(this.pingTimer);
    this.pingTimer = setInterval(() => this.send({ type: 'ping', t_ms: nowMs() }), PING_INTERVAL_MS);
  }

  scheduleReconnect(ws) {
    if (ws !== this.ws) return;
    clearInterval(this.pingTimer);
    this.onStatus('closed');
    const base = Math.min(BACKOFF_MAX_MS, BACKOFF_FIRST_MS * 2 ** this.failures);
    this.failures += 1;
    const jitter = 0.8 + 0.4 * Math.random(); // so many pages do not reconnect in lockstep
    setTimeout(() => this.connect(), base * jitter);
  }

  get isOpen() {
    return this.ws !== null && this.ws.readyState === WebSocket.OPEN;
  }

  /** Send one message; false (and nothing sent) while the socket is not open. */
  send(msg) {
    if (!this.isOpen) return false;
    this.ws.send(JSON.stringify(msg));
    return true;
  }
}
