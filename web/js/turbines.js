// The turbine panel: per jet a detector status light (0 healthy, 1 fault, 2 off, 3 sensor fault, 4 degraded,
// 5 stuck), the injected-fault
// marker, the thrust bar against the jet's T_max, measured vs reference RPM, the detection latency and the
// fault buttons.

export const FAULT_KINDS = [
  { kind: 'shutdown', label: 'shutdown', title: 'Shut the turbine down (thrust decays at its shutdown rate)' },
  { kind: 'partial', label: 'partial', title: 'Thrust limited to the fraction set above' },
  { kind: 'stuck', label: 'stuck', title: 'Thrust stuck at its current value' },
  { kind: 'rpm_sensor', label: 'rpm sensor', title: 'The RPM sensor fails (freeze or zero, set above)' },
  { kind: 'clear', label: 'clear', title: 'Remove every fault of this jet' },
];

// docs/architecture.md "Jet statuses"
const STATUS_NAMES = ['healthy', 'fault', 'off', 'sensor fault', 'degraded', 'stuck'];

function el(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

const num = (v, d = 0) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '–');

export class TurbinePanel {
  /**
   * @param {HTMLElement} container
   * @param {(jet: string, kind: string) => void} onFault
   */
  constructor(container, onFault) {
    this.container = container;
    this.onFault = onFault;
    this.rows = new Map();
    this.jets = [];
    // per jet: the sim time of the newest detector event, so that an older telemetry frame does not undo it
    this.eventT = new Map();
    this.status = new Map();
  }

  /** @param {{name, engine, max_thrust_N, color}[]} jets */
  setJets(jets) {
    this.jets = jets;
    this.rows.clear();
    this.eventT.clear();
    this.status.clear();
    this.container.textContent = '';
    for (const jet of jets) {
      const row = el('div', 'jet');
      row.dataset.jet = jet.name;
      row.dataset.status = '0';
      row.dataset.fault = '';
      row.style.setProperty('--jet-color', jet.color);

      const head = el('div', 'jet-head');
      const light = el('span', 'status-light');
      light.dataset.statusLight = '';
      light.title = 'detector status';
      const statusName = el('span', 'status-name', 'healthy');
      const marker = el('span', 'fault-marker', '');
      marker.dataset.faultMarker = '';
      marker.title = 'fault injected on this jet';
      head.append(light, el('span', 'jet-name', jet.name), el('span', 'jet-engine', jet.engine || ''), statusName, marker);

      const bar = el('div', 'bar');
      bar.title = `thrust against T_max = ${num(jet.max_thrust_N, 1)} N`;
      const fill = el('div', 'bar-fill');
      const barText = el('span', 'bar-text', `– / ${num(jet.max_thrust_N, 0)} N`);
      bar.append(fill, barText);

      const rpm = el('div', 'rpm');
      const meas = el('b', 'rpm-meas', '–');
      const ref = el('b', 'rpm-ref', '–');
      rpm.append('RPM measured ', meas, ' · reference ', ref);

      const latency = el('div', 'latency', '');
      latency.dataset.latency = '';

      const actions = el('div', 'jet-actions');
      for (const f of FAULT_KINDS) {
        const b = el('button', '', f.label);
        b.dataset.faultKind = f.kind;
        b.title = `${f.title} — ${jet.name}`;
        b.addEventListener('click', () => this.onFault(jet.name, f.kind));
        actions.append(b);
      }
      row.append(head, bar, rpm, latency, actions);
      this.container.append(row);
      this.rows.set(jet.name, { row, light, statusName, marker, fill, barText, meas, ref, latency, jet, last: {} });
    }
    this.container.dataset.count = String(jets.length);
  }

  /** Sets the light from a detector_status event (never dropped, so a short status 1 is seen too). */
  statusEvent(name, status, t) {
    this.eventT.set(name, t);
    this.setStatus(name, status);
  }

  setStatus(name, status) {
    const r = this.rows.get(name);
    if (!r || this.status.get(name) === status) return;
    this.status.set(name, status);
    r.row.dataset.status = String(status);
    r.statusName.textContent = STATUS_NAMES[status] ?? String(status);
  }

  setMarker(name, kind) {
    const r = this.rows.get(name);
    if (!r) return;
    if (r.marker.textContent !== kind) r.marker.textContent = kind ? `injected ${kind}` : '';
    r.row.dataset.fault = kind || '';
  }

  setLatency(name, lat) {
    const r = this.rows.get(name);
    if (!r) return;
    const parts = [];
    if (typeof lat.detected_s === 'number') parts.push(`detected after ${lat.detected_s.toFixed(2)} s`);
    if (typeof lat.off_s === 'number') parts.push(`off after ${lat.off_s.toFixed(2)} s`);
    const text = parts.join(' · ');
    if (r.latency.textContent !== text) r.latency.textContent = text;
  }

  /** Updates the numbers from the latest telemetry frame. */
  update(frame) {
    for (const j of frame.jets || []) {
      const r = this.rows.get(j.name);
      if (!r) continue;
      const t = this.eventT.get(j.name);
      if (t === undefined || frame.t_s >= t) this.setStatus(j.name, j.status);
      const max = r.jet.max_thrust_N || 1;
      const frac = Math.max(0, Math.min(1, (j.thrust_N ?? 0) / max));
      const width = `${(frac * 100).toFixed(1)}%`;
      if (r.last.width !== width) r.fill.style.width = r.last.width = width;
      const barText = `${num(j.thrust_N, 1)} / ${num(max, 0)} N`;
      if (r.last.barText !== barText) r.barText.textContent = r.last.barText = barText;
      const meas = num(j.rpm_meas), ref = num(j.rpm_ref);
      if (r.last.meas !== meas) r.meas.textContent = r.last.meas = meas;
      if (r.last.ref !== ref) r.ref.textContent = r.last.ref = ref;
    }
  }
}
