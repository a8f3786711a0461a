#!/usr/bin/env node
// Browser tests of the dashboard (web/, issue 8): headless Chromium, driven by playwright-core, against a
// real `jetsim serve` on a free loopback port. Every acceptance item is a check that can fail; the script
// prints one line per check, then "N passed, N failed", and exits non-zero when any check failed.
//
//   node tests/web/dashboard.test.mjs --jetsim build/jetsim [--root .] [--artifacts build/artifacts]
//                                     [--chromium /usr/bin/chromium] [--keep-runs]
//                                     [--browser chromium|firefox] [--firefox /usr/bin/firefox-esr]
//
// ctest runs it with Chromium (tests/web/CMakeLists.txt, label "web"). Screenshots go to --artifacts.
// --browser firefox drives a stock Firefox over WebDriver BiDi instead (a manual check; Firefox is not
// among the project's packages).

import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

// ---- options -------------------------------------------------------------------------------------------

function parseArgs(argv) {
  const o = {
    jetsim: process.env.JETSIM_BIN || '',
    root: path.resolve(here, '../..'),
    artifacts: '',
    chromium: process.env.CHROMIUM || '/usr/bin/chromium',
    firefox: process.env.FIREFOX || '/usr/bin/firefox-esr',
    browser: 'chromium',
    keepRuns: false,
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--jetsim') o.jetsim = value();
    else if (a === '--root') o.root = value();
    else if (a === '--artifacts') o.artifacts = value();
    else if (a === '--chromium') o.chromium = value();
    else if (a === '--firefox') o.firefox = value();
    else if (a === '--browser') o.browser = value();
    else if (a === '--keep-runs') o.keepRuns = true;
    else throw new Error(`unknown option ${a}`);
  }
  if (!o.artifacts) o.artifacts = path.join(o.root, 'build', 'artifacts');
  return o;
}

const opts = parseArgs(process.argv.slice(2));
const SPEED = 4;  // simulated seconds per wall second: the 10 s after the fault take 2.5 s
const JETS = ['l_arm_jet_turbine', 'r_arm_jet_turbine', 'chest_l_jet_turbine', 'chest_r_jet_turbine'];
const FAULT_JET = 'r_arm_jet_turbine';

// ---- checks --------------------------------------------------------------------------------------------

const results = [];
const started = Date.now();
const elapsed = () => ((Date.now() - started) / 1000).toFixed(1);

function log(text) {
  console.log(`[${elapsed()} s] ${text}`);
}

class CheckFailed extends Error {}

function expect(condition, message) {
  if (!condition) throw new CheckFailed(message);
}

let diagnose = async () => {};

async function check(name, fn) {
  const t0 = Date.now();
  try {
    await fn();
    results.push({ name, ok: true });
    log(`ok    ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
    return true;
  } catch (e) {
    results.push({ name, ok: false, error: e });
    log(`FAIL  ${name}: ${e instanceof CheckFailed ? e.message : e && e.stack ? e.stack : e}`);
    await diagnose().catch((d) => log(`  (no diagnosis: ${d.message})`));
    return false;
  }
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function until(what, fn, { timeoutMs = 15000, everyMs = 100 } = {}) {
  const end = Date.now() + timeoutMs;
  let last;
  for (;;) {
    try {
      last = await fn();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    if (Date.now() > end) throw new CheckFailed(`timed out after ${timeoutMs / 1000} s waiting for ${what}${last instanceof Error ? ` (${last.message})` : ''}`);
    await sleep(everyMs);
  }
}

// ---- the server ----------------------------------------------------------------------------------------

async function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.unref();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

class JetsimServer {
  constructor(port, runsDir) {
    this.port = port;
    this.runsDir = runsDir;
    this.child = null;
    this.output = '';
    this.base = `http://127.0.0.1:${port}`;
  }

  args() {
    return [
      'serve', '--port', String(this.port), '--scenario', path.join(opts.root, 'scenarios', 'hover.json'),
      '--speed', String(SPEED), '--set', 'duration_s=600', '--runs-dir', this.runsDir,
      '--web-root', path.join(opts.root, 'web'),
    ];
  }

  /** Starts and waits for /api/health; retries while the port is still held by the previous server. */
  async start() {
    const end = Date.now() + 30000;
    for (;;) {
      const exited = await this.spawnOnce();
      if (!exited) return;
      if (Date.now() > end || !/in use|bind/i.test(this.output)) {
        throw new Error(`jetsim serve did not start (exit ${exited.code}):\n${this.output.slice(-2000)}`);
      }
      await sleep(500);
    }
  }

  async spawnOnce() {
    this.output = '';
    const child = spawn(opts.jetsim, this.args(), { stdio: ['ignore', 'pipe', 'pipe'] });
    this.child = child;
    const exit = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
    this.exit = exit;
    child.stdout.on('data', (d) => { this.output += d; });
    child.stderr.on('data', (d) => { this.output += d; });
    const end = Date.now() + 30000;
    let gone = null;
    exit.then((e) => { gone = e; });
    while (Date.now() < end) {
      if (gone) return gone;
      try {
        const r = await fetch(`${this.base}/api/health`, { signal: AbortSignal.timeout(1000) });
        if (r.ok) return null;
      } catch {
        // not up yet
      }
      await sleep(100);
    }
    child.kill('SIGKILL');
    return (await exit) || { code: 'timeout' };
  }

  async kill(signal = 'SIGKILL') {
    if (!this.child || this.child.exitCode !== null || this.child.signalCode !== null) return;
    this.child.kill(signal);
    await this.exit;
  }

  async get(p) {
    const r = await fetch(this.base + p, { signal: AbortSignal.timeout(5000) });
    if (!r.ok) throw new Error(`GET ${p}: ${r.status}`);
    return r.json();
  }

  async post(p, body) {
    const r = await fetch(this.base + p, {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
      signal: AbortSignal.timeout(5000),
    });
    if (!r.ok) throw new Error(`POST ${p}: ${r.status} ${await r.text()}`);
    return r.json();
  }
}

// ---- main ----------------------------------------------------------------------------------------------

let server = null;
let browser = null;
const cleanup = () => {
  if (server && server.child && server.child.exitCode === null) server.child.kill('SIGKILL');
};
process.on('exit', cleanup);
for (const s of ['SIGINT', 'SIGTERM']) {
  process.on(s, () => {
    cleanup();
    process.exit(1);
  });
}

async function loadPlaywright() {
  try {
    return await import('playwright-core');
  } catch (e) {
    throw new Error(`playwright-core is not installed in tests/web/ (run: (cd tests/web && npm ci); ./test.sh does it): ${e.message}`);
  }
}

async function main() {
  log(`jetsim ${opts.jetsim}, root ${opts.root}, ${opts.browser}, artifacts ${opts.artifacts}`);
  const prerequisites = [];
  if (!opts.jetsim || !fs.existsSync(opts.jetsim)) prerequisites.push(`no jetsim binary (--jetsim): '${opts.jetsim}'`);
  const executable = opts.browser === 'firefox' ? opts.firefox : opts.chromium;
  if (!['chromium', 'firefox'].includes(opts.browser)) prerequisites.push(`unknown --browser ${opts.browser}`);
  else if (!fs.existsSync(executable)) prerequisites.push(`no ${opts.browser} at ${executable} (apt-get install chromium; ./test.sh does it)`);
  if (!fs.existsSync(path.join(opts.root, 'web', 'node_modules', 'uplot', 'dist', 'uPlot.esm.js'))) {
    prerequisites.push('uPlot is not installed in web/ (run: (cd web && npm ci); ./test.sh does it)');
  }
  if (prerequisites.length) {
    for (const p of prerequisites) log(`FAIL  prerequisites: ${p}`);
    console.log(`0 passed, ${prerequisites.length} failed`);
    process.exit(1);
  }
  const playwright = await loadPlaywright();
  fs.mkdirSync(opts.artifacts, { recursive: true });
  const runsDir = fs.mkdtempSync(path.join(os.tmpdir(), 'jetsim-web-test-'));
  const port = await freePort();
  server = new JetsimServer(port, runsDir);
  await server.start();
  log(`jetsim serve on ${server.base} (hover, speed ${SPEED})`);

  browser = opts.browser === 'firefox'
    ? await playwright.firefox.launch({ executablePath: opts.firefox, channel: 'moz-firefox', headless: true })
    : await playwright.chromium.launch({ executablePath: opts.chromium, headless: true, args: ['--disable-gpu', '--disable-dev-shm-usage'] });
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => {
    const text = String(e && e.stack ? e.stack : e);
    // Firefox reports a refused WebSocket (while the server is down) as a page error: that is expected
    if (/establish a connection to the server at ws:/.test(text)) return;
    pageErrors.push(text);
  });
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') log(`  browser ${m.type()}: ${m.text()}`);
  });

  diagnose = async () => {
    const health = await server.get('/api/health').catch((e) => ({ error: e.message }));
    log(`  server: t ${health.sim_time_s} paused ${health.paused} finished ${health.finished} survived ${health.survived} ${health.failure_reason || ''}`);
    const entries = await page.$$eval('#events-list li', (ls) => ls.slice(0, 12).map((l) => `${l.dataset.kind} ${l.textContent}`)).catch(() => []);
    for (const e of entries) log(`  event: ${e}`);
  };

  const simTime = () => page.evaluate(() => (window.jetsim && window.jetsim.state.latest ? window.jetsim.state.latest.t_s : null));
  const frames = () => page.$eval('#view', (v) => Number(v.dataset.frames));
  const shot = async (name) => {
    const file = path.join(opts.artifacts, name);
    await page.screenshot({ path: file });
    log(`  screenshot ${file}`);
  };

  await check('the dashboard loads from the web root and connects', async () => {
    const response = await page.goto(`${server.base}/`, { waitUntil: 'load', timeout: 20000 });
    expect(response && response.ok(), `GET / answered ${response && response.status()}`);
    expect((await page.title()).includes('jetsim'), `title is '${await page.title()}'`);
    await page.waitForSelector('#conn-status[data-state=connected]', { timeout: 15000 });
    expect(await page.isHidden('#disconnected-banner'), 'the disconnected banner shows while connected');
    const t0 = await until('telemetry', simTime);
    await until('the sim time to advance', async () => (await simTime()) > t0 + 0.2);
    await until('the sim time in the header', async () => Number(await page.textContent('#sim-time')) > 0);
  });

  await check('the turbine panel lists the four jets with thrust, T_max and RPM', async () => {
    await page.waitForSelector('#turbines[data-count="4"]', { timeout: 10000 });
    const names = await page.$$eval('#turbines [data-jet]', (rows) => rows.map((r) => r.dataset.jet));
    expect(JSON.stringify(names) === JSON.stringify(JETS), `jets listed: ${names.join(', ')}`);
    const jets = (await server.get('/api/jets')).jets;
    await until('thrust bars and RPM readouts', async () => {
      const rows = await page.$$eval('#turbines [data-jet]', (rs) => rs.map((r) => ({
        status: r.dataset.status,
        bar: r.querySelector('.bar-text').textContent,
        width: parseFloat(r.querySelector('.bar-fill').style.width),
        meas: r.querySelector('.rpm-meas').textContent,
        ref: r.querySelector('.rpm-ref').textContent,
        buttons: [...r.querySelectorAll('[data-fault-kind]')].map((b) => b.dataset.faultKind),
      })));
      return rows.every((r, k) => r.status === '0' && r.width > 5 && r.width < 100 &&
        r.bar.endsWith(`/ ${jets[k].max_thrust_N.toFixed(0)} N`) && Number(r.meas) > 0 && Number(r.ref) > 0 &&
        ['shutdown', 'partial', 'stuck', 'rpm_sensor', 'clear'].every((k2) => r.buttons.includes(k2)));
    }, { timeoutMs: 10000 });
  });

  await check('the video view updates (two frames differ)', async () => {
    expect((await page.getAttribute('#view', 'data-source')) === 'stream', 'the default view is not the stream');
    await until('two stream frames', async () => (await frames()) >= 2, { timeoutMs: 20000 });
    const a = await page.locator('#view-canvas').screenshot();
    const n = await frames();
    await until('more frames', async () => (await frames()) >= n + 3, { timeoutMs: 10000 });
    await sleep(300);
    const b = await page.locator('#view-canvas').screenshot();
    expect(!a.equals(b), 'two screenshots of the view a moment apart are identical');
  });

  await check('the plots receive data', async () => {
    const ids = ['thrust', 'rpm', 'status', 'momentum', 'joint', 'weight', 'qp'];
    await until('data in every plot', async () => {
      const points = await page.$$eval('#plots [data-plot]', (ps) => Object.fromEntries(ps.map((p) => [p.dataset.plot, Number(p.dataset.points)])));
      return ids.every((id) => points[id] >= 20);
    });
    const canvases = await page.$$eval('#plots [data-plot] canvas', (cs) => cs.length);
    expect(canvases >= ids.length, `only ${canvases} plot canvases`);
    const finite = await page.evaluate(() => {
      const r = window.jetsim.ring;
      const w = r.window(r.lastT() - 30, [0, 1, 2, 3, 16, 17, 18, 19, 20]);
      return w.slice(1).map((col) => col.filter((v) => typeof v === 'number' && Number.isFinite(v)).length);
    });
    expect(finite.every((n) => n >= 20), `finite samples per column: ${finite.join(', ')}`);
  });

  await check('camera presets and orbit drag show polled frames', async () => {
    await page.click('#camera-bar [data-camera=front]');
    await until('the front camera', async () => (await page.getAttribute('#view', 'data-source')) === 'poll');
    let n = await frames();
    await until('polled front frames', async () => (await frames()) >= n + 2, { timeoutMs: 10000 });
    const box = await page.locator('#view-canvas').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 30, { steps: 6 });
    await page.mouse.up();
    expect((await page.getAttribute('#view', 'data-camera')) === 'orbit', 'dragging did not switch to the orbit camera');
    expect((await page.textContent('#camera-readout')).includes('orbit az'), 'no orbit readout');
    n = await frames();
    await until('orbit frames', async () => (await frames()) >= n + 2, { timeoutMs: 10000 });
    await page.click('#camera-bar [data-camera=chase]');
    n = await frames();
    await until('the stream again', async () => (await page.getAttribute('#view', 'data-source')) === 'stream' && (await frames()) >= n + 2, { timeoutMs: 15000 });
  });

  await check('a maneuver button changes the CoM reference in the telemetry', async () => {
    const before = (await server.get('/api/state')).com_ref_m;
    await page.click('[data-maneuver=up]');
    await until('com_ref_m z to rise', async () => (await server.get('/api/state')).com_ref_m[2] > before[2] + 0.05, { timeoutMs: 15000 });
    await until('the dashboard to show it', async () => {
      const shown = (await page.getAttribute('#com-ref', 'data-value')).split(',').map(Number);
      return shown[2] > before[2] + 0.05;
    });
  });

  await check('a keyboard shortcut (D: right) changes the CoM reference', async () => {
    const before = (await server.get('/api/state')).com_ref_m;
    await page.locator('body').click({ position: { x: 5, y: 5 } }).catch(() => {});
    await page.keyboard.press('KeyD');
    await until('com_ref_m to move sideways', async () => {
      const now = (await server.get('/api/state')).com_ref_m;
      return Math.hypot(now[0] - before[0], now[1] - before[1]) > 0.05;
    }, { timeoutMs: 15000 });
    await page.click('[data-maneuver=hover]');
    await sleep(1000);  // 4 s of sim time to settle before the fault
  });

  await shot('dashboard-before-fault.png');

  let faultT = null;
  await check(`"shutdown" on ${FAULT_JET}: the status light goes to fault, then off`, async () => {
    const row = `#turbines [data-jet=${FAULT_JET}]`;
    expect((await page.getAttribute(row, 'data-status')) === '0', 'the jet is not healthy before the fault');
    await page.$eval(row, (el) => {
      window.__statusSeen = [el.dataset.status];
      new MutationObserver(() => {
        const s = el.dataset.status;
        if (window.__statusSeen[window.__statusSeen.length - 1] !== s) window.__statusSeen.push(s);
      }).observe(el, { attributes: true, attributeFilter: ['data-status'] });
    });
    await page.click(`${row} [data-fault-kind=shutdown]`);
    await page.waitForSelector(`${row}[data-status="2"]`, { timeout: 20000 });
    const seen = await page.evaluate(() => window.__statusSeen);
    expect(seen.join(',') === '0,1,2', `status light sequence ${seen.join(' → ')} (expected 0 → 1 → 2)`);
    expect(/injected shutdown/.test(await page.textContent(`${row} [data-fault-marker]`)), 'no injected-fault marker');
    const faults = await server.get('/api/faults');
    const f = faults.faults.find((x) => x.jet_name === FAULT_JET && x.kind === 'shutdown' && x.source === 'api');
    expect(f && f.state === 'applied', 'the server has no applied shutdown');
    faultT = f.applied_t_s;
    // the light of the other jets stayed green
    const others = await page.$$eval('#turbines [data-jet]', (rs) => rs.map((r) => [r.dataset.jet, r.dataset.status]));
    for (const [name, s] of others) if (name !== FAULT_JET) expect(s === '0', `${name} shows status ${s}`);
  });

  await check('the events list shows the injection and the detection latency (≈0.3 s)', async () => {
    const det = `#events-list li[data-kind=detected][data-jet=${FAULT_JET}][data-latency-s]`;
    const off = `#events-list li[data-kind=off][data-jet=${FAULT_JET}][data-latency-s]`;
    await page.waitForSelector(det, { timeout: 5000 });
    await page.waitForSelector(off, { timeout: 5000 });
    expect(await page.$(`#events-list li[data-kind=fault_injected][data-jet=${FAULT_JET}]`), 'no fault_injected entry');
    const detText = await page.textContent(det);
    const detLatency = Number(await page.getAttribute(det, 'data-latency-s'));
    const offLatency = Number(await page.getAttribute(off, 'data-latency-s'));
    log(`  events: '${detText.trim()}', '${(await page.textContent(off)).trim()}'`);
    expect(/detected after 0\.\d\d s/.test(detText), `detection text '${detText}'`);
    expect(detLatency > 0.15 && detLatency < 0.5, `detection latency ${detLatency} s is not ≈0.3 s`);
    expect(offLatency >= detLatency, `off latency ${offLatency} s before detection ${detLatency} s`);
    const f = (await server.get('/api/faults')).faults.find((x) => x.jet_name === FAULT_JET && x.source === 'api');
    expect(Math.abs(f.detection.latency_status1_s - detLatency) < 0.011, `server says ${f.detection.latency_status1_s} s, page ${detLatency} s`);
    expect(Math.abs(f.detection.latency_status2_s - offLatency) < 0.011, `server says ${f.detection.latency_status2_s} s (off), page ${offLatency} s`);
    const panel = await page.textContent(`#turbines [data-jet=${FAULT_JET}] [data-latency]`);
    expect(/detected after .* off after/.test(panel), `turbine panel latency '${panel}'`);
  });

  await shot('dashboard-after-fault.png');

  await check('the robot keeps flying for 10 s of sim time after the fault', async () => {
    expect(faultT !== null, 'no fault time (the fault check failed)');
    await until('10 s of sim time after the fault', async () => (await simTime()) >= faultT + 10, { timeoutMs: 60000, everyMs: 250 });
    const health = await server.get('/api/health');
    expect(health.finished === false && health.survived !== false, `finished ${health.finished}, survived ${health.survived}, ${health.failure_reason}`);
    const s = await server.get('/api/state');
    expect(s.com_m[2] > 2 && Math.abs(s.com_m[2] - s.com_ref_m[2]) < 0.5, `CoM z ${s.com_m[2]} (ref ${s.com_ref_m[2]})`);
    expect(Math.abs(s.rpy_deg[0]) < 30 && Math.abs(s.rpy_deg[1]) < 30, `roll/pitch ${s.rpy_deg[0]}, ${s.rpy_deg[1]}`);
    expect(!(await page.$('#events-list li[data-kind=crash]')), 'the events list shows a crash');
    expect(Number(await page.textContent('#sim-time')) >= faultT + 9.5, 'the header sim time did not follow');
  });

  await check('an RPM sensor reading 0 on a healthy turbine shows as status 3 with its own event', async () => {
    const jet = 'l_arm_jet_turbine';
    await server.post('/api/faults', { jet, kind: 'rpm_sensor', rpm_mode: 'zero' });
    const row = `#turbines [data-jet=${jet}]`;
    await page.waitForSelector(`${row}[data-status="3"]`, { timeout: 10000 });
    expect(/sensor fault/.test(await page.textContent(`${row} .status-name`)), 'the status name is not the sensor fault');
    const ev = `#events-list li[data-kind=detected][data-jet=${jet}]`;
    await page.waitForSelector(ev, { timeout: 5000 });
    const text = await page.textContent(ev);
    log(`  events: '${text.trim()}'`);
    expect(/RPM sensor fault, turbine healthy after 0\.\d\d s/.test(text), `sensor-fault event '${text}'`);
    expect(!(await page.$(`${row}[data-status="1"], ${row}[data-status="2"]`)), 'the healthy turbine was declared lost');
  });

  await check('the page stays responsive while telemetry and video stream (animation frames keep coming)', async () => {
    const fps = await page.evaluate(() => new Promise((resolve) => {
      let n = 0;
      const t0 = performance.now();
      const tick = () => {
        n += 1;
        if (performance.now() - t0 < 1000) requestAnimationFrame(tick);
        else resolve(n / ((performance.now() - t0) / 1000));
      };
      requestAnimationFrame(tick);
    }));
    log(`  ${fps.toFixed(0)} animation frames per second`);
    expect(fps >= 10, `only ${fps.toFixed(1)} animation frames per second`);
  });

  await check('sim controls: pause, step, resume (buttons and Space)', async () => {
    await page.click('#sim-pause');
    await page.waitForSelector('#sim-state[data-state=paused]', { timeout: 5000 });
    expect((await server.get('/api/health')).paused === true, 'the server is not paused');
    const t0 = (await server.get('/api/state')).t_s;
    await page.fill('#sim-steps', '10');
    await page.click('#sim-step');
    await until('10 steps', async () => Math.abs((await server.get('/api/state')).t_s - (t0 + 0.1)) < 0.005, { timeoutMs: 5000 });
    await page.click('#sim-resume');
    await page.waitForSelector('#sim-state[data-state=running]', { timeout: 5000 });
    await page.locator('#events-list').click();
    await page.keyboard.press('Space');
    await page.waitForSelector('#sim-state[data-state=paused]', { timeout: 5000 });
    await page.keyboard.press('Space');
    await page.waitForSelector('#sim-state[data-state=running]', { timeout: 5000 });
  });

  await check('plots pause freezes drawing and keeps collecting', async () => {
    await page.click('#plots-pause');
    const p0 = Number(await page.getAttribute('#plots [data-plot=thrust]', 'data-points'));
    const r0 = await page.evaluate(() => window.jetsim.ring.lastT());
    await sleep(700);
    const p1 = Number(await page.getAttribute('#plots [data-plot=thrust]', 'data-points'));
    const r1 = await page.evaluate(() => window.jetsim.ring.lastT());
    expect(p0 === p1, `the paused plot changed (${p0} → ${p1} points)`);
    expect(r1 > r0, 'no data was collected while paused');
    await page.click('#plots-pause');
    expect((await page.getAttribute('#plots-pause', 'data-paused')) === 'false', 'plots did not resume');
  });

  await check('scenario picker and the run downloads', async () => {
    const options = await page.$$eval('#scenario-select option', (os2) => os2.map((o) => o.value));
    const listed = (await server.get('/api/scenarios')).scenarios.map((s) => s.name);
    expect(JSON.stringify(options) === JSON.stringify(listed) && options.includes('hover'), `picker: ${options.join(', ')}`);
    const downloads = await page.evaluate(async () => {
      const csv = await fetch(document.getElementById('download-csv').href);
      const summary = await fetch(document.getElementById('download-summary').href);
      return { csv: csv.status, header: (await csv.text()).split('\n')[0], summary: summary.status, body: await summary.text() };
    });
    expect(downloads.csv === 200 && downloads.header.split(',').length > 10, `log.csv ${downloads.csv}: '${downloads.header.slice(0, 80)}'`);
    expect(downloads.summary === 200 && JSON.parse(downloads.body).scenario === 'hover', `summary.json ${downloads.summary}`);
    const runBefore = await page.textContent('#run-id');
    await page.selectOption('#scenario-select', 'hover');
    await page.click('#scenario-load');
    await until('a new run', async () => (await page.textContent('#run-id')) !== runBefore, { timeoutMs: 10000 });
    await until('the old run\'s events to go', async () => !(await page.$('#events-list li[data-kind=detected]')), { timeoutMs: 5000 });
    await until('healthy lights in the new run', async () => (await page.getAttribute(`#turbines [data-jet=${FAULT_JET}]`, 'data-status')) === '0', { timeoutMs: 5000 });
  });

  await check('kill and restart the server: the page shows "disconnected", then reconnects', async () => {
    await server.kill('SIGKILL');
    log('  server killed');
    await page.waitForSelector('#conn-status[data-state=disconnected]', { timeout: 10000 });
    await page.waitForSelector('#disconnected-banner', { state: 'visible', timeout: 5000 });
    expect(/disconnected/i.test(await page.textContent('#disconnected-banner')), 'banner text');
    expect((await page.textContent('#conn-status')).trim() === 'disconnected', 'status badge text');
    await shot('dashboard-disconnected.png');
    await sleep(1500);  // a few failed reconnection attempts
    expect((await page.getAttribute('#conn-status', 'data-state')) === 'disconnected', 'claims to be connected to a dead server');
    await server.start();
    log('  server restarted on the same port');
    await page.waitForSelector('#conn-status[data-state=connected]', { timeout: 20000 });
    await page.waitForSelector('#disconnected-banner', { state: 'hidden', timeout: 5000 });
    const t0 = await until('telemetry of the new server', async () => {
      const t = await simTime();
      return t !== null && t < 30 ? t : null;  // the restarted run counts from 0 again
    }, { timeoutMs: 15000 });
    await until('the sim time to advance', async () => (await simTime()) > t0 + 0.2);
    const n = await frames();
    await until('video again', async () => (await frames()) >= n + 2, { timeoutMs: 20000 });
    await page.waitForSelector('#turbines[data-count="4"]', { timeout: 5000 });
    expect((await page.$$('#turbines [data-jet]')).length === 4, 'turbine panel after reconnecting');
    await shot('dashboard-reconnected.png');
  });

  await check('no uncaught errors in the page', async () => {
    expect(pageErrors.length === 0, `page errors:\n${pageErrors.join('\n')}`);
  });

  await browser.close();
  browser = null;
  await server.kill('SIGTERM');
  if (!opts.keepRuns) fs.rmSync(runsDir, { recursive: true, force: true });
}

try {
  await main();
} catch (e) {
  results.push({ name: 'setup', ok: false, error: e });
  log(`FAIL  setup: ${e && e.stack ? e.stack : e}`);
  if (server && server.output) log(`server output:\n${server.output.slice(-3000)}`);
} finally {
  if (browser) await browser.close().catch(() => {});
  cleanup();
}
const passed = results.filter((r) => r.ok).length;
const failed = results.length - passed;
log(`done in ${elapsed()} s`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
