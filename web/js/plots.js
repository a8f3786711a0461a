// The live plots (uPlot), after the paper's figures, over the last 30 s of simulation time. Data is kept
// in a Ring by the caller; draw() copies the window out and hands it to every chart.

export const WINDOW_S = 30;

/** Column layout of the ring for n jets. */
export function columnsFor(n) {
  return {
    thrust: (k) => k,
    rpmMeas: (k) => n + k,
    rpmRef: (k) => 2 * n + k,
    status: (k) => 3 * n + k,
    linearMomentum: 4 * n,
    angularMomentum: 4 * n + 1,
    joint: 4 * n + 2,
    weight: 4 * n + 3,
    qpSolve: 4 * n + 4,
    count: 4 * n + 5,
  };
}

/** The values of one telemetry frame in ring column order (NaN/null where missing). */
export function sampleOf(frame, n, out) {
  const jets = frame.jets || [];
  for (let k = 0; k < n; k++) {
    const j = jets[k] || {};
    out[k] = j.thrust_N;
    out[n + k] = j.rpm_meas;
    out[2 * n + k] = j.rpm_ref;
    out[3 * n + k] = j.status;
  }
  const e = frame.errors || {};
  out[4 * n] = e.linear_momentum;
  out[4 * n + 1] = e.angular_momentum;
  out[4 * n + 2] = e.joint_rad;
  out[4 * n + 3] = frame.weight_momentum;
  out[4 * n + 4] = frame.qp ? frame.qp.solve_us : null;
  return out;
}

function axisStyle(label) {
  return {
    stroke: '#8b9aa8',
    grid: { stroke: 'rgba(139,154,168,0.14)', width: 1 },
    ticks: { stroke: 'rgba(139,154,168,0.3)', width: 1, size: 4 },
    size: 44,
    label,
    labelSize: 14,
    font: '11px system-ui, sans-serif',
    labelFont: '11px system-ui, sans-serif',
  };
}

export class Plots {
  /**
   * @param {HTMLElement} container
   * @param {any} uPlot the uPlot constructor, or null when it could not be loaded
   * @param {{name: string, short: string, color: string}[]} jets
   */
  constructor(container, uPlot, jets) {
    this.container = container;
    this.uPlot = uPlot;
    this.jets = jets;
    this.cols = columnsFor(jets.length);
    this.charts = [];
    this.paused = false;
    this.build();
  }

  specs() {
    const c = this.cols, jets = this.jets;
    const perJet = (col, extra = {}) => jets.map((j, k) => ({ label: j.short, col: col(k), stroke: j.color, ...extra(j, k) }));
    const U = this.uPlot;
    const stepped = U ? U.paths.stepped({ align: 1 }) : undefined;
    return [
      { id: 'thrust', title: 'Thrust intensities', unit: 'N', series: perJet(c.thrust, () => ({})) },
      {
        id: 'rpm', title: 'Turbine speed', note: 'measured solid, reference dashed', unit: 'kRPM',
        yValues: (u, ticks) => ticks.map((v) => (v / 1000).toFixed(ticks.length > 1 && Math.abs(ticks[1] - ticks[0]) < 1000 ? 1 : 0)),
        series: [
          ...perJet(c.rpmMeas, () => ({})),
          ...perJet(c.rpmRef, (j) => ({ label: `${j.short} ref`, dash: [5, 4], width: 1 })),
        ],
      },
      {
        id: 'status', title: 'Detector status', note: '0 healthy · 1 fault · 2 off · 3 sensor fault · 4 degraded · 5 stuck (jets offset slightly)', unit: '',
        range: [-0.2, 2.4],
        // small vertical offsets so that equal statuses of several jets stay visible
        series: perJet(c.status, (j, k) => ({ paths: stepped, offset: 0.06 * k, width: 2 })),
      },
      {
        id: 'momentum', title: 'Momentum error norm', unit: '',
        series: [
          { label: 'linear (kg·m/s)', col: c.linearMomentum, stroke: '#3fa7ff' },
          { label: 'angular (kg·m²/s)', col: c.angularMomentum, stroke: '#ff9f40' },
        ],
      },
      { id: 'joint', title: 'Joint position error norm', unit: 'rad', series: [{ label: '‖s − s_ref‖', col: c.joint, stroke: '#b48cff' }] },
      {
        id: 'weight', title: 'Momentum weight (scheduling)', unit: '', range: [0, null],
        series: [{ label: 'weight', col: c.weight, stroke: '#35c46a' }],
      },
      { id: 'qp', title: 'QP solve time', unit: 'µs', range: [0, null], series: [{ label: 'solve', col: c.qpSolve, stroke: '#f5d142' }] },
    ];
  }

  build() {
    this.container.textContent = '';
    this.charts = [];
    for (const spec of this.specs()) {
      const box = document.createElement('div');
      box.className = 'plot';
      box.dataset.plot = spec.id;
      box.dataset.points = '0';
      const title = document.createElement('div');
      title.className = 'plot-title';
      title.textContent = spec.title + (spec.unit ? ` (${spec.unit})` : '');
      if (spec.note) {
        const note = document.createElement('span');
        note.className = 'muted';
        note.textContent = ` ${spec.note}`;
        title.append(note);
      }
      box.append(title);
      const area = document.createElement('div');
      box.append(area);
      this.container.append(box);
      const chart = { spec, box, area, plot: null };
      if (this.uPlot) chart.plot = this.makeChart(spec, area);
      else {
        const missing = document.createElement('div');
        missing.className = 'plot-missing';
        missing.textContent = 'uPlot is not installed: run `npm ci` in web/ (./run.sh does it).';
        area.append(missing);
      }
      this.charts.push(chart);
    }
  }

  makeChart(spec, area) {
    const U = this.uPlot;
    const width = Math.max(200, area.clientWidth || 380);
    const [lo, hi] = spec.range || [null, null];
    const opts = {
      width,
      height: 118,
      pxAlign: false,
      legend: { show: false },
      cursor: { show: true, drag: { x: false, y: false }, points: { show: false } },
      scales: {
        x: {
          time: false,
          range: (u, min, max) => (min === null || max === null ? [0, 1] : [Math.max(max - WINDOW_S, min), Math.max(max, min + 1)]),
        },
        y: {
          range: (u, min, max) => {
            if (min === null || max === null) return [lo ?? 0, hi ?? 1];
            const pad = (max - min) * 0.08 || Math.abs(max) * 0.1 || 1;
            return [lo ?? min - pad, hi ?? max + pad];
          },
        },
      },
      axes: [axisStyle(null), { ...axisStyle(null), ...(spec.yValues ? { values: spec.yValues } : {}) }],
      series: [
        { label: 't (s)' },
        ...spec.series.map((s) => ({
          label: s.label,
          stroke: s.stroke,
          width: s.width ?? 1.5,
          dash: s.dash,
          paths: s.paths,
          spanGaps: false,
          points: { show: false },
        })),
      ],
    };
    opts.axes[0].size = 24;
    return new U(opts, [[], ...spec.series.map(() => [])], area);
  }

  setPaused(paused) {
    this.paused = paused;
  }

  resize() {
    for (const c of this.charts) {
      if (!c.plot) continue;
      const w = Math.max(200, Math.floor(c.area.clientWidth));
      if (Math.abs(w - c.plot.width) > 1) c.plot.setSize({ width: w, height: c.plot.height });
    }
  }

  /** Redraws every chart from the ring (unless paused). */
  draw(ring) {
    if (this.paused || !ring.size) return;
    const t0 = ring.lastT() - WINDOW_S;
    const all = [];
    for (let k = 0; k < this.cols.count; k++) all.push(k);
    const data = ring.window(t0, all);
    const t = data[0];
    for (const c of this.charts) {
      c.box.dataset.points = String(t.length);
      if (!c.plot) continue;
      const series = c.spec.series.map((s) => {
        const column = data[1 + s.col];
        if (!s.offset) return column;
        return column.map((v) => (v === null ? null : v + s.offset));
      });
      c.plot.setData([t, ...series]);
    }
  }
}
