// REST calls of docs/server.md. Every change is a POST with a JSON body; a bearer token (for a server started
// with --token) is sent when the user entered one. Errors come back as ApiError with the server's code.

const TOKEN_KEY = 'jetsim.token';

export class ApiError extends Error {
  constructor(status, code, message, field) {
    super(message);
    this.status = status;
    this.code = code;
    this.field = field || '';
  }
}

async function failure(response) {
  let body = null;
  try {
    body = await response.json();
  } catch {
    // not JSON: keep the status line
  }
  const e = body && body.error ? body.error : {};
  return new ApiError(response.status, e.code || `http_${response.status}`, e.message || response.statusText, e.field);
}

export class Api {
  constructor(base = '') {
    this.base = base;
    this.token = '';
    try {
      this.token = localStorage.getItem(TOKEN_KEY) || '';
    } catch {
      // storage disabled
    }
  }

  setToken(token) {
    this.token = token;
    try {
      if (token) localStorage.setItem(TOKEN_KEY, token);
      else localStorage.removeItem(TOKEN_KEY);
    } catch {
      // storage disabled
    }
  }

  async get(path, { timeoutMs = 5000 } = {}) {
    const response = await fetch(this.base + path, { cache: 'no-store', signal: AbortSignal.timeout(timeoutMs) });
    if (!response.ok) throw await failure(response);
    return response.json();
  }

  async post(path, body, { timeoutMs = 15000 } = {}) {
    const headers = { 'Content-Type': 'application/json' };
    if (this.token) headers.Authorization = `Bearer ${this.token}`;
    const response = await fetch(this.base + path, {
      method: 'POST',
      headers,
      body: JSON.stringify(body),
      cache: 'no-store',
      signal: AbortSignal.timeout(timeoutMs),
    });
    if (!response.ok) throw await failure(response);
    return response.json();
  }

  session() { return this.get('/api/session'); }
  jets() { return this.get('/api/jets'); }
  scenarios() { return this.get('/api/scenarios'); }
  faults() { return this.get('/api/faults'); }
  state() { return this.get('/api/state'); }

  injectFault(jet, kind, options = {}) { return this.post('/api/faults', { jet, kind, ...options }); }
  maneuver(maneuver, duration_s) {
    return this.post('/api/trajectory', maneuver === 'hover' ? { maneuver } : { maneuver, duration_s });
  }
  sim(body) { return this.post('/api/sim', body); }
  loadScenario(name) { return this.post('/api/session', { scenario: name }); }

  /** ws://host/ws?rate_hz=R next to the page (wss on https). */
  websocketUrl(rateHz) {
    const url = new URL(this.base + '/ws', window.location.href);
    url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
    url.searchParams.set('rate_hz', String(rateHz));
    return url.toString();
  }
}
