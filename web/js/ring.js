// Fixed-size column store for the live plots: one Float64Array per signal, written in a circle. Pushing
// never allocates; reading copies the samples of a time window out (NaN becomes null, a gap for uPlot).

export class Ring {
  /** @param {number} columns signals besides time, @param {number} capacity samples kept */
  constructor(columns, capacity) {
    this.capacity = capacity;
    this.t = new Float64Array(capacity);
    this.cols = Array.from({ length: columns }, () => new Float64Array(capacity));
    this.start = 0;  // index of the oldest sample
    this.size = 0;
  }

  clear() {
    this.start = 0;
    this.size = 0;
  }

  lastT() {
    return this.size ? this.t[(this.start + this.size - 1) % this.capacity] : -Infinity;
  }

  /** Appends one sample: time and `columns` values (missing ones as NaN). */
  push(t, values) {
    let i;
    if (this.size < this.capacity) {
      i = (this.start + this.size) % this.capacity;
      this.size += 1;
    } else {
      i = this.start;
      this.start = (this.start + 1) % this.capacity;
    }
    this.t[i] = t;
    for (let c = 0; c < this.cols.length; c++) {
      const v = values[c];
      this.cols[c][i] = v === null || v === undefined ? NaN : v;
    }
  }

  /** Number of samples with t >= t0 (the newest ones). */
  countSince(t0) {
    let lo = 0, hi = this.size;  // binary search over the logical order (t grows)
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.t[(this.start + mid) % this.capacity] < t0) lo = mid + 1;
      else hi = mid;
    }
    return this.size - lo;
  }

  /** Plain arrays of the samples since t0: [t[], col0[], col1[], ...], columns picked by `which`. */
  window(t0, which) {
    const n = this.countSince(t0);
    const first = this.start + this.size - n;
    const t = new Array(n);
    for (let k = 0; k < n; k++) t[k] = this.t[(first + k) % this.capacity];
    const out = [t];
    for (const c of which) {
      const src = this.cols[c];
      const a = new Array(n);
      for (let k = 0; k < n; k++) {
        const v = src[(first + k) % this.capacity];
        a[k] = Number.isNaN(v) ? null : v;
      }
      out.push(a);
    }
    return out;
  }
}
