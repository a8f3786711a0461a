// The jetsim dashboard: wires the telemetry connection, the REST calls and the panels together.
// Incoming telemetry only updates state (the latest frame, the plot ring); everything visible is drawn
// on requestAnimationFrame from that state, so the page never queues work behind the network.

import { Api } from './api.js';
import { Connection } from './connection.js';
import { EventLog } from './events.js';
import { Replay, parseLog } from './replay.js';
import { Ring } from './ring.js';
import { Plots, columnsFor, sampleOf, WINDOW_S } from './plots.js';
import { TurbinePanel } from './turbines.js';
import { View } from './view.js';
import { installShortcuts } from './shortcuts.js';

const TELEMETRY_RATE_HZ = 30;
const PLOT_INTERVAL_MS = 80;  // plots redraw at most ≈12 times per second
const RING_CAPACITY = 8192;  // 30 s at 100 frames per sim second with room to spare
const JET_COLORS = ['#3fa7ff', '#ff6b6b', '#35c46a', '#f5a623', '#c77dff', '#4dd0c8', '#f06292', '#cddc39'];

const $ = (id) => document.getElementById(id);

const api = new Api();
const state = {
  latest: null,  // newest telemetry frame
  frameDirty: false,
  runId: null,
  lastT: -Infinity,
  lastSeq: -Infinity,
  flagsEventWallUs: 0,  // wall time of the newest paused/resumed/finished event
  session: null,
  runDir: '',
  jets: [],  // [{name, short, engine, max_thrust_N, color}]
  paused: false,
  finished: false,
  plotsDirty: false,
  lastPlotDraw: 0,
  sample: [],
  generation: 0,  // bumped per (re)connection, so late answers of an old one are ignored
  replay: null,  // a Replay of an earlier run while one is shown (the live run goes on in `ring`)
};

let ring = new Ring(columnsFor(4).count, RING_CAPACITY);
let plots = null;
let uPlotCtor = null;
let replayRing = null;

const events = new EventLog($('events-list'));
const turbines = new TurbinePanel($('turbines'), (jet, kind) => injectFault(jet, kind));
const view = new View($('view'), $('view-canvas'), $('view-overlay'));
view.onCameraChange = (name) => markCamera(name);

// ---- status line ---------------------------------------------------------------------------------------

let statusTimer = null;
function commandStatus(text, isError = false) {
  const el = $('command-status');
  el.textContent = text;
  el.classList.toggle('error', isError);
  clearTimeout(statusTimer);
  statusTimer = setTimeout(() => {
    el.textContent = '';
  }, isError ? 8000 : 4000);
}

async function command(label, call) {
  try {
    const result = await call();
    commandStatus(`${label}: ok`);
    return result;
  } catch (e) {
    const msg = e && e.status === 401 ? 'the server needs a token (open “token” at the top right)' : e.message || String(e);
    commandStatus(`${label}: ${msg}`, true);
    if (e && e.status === 401) $('token-box').open = true;
    return null;
  }
}

// ---- commands ------------------------------------------------------------------------------------------

function injectFault(jet, kind) {
  const options = {};
  if (kind === 'partial') options.fraction = Number($('fault-fraction').value);
  if (kind === 'rpm_sensor') options.rpm_mode = $('fault-rpm-mode').value;
  return command(`${kind} → ${jet}`, () => api.injectFault(jet, kind, options));
}

function maneuver(name) {
  const duration = Math.min(3600, Math.max(0.1, Number($('maneuver-duration').value) || 2));
  const button = document.querySelector(`[data-maneuver="${name}"]`);
  if (button) {
    button.classList.add('flash');
    setTimeout(() => button.classList.remove('flash'), 250);
  }
  return command(`maneuver ${name}`, () => api.maneuver(name, duration));
}

function sim(action) {
  const body = { action };
  if (action === 'step') body.steps = Math.max(1, Math.min(100000, Math.round(Number($('sim-steps').value) || 1)));
  return command(action, () => api.sim(body));
}

function togglePause() {
  return sim(state.paused ? 'resume' : 'pause');
}

function setSpeed(value) {
  const speed = value === 'max' ? 'max' : Number(value);
  return command(`speed ${value}`, () => api.sim({ speed }));
}

function markCamera(name) {
  for (const b of document.querySelectorAll('#camera-bar button')) b.classList.toggle('active', b.dataset.camera === name);
}

function selectCamera(name) {
  view.setCamera(name);
  markCamera(name);
}

function togglePlots() {
  const paused = !plots || !plots.paused;
  if (plots) plots.setPaused(paused);
  const b = $('plots-pause');
  b.dataset.paused = String(paused);
  b.textContent = paused ? 'resume plots' : 'pause plots';
  state.plotsDirty = true;
}

// ---- session (jets, joints, scenarios), loaded on every (re)connection and run change -----------------

function shortName(name) {
  return name.replace(/_jet_turbine$/, '').replace(/_turbine$/, '');
}

async function loadSession(gen) {
  const [session, jets] = await Promise.all([api.session(), api.jets()]);
  if (gen !== state.generation) return;
  state.session = session;
  const list = jets.jets.map((j, k) => ({
    name: j.name,
    short: shortName(j.name),
    engine: j.engine,
    max_thrust_N: j.max_thrust_N,
    color: JET_COLORS[k % JET_COLORS.length],
  }));
  const changed = list.length !== state.jets.length || list.some((j, k) => j.name !== state.jets[k].name);
  state.jets = list;
  turbines.setJets(list);
  if (changed || !plots) buildPlots();
  $('jet-key').replaceChildren(...list.map((j) => {
    const s = document.createElement('span');
    s.style.setProperty('--c', j.color);
    s.textContent = j.short;
    return s;
  }));
  // a run is told apart by its directory too: a restarted server counts run ids from 1 again
  if (state.runId !== session.run_id || (state.runDir && state.runDir !== session.run_dir)) startRun(session.run_id);
  state.runDir = session.run_dir;
  if (state.latest && state.latest.run_id === session.run_id) turbines.update(state.latest);  // paused: no frame comes
  $('run-id').textContent = String(session.run_id);
  $('scenario-name').textContent = session.scenario;
  await loadFaults(gen);
}

async function loadFaults(gen) {
  const faults = await api.faults();
  if (gen !== state.generation || faults.run_id !== state.runId) return;
  events.fromFaults(faults);
  syncEventState();
}

async function loadScenarios(gen) {
  const body = await api.scenarios();
  if (gen !== state.generation) return;
  const select = $('scenario-select');
  const previous = select.value;
  select.replaceChildren(...body.scenarios.map((s) => {
    const o = document.createElement('option');
    o.value = s.name;
    o.textContent = s.name;
    o.title = [s.description, s.duration_s ? `${s.duration_s} s` : '', s.faults ? `${s.faults} fault(s)` : ''].filter(Boolean).join(' · ');
    return o;
  }));
  select.value = body.scenarios.some((s) => s.name === previous) ? previous : body.current;
}

function buildPlots() {
  ring = new Ring(columnsFor(state.jets.length).count, RING_CAPACITY);
  state.sample = new Array(columnsFor(state.jets.length).count);
  const wasPaused = plots ? plots.paused : false;
  plots = new Plots($('plots'), uPlotCtor, state.jets);
  plots.setPaused(wasPaused);
}

/** A new run (start, reset, load, or a restarted server): forget the old run's plots and events. */
function startRun(runId) {
  state.runId = runId;
  state.lastT = -Infinity;
  state.finished = false;
  state.runEnd = null;
  state.flagsEventWallUs = 0;
  ring.clear();
  if (!state.replay) events.clear();  // a replay's events stay until it ends (exitReplay reloads the live ones)
  turbines.setJets(state.jets);
  state.plotsDirty = true;
}

// ---- telemetry and events ------------------------------------------------------------------------------

function onTelemetry(frame) {
  // a new run, or a restarted server (seq only grows over a server's lifetime)
  const restarted = frame.seq < state.lastSeq;
  state.lastSeq = frame.seq;
  if (frame.run_id !== state.runId || frame.t_s < state.lastT - 1e-9 || restarted) {
    const known = state.runId !== null;
    startRun(frame.run_id);
    if (known) refresh();  // a run we have not loaded: its jets, faults, scenario
  }
  state.latest = frame;
  state.frameDirty = true;
  // paused/finished also come as events; a frame published before such an event must not undo it
  if (!(frame.wall_unix_us < state.flagsEventWallUs)) {
    state.paused = !!frame.paused;
    state.finished = !!frame.finished;
  }
  if (state.jets.length && frame.t_s > state.lastT) {
    ring.push(frame.t_s, sampleOf(frame, state.jets.length, state.sample));
    state.lastT = frame.t_s;
    state.plotsDirty = true;
  }
}

function syncEventState() {
  for (const j of state.jets) {
    turbines.setMarker(j.name, events.markers.get(j.name) || '');
    turbines.setLatency(j.name, events.latency.get(j.name) || {});
  }
}

function onEvent(e) {
  if (state.replay) return;  // the live run's state is reloaded when the replay ends (exitReplay)
  if (e.kind === 'scenario_loaded') {
    startRun(e.run_id);
    events.note('run', e.t_s, `run ${e.run_id} started (${e.reason}): ${e.run && e.run.scenario ? e.run.scenario : ''}`);
    refresh();
    return;
  }
  if (e.kind === 'connected') return;
  if (typeof e.run_id === 'number' && state.runId !== null && e.run_id !== state.runId) return;  // an old run's
  events.fromEvent(e);
  if (e.kind === 'detector_status') turbines.statusEvent(e.jet_name, e.status, e.t_s);
  if (e.kind === 'paused' || e.kind === 'resumed' || e.kind === 'crash' || e.kind === 'run_finished') {
    state.flagsEventWallUs = e.wall_unix_us || 0;
  }
  if (e.kind === 'paused') state.paused = true;
  if (e.kind === 'resumed') state.paused = false;
  state.frameDirty = true;  // the header shows paused/finished from events too (no frames come while paused)
  if (e.kind === 'crash' || e.kind === 'run_finished') {
    state.finished = true;
    state.runEnd = e;
  }
  syncEventState();
}

/** The latest frame and the paused/finished flags, for a page that (re)connects to a paused run. */
async function loadStatus(gen) {
  const frame = await api.state();
  if (gen !== state.generation) return;
  if (frame && typeof frame.t_s === 'number' && (!state.latest || frame.seq > state.lastSeq)) onTelemetry(frame);
  const health = await api.get('/api/health');
  if (gen !== state.generation) return;
  state.paused = !!health.paused;
  state.finished = !!health.finished;
  state.frameDirty = true;
}

/**
 * The run's last WINDOW_S seconds from the server (GET /api/runs/current/history), for a page opened mid-run
 * or after it (web/README.md "History"); frames that arrived live meanwhile stay after them.
 */
async function backfill(gen) {
  const h = await api.get(`/api/runs/current/history?seconds=${WINDOW_S}`);
  if (gen !== state.generation || h.run_id !== state.runId || h.jets !== state.jets.length || !h.t_s.length) return;
  const width = columnsFor(state.jets.length).count;
  const live = ring.window(-Infinity, [...Array(width).keys()]);
  const lastHistory = h.t_s[h.t_s.length - 1];
  ring.clear();
  for (let i = 0; i < h.t_s.length; i++) ring.push(h.t_s[i], h.rows[i]);
  const row = new Array(width);
  for (let i = 0; i < live[0].length; i++) {
    if (!(live[0][i] > lastHistory)) continue;
    for (let c = 0; c < width; c++) row[c] = live[c + 1][i];
    ring.push(live[0][i], row);
  }
  state.lastT = Math.max(state.lastT, ring.lastT());
  state.backfilled = h.t_s.length;
  state.plotsDirty = true;
}

function refresh() {
  const gen = state.generation;
  loadStatus(gen).catch((e) => commandStatus(`state: ${e.message}`, true));
  loadSession(gen)
    .then(() => backfill(gen))
    .catch((e) => commandStatus(`session: ${e.message}`, true));
  loadScenarios(gen).catch((e) => commandStatus(`scenarios: ${e.message}`, true));
}

// ---- connection state ----------------------------------------------------------------------------------

function showConnection(s, detail) {
  const badge = $('conn-status');
  badge.dataset.state = s;
  badge.textContent = s === 'connected' ? 'connected' : s === 'connecting' ? 'connecting…' : 'disconnected';
  const banner = $('disconnected-banner');
  banner.hidden = s !== 'disconnected';
  document.body.classList.toggle('disconnected', s === 'disconnected');
  if (s === 'disconnected') $('disconnected-detail').textContent = `${detail || 'connection lost'}; reconnecting…`;
}

const connection = new Connection(api.websocketUrl(TELEMETRY_RATE_HZ), {
  onState: showConnection,
  onOpen: () => {
    state.generation += 1;
    refresh();
    view.start();
  },
  onClose: () => {
    state.generation += 1;
    view.stop('disconnected');
  },
  onTelemetry,
  onEvent,
});

// ---- run browser ---------------------------------------------------------------------------------------

/** The runs directory's runs (GET /api/runs), newest first, each with a replay button. */
async function loadRuns() {
  const list = $('runs-list');
  const body = await api.get('/api/runs');
  list.replaceChildren(...body.runs.map((r) => {
    const li = document.createElement('li');
    li.dataset.run = r.name;
    li.classList.toggle('failed', r.survived === false);
    const name = document.createElement('span');
    name.className = 'name';
    name.textContent = `${r.started ? r.started.replace('T', ' ') : r.name} · ${r.scenario || '?'}${r.current ? ' (live)' : ''}`;
    name.title = r.name;
    const outcome = document.createElement('span');
    outcome.className = 'outcome';
    outcome.textContent = `${fmt(r.sim_duration_s, 1)} s ${r.survived === true ? 'survived' : r.survived === false ? 'failed' : ''}`;
    const play = document.createElement('button');
    play.className = 'small';
    play.textContent = 'replay';
    play.disabled = !r.log_bytes;
    play.addEventListener('click', () => startReplay(r.name).catch((e) => commandStatus(`replay: ${e.message}`, true)));
    li.append(name, outcome, play);
    return li;
  }));
  if (!body.runs.length) list.replaceChildren(Object.assign(document.createElement('li'), { textContent: 'no runs yet' }));
}

/** Shows an earlier run: its plots and events, and the 3D view of its recorded frames, at a chosen speed. */
async function startReplay(name) {
  const base = `/api/runs/${encodeURIComponent(name)}`;
  const [text, summary] = await Promise.all([
    fetch(`${base}/log.csv`, { cache: 'no-store' }).then((r) => (r.ok ? r.text() : Promise.reject(new Error(`log.csv: HTTP ${r.status}`)))),
    fetch(`${base}/summary.json`, { cache: 'no-store' }).then((r) => (r.ok ? r.json() : {})),
  ]);
  const log = parseLog(text);
  const replay = new Replay(name, log, summary);
  replay.speed = Number($('replay-speed').value) || 1;
  state.replay = replay;
  replayRing = new Ring(columnsFor(log.jets).count, RING_CAPACITY);
  if (log.jets !== state.jets.length) {  // another robot's run: plots with its own jet count
    const jets = Array.from({ length: log.jets }, (_, k) => ({ name: `jet ${k + 1}`, short: `J${k + 1}`, color: JET_COLORS[k % JET_COLORS.length] }));
    plots = new Plots($('plots'), uPlotCtor, jets);
  }
  events.clear();
  for (const f of summary.faults || []) events.note('fault', f.t_s, `${f.kind} on jet ${f.jet} (recorded)`);
  for (const d of summary.detection || []) {
    if (typeof d.status1_t_s === 'number') events.note('detector', d.status1_t_s, `jet ${d.jet}: fault declared (recorded)`);
    if (typeof d.status2_t_s === 'number') events.note('detector', d.status2_t_s, `jet ${d.jet}: off (recorded)`);
  }
  $('replay-name').textContent = name;
  $('replay-scenario').textContent = summary.scenario || '';
  const seek = $('replay-seek');
  seek.min = String(replay.tStart);
  seek.max = String(replay.tEnd);
  $('replay-bar').hidden = false;
  $('runs-box').open = false;
  document.body.classList.add('replaying');
  view.setReplay(replay);
  state.replayLastWall = performance.now();
}

function exitReplay() {
  if (!state.replay) return;
  state.replay = null;
  replayRing = null;
  $('replay-bar').hidden = true;
  document.body.classList.remove('replaying');
  view.setReplay(null);
  buildPlots();  // the live run's jets and ring again
  events.clear();
  state.plotsDirty = true;
  state.frameDirty = true;
  refresh();
}

function drawReplay(now) {
  const r = state.replay;
  r.advance((now - (state.replayLastWall || now)) / 1000);
  state.replayLastWall = now;
  $('replay-t').textContent = fmt(r.t, 2);
  $('replay-play').textContent = r.playing ? 'pause' : 'play';
  const seek = $('replay-seek');
  if (document.activeElement !== seek) seek.value = String(r.t);
  if (plots && !plots.paused && now - state.lastPlotDraw >= PLOT_INTERVAL_MS) {
    state.lastPlotDraw = now;
    r.fill(replayRing, WINDOW_S);
    plots.draw(replayRing);
  }
}

// ---- drawing -------------------------------------------------------------------------------------------

const fmt = (v, d) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '–');

function drawHeader(f) {
  $('sim-time').textContent = fmt(f.t_s, 2);
  const simState = $('sim-state');
  const s = state.finished ? 'finished' : state.paused ? 'paused' : 'running';
  if (simState.dataset.state !== s) {
    simState.dataset.state = s;
    simState.textContent = `${s}`;
  }
  simState.title = `speed ${f.speed}`;
  const speed = $('sim-speed');
  const value = String(f.speed);
  if (document.activeElement !== speed && speed.value !== value && [...speed.options].some((o) => o.value === value)) speed.value = value;
  $('sim-pause').disabled = state.paused || state.finished;
  $('sim-resume').disabled = !state.paused || state.finished;
  const c = f.com_ref_m;
  $('com-ref').textContent = Array.isArray(c) ? `x ${fmt(c[0], 2)} y ${fmt(c[1], 2)} z ${fmt(c[2], 2)} m` : '–';
  $('com-ref').dataset.value = Array.isArray(c) ? c.join(',') : '';
  const banner = $('run-banner');
  if (state.finished) {
    const end = state.runEnd;
    const crashed = end && (end.kind === 'crash' || end.survived === false);
    banner.hidden = false;
    banner.classList.toggle('crash', !!crashed);
    banner.textContent = crashed
      ? `The robot did not survive${end.failure_reason ? ` (${end.failure_reason})` : ''}: reset or load a scenario.`
      : 'The run is finished: reset or load a scenario.';
  } else if (!banner.hidden) {
    banner.hidden = true;
    state.runEnd = null;
  }
}

function frameLoop(now) {
  if (state.frameDirty && state.latest) {
    state.frameDirty = false;
    drawHeader(state.latest);
    turbines.update(state.latest);
    if (Array.isArray(state.latest.rpy_deg)) view.yawDeg = state.latest.rpy_deg[2] || 0;
    view.simPaused = state.paused || state.finished;
  }
  view.draw();
  $('camera-readout').textContent = view.describe();
  if (state.replay) {
    drawReplay(now);
  } else if (plots && state.plotsDirty && !plots.paused && now - state.lastPlotDraw >= PLOT_INTERVAL_MS) {
    state.plotsDirty = false;
    state.lastPlotDraw = now;
    plots.draw(ring);
  }
  events.render();
  requestAnimationFrame(frameLoop);
}

// ---- wiring --------------------------------------------------------------------------------------------

function wire() {
  for (const b of document.querySelectorAll('[data-maneuver]')) b.addEventListener('click', () => maneuver(b.dataset.maneuver));
  for (const b of document.querySelectorAll('#camera-bar button')) b.addEventListener('click', () => selectCamera(b.dataset.camera));
  $('sim-pause').addEventListener('click', () => sim('pause'));
  $('sim-resume').addEventListener('click', () => sim('resume'));
  $('sim-step').addEventListener('click', () => sim('step'));
  $('sim-reset').addEventListener('click', () => sim('reset'));
  $('sim-speed').addEventListener('change', (e) => setSpeed(e.target.value));
  $('plots-pause').addEventListener('click', togglePlots);
  $('events-clear').addEventListener('click', () => {
    events.entries = [];
    events.dirty = true;
  });
  $('scenario-load').addEventListener('click', () => {
    const name = $('scenario-select').value;
    if (name) command(`load ${name}`, () => api.loadScenario(name));
  });
  const fraction = $('fault-fraction');
  const showFraction = () => {
    $('fault-fraction-value').textContent = Number(fraction.value).toFixed(2);
  };
  fraction.addEventListener('input', showFraction);
  showFraction();
  const token = $('token-input');
  token.value = api.token;
  token.addEventListener('change', () => api.setToken(token.value.trim()));
  installShortcuts({
    maneuver,
    togglePause,
    step: () => sim('step'),
    togglePlots,
    camera: selectCamera,
  });
  new ResizeObserver(() => plots && plots.resize()).observe($('plots'));
  $('runs-box').addEventListener('toggle', () => {
    if ($('runs-box').open) loadRuns().catch((e) => commandStatus(`runs: ${e.message}`, true));
  });
  $('replay-exit').addEventListener('click', exitReplay);
  $('replay-play').addEventListener('click', () => {
    const r = state.replay;
    if (!r) return;
    if (!r.playing && r.t >= r.tEnd) r.seek(r.tStart);  // at the end, play starts over
    r.playing = !r.playing;
    view.poke();
  });
  $('replay-speed').addEventListener('change', (e) => {
    if (state.replay) state.replay.speed = Number(e.target.value) || 1;
  });
  $('replay-seek').addEventListener('input', (e) => {
    if (!state.replay) return;
    state.replay.seek(Number(e.target.value));
    state.lastPlotDraw = 0;
    view.poke();
  });
}

async function main() {
  wire();
  try {
    uPlotCtor = (await import('../node_modules/uplot/dist/uPlot.esm.js')).default;
  } catch (e) {
    console.warn('uPlot could not be loaded (npm ci in web/):', e);
    uPlotCtor = null;
  }
  requestAnimationFrame(frameLoop);
  connection.start();
}

// for the browser tests and the curious: read-only views of the state
window.jetsim = {
  state,
  events,
  get ring() {
    return ring;
  },
  get replayRing() {
    return replayRing;
  },
  view,
  connection,
  WINDOW_S,
};

main();
