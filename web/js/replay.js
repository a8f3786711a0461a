// An earlier run replayed in the dashboard (web/README.md "Run browser"): its log.csv read into the plots' ring
// layout (plots.js columnsFor), a clock that runs at a chosen speed over the recorded time, and the window of
// rows the plots show at that time. The 3D view asks the server for the recorded frame at the clock's time.

import { columnsFor } from './plots.js';

/** log.csv text → {jets, t: Float64Array, rows: Float64Array[]} in the ring's column order (NaN when absent). */
export function parseLog(text) {
  const lines = text.split('\n');
  const header = lines[0].split(',');
  const at = new Map(header.map((name, i) => [name, i]));
  let jets = 0;
  while (at.has(`thrust_N_${jets + 1}`)) jets += 1;
  if (!at.has('t_s') || jets === 0) throw new Error('not a jetsim log (no t_s or thrust_N_1 column)');
  const c = columnsFor(jets);
  const source = new Array(c.count).fill(-1);
  for (let k = 0; k < jets; k++) {
    source[c.thrust(k)] = at.get(`thrust_N_${k + 1}`);
    source[c.rpmMeas(k)] = at.get(`rpm_meas_${k + 1}`) ?? -1;
    source[c.rpmRef(k)] = at.get(`rpm_ref_${k + 1}`) ?? -1;
    source[c.status(k)] = at.get(`status_${k + 1}`) ?? -1;
  }
  source[c.linearMomentum] = at.get('linear_momentum_error') ?? -1;
  source[c.angularMomentum] = at.get('angular_momentum_error') ?? -1;
  source[c.joint] = at.get('joint_error_rad') ?? -1;
  source[c.weight] = at.get('weight_momentum') ?? -1;
  source[c.qpSolve] = at.get('qp_solve_us') ?? -1;
  const tCol = at.get('t_s');
  const t = [];
  const rows = [];
  for (let i = 1; i < lines.length; i++) {
    if (!lines[i]) continue;
    const cells = lines[i].split(',');
    if (cells.length < header.length) continue;  // a row still being written
    t.push(Number(cells[tCol]));
    const row = new Float64Array(c.count);
    for (let j = 0; j < c.count; j++) row[j] = source[j] >= 0 ? Number(cells[source[j]]) : NaN;
    rows.push(row);
  }
  if (!t.length) throw new Error('the log has no rows');
  return { jets, t: Float64Array.from(t), rows };
}

export class Replay {
  /** @param {string} name the run's directory name, @param {{jets, t, rows}} log from parseLog */
  constructor(name, log, summary) {
    this.name = name;
    this.log = log;
    this.summary = summary || {};
    this.tStart = log.t[0];
    this.tEnd = log.t[log.t.length - 1];
    this.t = this.tStart;
    this.speed = 1;
    this.playing = true;
  }

  /** Moves the clock on by `dtWall` seconds of wall time at the chosen speed; stops at the end. */
  advance(dtWall) {
    if (!this.playing) return;
    this.t = Math.min(this.tEnd, this.t + dtWall * this.speed);
    if (this.t >= this.tEnd) this.playing = false;
  }

  seek(t) {
    this.t = Math.max(this.tStart, Math.min(this.tEnd, t));
  }

  /** Index of the last row at or before `t`. */
  indexAt(t) {
    let lo = 0, hi = this.log.t.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.log.t[mid] <= t) lo = mid + 1;
      else hi = mid;
    }
    return Math.max(0, lo - 1);
  }

  /** Fills `ring` with the rows of [t − windowS, t]. */
  fill(ring, windowS) {
    ring.clear();
    const last = this.indexAt(this.t);
    for (let i = this.indexAt(this.t - windowS); i <= last; i++) ring.push(this.log.t[i], this.log.rows[i]);
  }
}
