// The live 3D view, rendered by the server. The chase camera reads the MJPEG stream (/api/stream.mjpg)
// with fetch and parses its parts; the other cameras poll /api/frame.jpg with at most one request in
// flight. Either way only the newest JPEG is kept: while one is being decoded, a newer one replaces the
// waiting one (drop, don't queue), and the canvas is painted on animation frames.

const BOUNDARY = '--jetsimframe';
const POLL_MIN_INTERVAL_MS = 70;  // at most ≈14 polled frames per second
const IDLE_POLL_MS = 1000;  // paused run and unchanged camera: refresh once a second

// The presets of render/src/camera.cpp relative to the robot's heading: azimuth offset, elevation, distance.
export const PRESETS = {
  front: [0, 8, 3],
  side: [90, 8, 3],
  top: [180, 80, 3.5],
  chase: [180, 18, 3],
};

const encoder = new TextEncoder();
const decoder = new TextDecoder();
const CRLFCRLF = encoder.encode('\r\n\r\n');

function indexOf(haystack, needle, from, to) {
  outer: for (let i = from; i <= to - needle.length; i++) {
    for (let k = 0; k < needle.length; k++) if (haystack[i + k] !== needle[k]) continue outer;
    return i;
  }
  return -1;
}

/** Incremental multipart/x-mixed-replace parser for the stream's parts (Content-Length framed). */
export class MultipartParser {
  constructor(onPart) {
    this.onPart = onPart;
    this.buf = new Uint8Array(256 * 1024);
    this.len = 0;
    this.pos = 0;
  }

  push(chunk) {
    if (this.len + chunk.length > this.buf.length) {
      const keep = this.len - this.pos;
      if (keep + chunk.length > this.buf.length) {
        const bigger = new Uint8Array(Math.max(this.buf.length * 2, keep + chunk.length));
        bigger.set(this.buf.subarray(this.pos, this.len));
        this.buf = bigger;
      } else {
        this.buf.copyWithin(0, this.pos, this.len);
      }
      this.len = keep;
      this.pos = 0;
    }
    this.buf.set(chunk, this.len);
    this.len += chunk.length;
    this.parse();
  }

  parse() {
    for (;;) {
      const headEnd = indexOf(this.buf, CRLFCRLF, this.pos, this.len);
      if (headEnd < 0) return;
      const head = decoder.decode(this.buf.subarray(this.pos, headEnd));
      const headers = {};
      for (const line of head.split('\r\n')) {
        const colon = line.indexOf(':');
        if (colon > 0) headers[line.slice(0, colon).trim().toLowerCase()] = line.slice(colon + 1).trim();
      }
      const length = parseInt(headers['content-length'], 10);
      if (!head.includes(BOUNDARY) || !(length >= 0)) {
        // not a part head (should not happen): resynchronise on the next boundary
        const next = indexOf(this.buf, encoder.encode(BOUNDARY), headEnd, this.len);
        this.pos = next < 0 ? Math.max(this.pos, this.len - BOUNDARY.length) : next;
        if (next < 0) return;
        continue;
      }
      const bodyStart = headEnd + 4;
      if (this.len < bodyStart + length) return;
      const jpeg = this.buf.slice(bodyStart, bodyStart + length);
      this.pos = bodyStart + length;
      this.onPart(jpeg, headers);
    }
  }
}

export class View {
  /**
   * @param {HTMLElement} root the #view element (data-* attributes report what it shows)
   * @param {HTMLCanvasElement} canvas
   * @param {HTMLElement} overlay
   */
  constructor(root, canvas, overlay) {
    this.root = root;
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.overlay = overlay;
    this.camera = 'chase';
    this.orbit = { az: 0, el: 20, dist: 3 };
    this.yawDeg = 0;
    this.simPaused = false;
    this.running = false;
    this.generation = 0;
    this.abort = null;
    this.decoding = false;
    this.waiting = null;  // the newest undecoded JPEG {blob, simTime}
    this.bitmap = null;
    this.bitmapSimTime = '';
    this.paint = false;
    this.frames = 0;
    this.wake = null;
    this.cameraVersion = 0;
    this.replay = null;  // a Replay (replay.js) while an earlier run is shown
    this.replayShownT = NaN;
    this.setupDrag();
  }

  /** 'chase' | 'front' | 'side' | 'top' | 'orbit' */
  setCamera(name) {
    if (name === 'orbit' && this.camera !== 'orbit') this.orbitFromPreset(this.camera);
    const streamBefore = this.camera === 'chase';
    this.camera = name;
    this.cameraVersion += 1;
    this.root.dataset.camera = name;
    this.root.dataset.source = name === 'chase' ? 'stream' : 'poll';
    if (this.running && streamBefore !== (name === 'chase')) this.restart();
    else this.poke();
  }

  /** Starts orbiting from where a preset camera is (presets follow the heading; the orbit is in world axes). */
  orbitFromPreset(preset) {
    const p = PRESETS[preset] || PRESETS.chase;
    const heading = this.yawDeg + 180;  // the robot's forward axis is −x of its base frame
    this.orbit = { az: ((heading + p[0]) % 360 + 360) % 360, el: p[1], dist: p[2] };
  }

  cameraParam() {
    if (this.camera !== 'orbit') return this.camera;
    const o = this.orbit;
    return `orbit:${o.az.toFixed(1)},${o.el.toFixed(1)},${o.dist.toFixed(2)}`;
  }

  describe() {
    if (this.camera !== 'orbit') return this.camera === 'chase' ? 'chase (live stream)' : `${this.camera} (polled)`;
    const o = this.orbit;
    return `orbit az ${o.az.toFixed(0)}° el ${o.el.toFixed(0)}° ${o.dist.toFixed(1)} m`;
  }

  setupDrag() {
    let drag = null;
    const c = this.canvas;
    c.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      if (this.camera !== 'orbit') {
        this.setCamera('orbit');
        if (this.onCameraChange) this.onCameraChange('orbit');
      }
      drag = { x: e.clientX, y: e.clientY, az: this.orbit.az, el: this.orbit.el };
      c.setPointerCapture(e.pointerId);
      c.classList.add('dragging');
    });
    c.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const az = drag.az - (e.clientX - drag.x) * 0.5;
      const el = Math.max(-89, Math.min(89, drag.el + (e.clientY - drag.y) * 0.35));
      this.orbit.az = ((az % 360) + 360) % 360;
      this.orbit.el = el;
      this.cameraVersion += 1;
      this.poke();
    });
    const end = (e) => {
      if (!drag) return;
      drag = null;
      c.classList.remove('dragging');
      if (c.hasPointerCapture(e.pointerId)) c.releasePointerCapture(e.pointerId);
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener('wheel', (e) => {
      e.preventDefault();
      if (this.camera !== 'orbit') {
        this.setCamera('orbit');
        if (this.onCameraChange) this.onCameraChange('orbit');
      }
      this.orbit.dist = Math.max(0.5, Math.min(30, this.orbit.dist * (e.deltaY > 0 ? 1.12 : 1 / 1.12)));
      this.cameraVersion += 1;
      this.poke();
    }, { passive: false });
  }

  start() {
    if (this.running) return;
    this.running = true;
    this.loop(++this.generation);
  }

  stop(message) {
    this.running = false;
    this.generation += 1;
    if (this.abort) this.abort.abort();
    this.abort = null;
    this.poke();
    if (message) this.showOverlay(message);
  }

  restart() {
    this.stop();
    this.start();
  }

  /** Shows a replayed run (a Replay of replay.js) instead of the live robot; null goes back to live. */
  setReplay(replay) {
    this.replay = replay;
    this.replayShownT = NaN;
    this.restart();
  }

  /** Wakes a poll loop that waits (camera moved, run resumed). */
  poke() {
    if (this.wake) this.wake();
  }

  sleep(ms) {
    return new Promise((resolve) => {
      const timer = setTimeout(done, ms);
      function done() {
        clearTimeout(timer);
        resolve();
      }
      this.wake = done;
    });
  }

  showOverlay(text) {
    this.overlay.textContent = text;
    this.overlay.hidden = !text;
  }

  async loop(gen) {
    while (gen === this.generation) {
      try {
        if (this.camera === 'chase' && !this.replay) await this.stream(gen);
        else await this.poll(gen);
      } catch (e) {
        if (gen !== this.generation) return;
        this.showOverlay(e && e.status === 503 && e.code === 'render_off'
          ? 'rendering is off on this server (--no-render)'
          : `no video (${e && e.message ? e.message : e}); retrying…`);
        await this.sleep(e && e.code === 'render_off' ? 5000 : 1000);
      }
    }
  }

  async fetchOk(url, signal) {
    const r = await fetch(url, { cache: 'no-store', signal });
    if (!r.ok) {
      let code = '';
      try {
        code = (await r.json()).error.code;
      } catch {
        // not JSON
      }
      const err = new Error(`${r.status} ${code}`);
      err.status = r.status;
      err.code = code;
      throw err;
    }
    return r;
  }

  async stream(gen) {
    const abort = new AbortController();
    this.abort = abort;
    const r = await this.fetchOk('api/stream.mjpg', abort.signal);
    const reader = r.body.getReader();
    const parser = new MultipartParser((jpeg, headers) => {
      if (gen === this.generation && this.camera === 'chase') this.offer(new Blob([jpeg], { type: 'image/jpeg' }), headers['x-sim-time'] || '');
    });
    try {
      for (;;) {
        const { value, done } = await reader.read();
        if (done || gen !== this.generation || this.camera !== 'chase' || this.replay) break;
        parser.push(value);
      }
    } finally {
      abort.abort();
    }
    if (gen === this.generation && this.camera === 'chase' && !this.replay) throw new Error('the stream ended');
  }

  async poll(gen) {
    while (gen === this.generation && (this.camera !== 'chase' || this.replay)) {
      const started = performance.now();
      const version = this.cameraVersion;
      const w = 640, h = 480;
      const abort = new AbortController();
      this.abort = abort;
      const camera = `camera=${encodeURIComponent(this.cameraParam())}&width=${w}&height=${h}`;
      const replay = this.replay;  // a replayed run: its recorded frame at the replay clock (docs/server.md)
      const url = replay
        ? `api/runs/${encodeURIComponent(replay.name)}/frame.jpg?t=${replay.t.toFixed(3)}&${camera}`
        : `api/frame.jpg?${camera}`;
      const r = await this.fetchOk(url, abort.signal);
      const blob = await r.blob();
      if (gen !== this.generation) return;
      this.offer(blob, replay ? replay.t.toFixed(3) : '');
      const elapsed = performance.now() - started;
      const idle = (replay ? !replay.playing && replay.t === this.replayShownT : this.simPaused) &&
        version === this.cameraVersion;
      if (replay) this.replayShownT = replay.t;
      const wait = idle ? IDLE_POLL_MS : Math.max(0, POLL_MIN_INTERVAL_MS - elapsed);
      if (wait > 0) await this.sleep(wait);
    }
  }

  /** A new JPEG: decode it now, or keep it as the one waiting (replacing an older waiting one). */
  offer(blob, simTime) {
    if (this.decoding) {
      this.waiting = { blob, simTime };
      return;
    }
    this.decode(blob, simTime);
  }

  async decode(blob, simTime) {
    this.decoding = true;
    try {
      const bitmap = await createImageBitmap(blob);
      if (this.bitmap && this.bitmap.close) this.bitmap.close();
      this.bitmap = bitmap;
      this.bitmapSimTime = simTime;
      this.paint = true;
    } catch {
      // a broken JPEG: skip it
    } finally {
      this.decoding = false;
    }
    const next = this.waiting;
    this.waiting = null;
    if (next) this.decode(next.blob, next.simTime);
  }

  /** Paints the newest decoded frame; call from requestAnimationFrame. */
  draw() {
    if (!this.paint || !this.bitmap) return;
    this.paint = false;
    const b = this.bitmap;
    if (this.canvas.width !== b.width || this.canvas.height !== b.height) {
      this.canvas.width = b.width;
      this.canvas.height = b.height;
    }
    this.ctx.drawImage(b, 0, 0);
    this.frames += 1;
    this.root.dataset.frames = String(this.frames);
    this.root.dataset.simTime = this.bitmapSimTime;
    if (!this.overlay.hidden) this.showOverlay('');
  }
}
