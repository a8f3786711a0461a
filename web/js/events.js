// The events list: what happened in the current run, newest first, with the detection latency of every
// detector change: t(detector_status) − applied_t_s of the fault injected on that jet before it.
// Live WebSocket events and GET /api/faults (read after every (re)connection) feed it; entries carry a key
// so that the same happening is listed once whichever way it arrived.

const MAX_ENTRIES = 300;

const fixed = (v, d = 2) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '–');
const keyT = (t) => (typeof t === 'number' ? t.toFixed(4) : 'null');

// statuses 3–5: what fault isolation found
const ISOLATED = { 3: 'RPM sensor fault, turbine healthy', 4: 'degraded', 5: 'stuck' };

export class EventLog {
  constructor(listElement) {
    this.list = listElement;
    this.clear();
  }

  clear() {
    this.entries = [];
    this.keys = new Set();
    this.injections = [];  // {jet, kind, t}: faults applied in this run, in time order
    this.latency = new Map();  // jet name → {detected_s, off_s}
    this.markers = new Map();  // jet name → fault kind currently injected ('' after clear)
    this.dirty = true;
    this.order = 0;
  }

  add(entry) {
    if (entry.key && this.keys.has(entry.key)) return false;
    if (entry.key) this.keys.add(entry.key);
    entry.order = this.order++;
    this.entries.push(entry);
    this.entries.sort((a, b) => (a.t_s ?? 0) - (b.t_s ?? 0) || a.order - b.order);
    while (this.entries.length > MAX_ENTRIES) this.entries.shift();
    this.dirty = true;
    return true;
  }

  // ---- facts -------------------------------------------------------------------------------------------

  faultInjected({ jet_name, fault, applied_t_s, source, fraction }) {
    const key = `fault:${jet_name}:${fault}:${keyT(applied_t_s)}`;
    if (this.keys.has(key)) return;
    this.injections.push({ jet: jet_name, kind: fault, t: applied_t_s, detected: false, off: false });
    this.injections.sort((a, b) => a.t - b.t);
    this.markers.set(jet_name, fault === 'clear' ? '' : fault);
    if (fault === 'clear') this.latency.delete(jet_name);
    const what = fault === 'partial' && typeof fraction === 'number' ? `partial (${fixed(fraction)})` : fault;
    this.add({
      key, t_s: applied_t_s, kind: 'fault_injected', jet: jet_name,
      text: fault === 'clear' ? `${jet_name}: faults cleared` : `${jet_name}: ${what} injected${source ? ` (${source})` : ''}`,
    });
  }

  /** The fault in force on a jet at time t (the last one applied at or before t, unless cleared). */
  faultBefore(jet, t) {
    let found = null;
    for (const f of this.injections) {
      if (f.jet !== jet || f.t > t + 1e-9) continue;
      found = f.kind === 'clear' ? null : f;
    }
    return found;
  }

  detectorChange({ jet_name, status, previous, t_s }) {
    const key = `det:${jet_name}:${status}:${keyT(t_s)}`;
    if (this.keys.has(key)) return;
    // the latency belongs to the first detection (status 1) and the first "off" (status 2) after a fault,
    // as the server counts it (GET /api/faults detection); later changes are listed without one
    const fault = this.faultBefore(jet_name, t_s);
    const lat = this.latency.get(jet_name) || {};
    let kind, text, latency = null;
    if (status === 1) {
      kind = 'detected';
      if (fault && !fault.detected) {
        fault.detected = true;
        latency = t_s - fault.t;
        lat.detected_s = latency;
        text = `${jet_name}: detected after ${fixed(latency)} s`;
      } else {
        text = fault ? `${jet_name}: fault again` : `${jet_name}: detector reports a fault (none injected)`;
      }
    } else if (status === 2) {
      kind = 'off';
      if (fault && !fault.off) {
        fault.off = true;
        latency = t_s - fault.t;
        lat.off_s = latency;
        if (!fault.detected) {
          fault.detected = true;
          lat.detected_s = latency;
        }
        text = `${jet_name}: off after ${fixed(latency)} s`;
      } else {
        text = fault ? `${jet_name}: off again` : `${jet_name}: detector reports off (none injected)`;
      }
    } else if (ISOLATED[status]) {
      // fault isolation (docs/architecture.md "Jet statuses"): a detection too, with what was found
      kind = 'detected';
      const what = ISOLATED[status];
      if (fault && !fault.detected) {
        fault.detected = true;
        latency = t_s - fault.t;
        lat.detected_s = latency;
        text = `${jet_name}: ${what} after ${fixed(latency)} s`;
      } else {
        text = fault ? `${jet_name}: ${what}` : `${jet_name}: detector reports ${what} (none injected)`;
      }
    } else {
      kind = 'healthy';
      text = `${jet_name}: healthy again (detector)`;
    }
    this.latency.set(jet_name, lat);
    this.add({ key, t_s, kind, jet: jet_name, text, latency_s: latency, status, previous });
  }

  note(kind, t_s, text, key) {
    this.add({ key, t_s, kind, text });
  }

  // ---- sources -----------------------------------------------------------------------------------------

  /** A WebSocket event (docs/server.md, "event"). */
  fromEvent(e) {
    switch (e.kind) {
      case 'fault_injected':
        this.faultInjected(e);
        break;
      case 'detector_status':
        this.detectorChange(e);
        break;
      case 'fault_scheduled':
        this.note('info', e.t_s, `${e.fault} scheduled on jet ${e.jet} at ${fixed(e.at_s)} s`, `sched:${e.command_id}`);
        break;
      case 'qp_failure':
        this.note('qp_failure', e.t_s, `QP failure (status ${e.qp_status})`, `qp:${keyT(e.t_s)}`);
        break;
      case 'crash':
        this.note('crash', e.t_s, `crash: ${e.failure_reason || 'survival limit broken'}`, `crash:${keyT(e.t_s)}`);
        break;
      case 'run_finished':
        this.note('finished', e.t_s, `run finished: ${e.why}${e.survived === false ? ' (did not survive)' : ''}`, `fin:${keyT(e.t_s)}`);
        break;
      case 'trajectory': {
        const what = e.maneuver ? `${e.maneuver}${e.duration_s ? ` for ${fixed(e.duration_s, 1)} s` : ''}`
          : `${Array.isArray(e.waypoints) ? e.waypoints.length : '?'} waypoints`;
        this.note('trajectory', e.t_s, `trajectory: ${what}`);
        break;
      }
      case 'paused':
      case 'resumed':
        this.note('sim', e.t_s, e.kind);
        break;
      case 'speed_changed':
        this.note('sim', e.t_s, `speed ${e.speed ?? ''}`);
        break;
      case 'command_dropped':
        this.note('error', e.t_s, `command dropped${e.note ? `: ${e.note}` : ''}`);
        break;
      case 'error':
        this.note('error', e.t_s, `error: ${e.message || ''}`);
        break;
      default:
        break;
    }
  }

  /** GET /api/faults of the current run: applied faults and every detector change. */
  fromFaults(body) {
    const applied = (body.faults || []).filter((f) => f.state === 'applied' && typeof f.applied_t_s === 'number');
    applied.sort((a, b) => a.applied_t_s - b.applied_t_s);
    for (const f of applied) {
      this.faultInjected({ jet_name: f.jet_name, fault: f.kind, applied_t_s: f.applied_t_s, source: f.source, fraction: f.fraction });
    }
    for (const d of body.detector || []) this.detectorChange(d);
  }

  // ---- view --------------------------------------------------------------------------------------------

  render() {
    if (!this.dirty) return;
    this.dirty = false;
    const frag = document.createDocumentFragment();
    for (let i = this.entries.length - 1; i >= 0; i--) {
      const e = this.entries[i];
      const li = document.createElement('li');
      li.dataset.kind = e.kind;
      if (e.jet) li.dataset.jet = e.jet;
      if (typeof e.latency_s === 'number') li.dataset.latencyS = e.latency_s.toFixed(3);
      const t = document.createElement('span');
      t.className = 't';
      t.textContent = typeof e.t_s === 'number' ? `${e.t_s.toFixed(2)} s` : '';
      const text = document.createElement('span');
      text.className = 'text';
      text.textContent = e.text;
      li.append(t, text);
      frag.append(li);
    }
    this.list.replaceChildren(frag);
  }
}
