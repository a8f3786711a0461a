// The telemetry WebSocket (/ws?rate_hz=R): telemetry frames and events in, reconnection with backoff.
// A message is handled as it arrives (parse, hand over); drawing happens elsewhere, on animation frames,
// from the latest state, so a burst of messages never queues work for the page.

const BACKOFF_MS = [250, 500, 1000, 2000, 3000];
const PING_EVERY_MS = 5000;
const SILENCE_LIMIT_MS = 15000;  // nothing at all (not even a ping answer) for this long: reconnect

export class Connection {
  /**
   * @param {string} url ws:// URL
   * @param {{onOpen?: Function, onClose?: Function, onTelemetry?: Function, onEvent?: Function,
   *          onMessage?: Function, onState?: Function}} handlers
   */
  constructor(url, handlers) {
    this.url = url;
    this.h = handlers;
    this.ws = null;
    this.state = 'connecting';
    this.attempt = 0;
    this.retryTimer = null;
    this.pingTimer = null;
    this.lastMessageAt = 0;
    this.nextRetryAt = 0;
    this.everConnected = false;
  }

  start() {
    this.open();
    this.pingTimer = setInterval(() => this.keepAlive(), PING_EVERY_MS);
  }

  setState(state, detail = '') {
    this.state = state;
    if (this.h.onState) this.h.onState(state, detail);
  }

  open() {
    clearTimeout(this.retryTimer);
    this.retryTimer = null;
    if (this.state !== 'disconnected') this.setState('connecting');
    let ws;
    try {
      ws = new WebSocket(this.url);
    } catch (e) {
      this.scheduleRetry(String(e));
      return;
    }
    this.ws = ws;
    ws.onopen = () => {
      if (ws !== this.ws) return;
      this.attempt = 0;
      this.lastMessageAt = performance.now();
      this.everConnected = true;
      this.setState('connected');
      if (this.h.onOpen) this.h.onOpen();
    };
    ws.onmessage = (m) => {
      if (ws !== this.ws) return;
      this.lastMessageAt = performance.now();
      let msg;
      try {
        msg = JSON.parse(m.data);
      } catch {
        return;
      }
      if (msg.type === 'telemetry') {
        if (this.h.onTelemetry) this.h.onTelemetry(msg);
      } else if (msg.type === 'event') {
        if (this.h.onEvent) this.h.onEvent(msg);
      } else if (this.h.onMessage) {
        this.h.onMessage(msg);
      }
    };
    ws.onclose = (e) => {
      if (ws !== this.ws) return;
      this.ws = null;
      if (this.h.onClose) this.h.onClose();
      this.scheduleRetry(e.code === 1006 || !e.code ? 'connection lost' : `closed (${e.code})`);
    };
    ws.onerror = () => {
      // onclose follows
    };
  }

  scheduleRetry(reason) {
    const delay = BACKOFF_MS[Math.min(this.attempt, BACKOFF_MS.length - 1)];
    this.attempt += 1;
    this.nextRetryAt = performance.now() + delay;
    this.setState('disconnected', reason);
    this.retryTimer = setTimeout(() => this.open(), delay);
  }

  keepAlive() {
    const ws = this.ws;
    if (!ws || ws.readyState !== WebSocket.OPEN) return;
    if (performance.now() - this.lastMessageAt > SILENCE_LIMIT_MS) {
      // a half-open connection (server gone without a close): drop it and start over
      ws.onclose = null;
      ws.close();
      this.ws = null;
      if (this.h.onClose) this.h.onClose();
      this.scheduleRetry('no answer from the server');
      return;
    }
    this.send({ type: 'ping' });
  }

  send(message) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify(message));
    return true;
  }

  /** Seconds until the next reconnection attempt (0 when none is scheduled). */
  retryInS() {
    return this.retryTimer ? Math.max(0, (this.nextRetryAt - performance.now()) / 1000) : 0;
  }
}
