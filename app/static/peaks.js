// The peak picker: successive maxima of x(t) about the rest position, read off the samples like a ruler, and the
// period and logarithmic decrement they give. Pure: no DOM. It reads the service's samples; the theory to set
// beside the reading is the service's too (system.damped_period_s, system.logarithmic_decrement).

/** Excursions smaller than this share of the largest one are taken for the solver's noise, not for a swing. */
export const NOISE = 1e-6;

/**
 * The vertex of the parabola through three samples (t0, y0), (t1, y1), (t2, y2), t0 < t1 < t2, where y1 is the
 * largest: {t, y}. The middle sample itself when the three are not concave.
 * @param {number} t0
 * @param {number} y0
 * @param {number} t1
 * @param {number} y1
 * @param {number} t2
 * @param {number} y2
 * @returns {{t: number, y: number}}
 */
export function vertex(t0, y0, t1, y1, t2, y2) {
  const d1 = (y1 - y0) / (t1 - t0);
  const d2 = (y2 - y1) / (t2 - t1);
  const a = (d2 - d1) / (t2 - t0);
  if (!(a < 0)) return { t: t1, y: y1 };
  const t = Math.min(t2, Math.max(t0, (t0 + t1) / 2 - d1 / (2 * a)));
  return { t, y: y0 + d1 * (t - t0) + a * (t - t0) * (t - t1) };
}

/**
 * The successive maxima of x(t) on one side of the rest position `equilibrium`: one per swing to that side (a swing
 * is a run of samples between two crossings of the rest position), at the vertex of the parabola through the
 * largest sample of the swing and its two neighbours. The side is the one of the largest excursion (the release,
 * usually). A swing whose largest sample is the first or the last one (the release at rest, a run cut short) gives
 * no peak; samples after the first missing one (a diverged method) are not read.
 * Returns [{t, x, amplitude}] (amplitude: |x − equilibrium| at the peak).
 * @param {ArrayLike<number>} t
 * @param {ArrayLike<number>} x
 * @param {number} [equilibrium]
 * @returns {{t: number, x: number, amplitude: number}[]}
 */
export function findPeaks(t, x, equilibrium = 0) {
  let n = Math.min(t.length, x.length);
  for (let k = 0; k < n; k++) {
    if (!Number.isFinite(x[k]) || !Number.isFinite(t[k])) {
      n = k;
      break;
    }
  }
  let largest = 0;
  let side = 1;
  for (let k = 0; k < n; k++) {
    const d = x[k] - equilibrium;
    if (Math.abs(d) > largest) {
      largest = Math.abs(d);
      side = d < 0 ? -1 : 1;
    }
  }
  if (!(largest > 0) || n < 3) return [];
  const floor = largest * NOISE;
  const peaks = [];
  let best = -1; // the largest sample of the swing under way on the chosen side, -1 between swings
  const close = () => {
    if (best > 0 && best < n - 1) {
      const d = (k) => side * (x[k] - equilibrium);
      if (d(best) > floor) {
        const top = vertex(t[best - 1], d(best - 1), t[best], d(best), t[best + 1], d(best + 1));
        peaks.push({ t: top.t, x: equilibrium + side * top.y, amplitude: top.y });
      }
    }
    best = -1;
  };
  for (let k = 0; k < n; k++) {
    const d = side * (x[k] - equilibrium);
    if (d > 0) {
      if (best < 0 || d > side * (x[best] - equilibrium)) best = k;
    } else close();
  }
  // A swing still under way at the end of the run counts if its largest sample is not the last.
  close();
  return peaks;
}

/**
 * The mean and the sample standard deviation (0 for a single value) of a list of numbers.
 * @param {number[]} values
 * @returns {Spread}
 */
export function meanAndSpread(values) {
  const n = values.length;
  if (!n) return { mean: NaN, spread: NaN, count: 0 };
  const mean = values.reduce((s, v) => s + v, 0) / n;
  const spread = n > 1 ? Math.sqrt(values.reduce((s, v) => s + (v - mean) ** 2, 0) / (n - 1)) : 0;
  return { mean, spread, count: n };
}

/**
 * @typedef {{mean: number, spread: number, count: number}} Spread
 */
/**
 * @typedef {{oscillating: false, count: number, period: null, decrement: null}
 *   | {oscillating: true, count: number, period: Spread, decrement: Spread}} PeakMeasures
 */

/**
 * What the peaks measure: the period (the mean spacing of successive peaks, with its spread) and the logarithmic
 * decrement (the mean of ln(A_n / A_{n+1})); `oscillating: false` with fewer than two peaks.
 * @param {{t: number, amplitude: number}[]} peaks
 * @returns {PeakMeasures}
 */
export function measurePeaks(peaks) {
  if (peaks.length < 2) return { oscillating: false, count: peaks.length, period: null, decrement: null };
  const spacings = [];
  const ratios = [];
  for (let k = 1; k < peaks.length; k++) {
    spacings.push(peaks[k].t - peaks[k - 1].t);
    ratios.push(Math.log(peaks[k - 1].amplitude / peaks[k].amplitude));
  }
  return { oscillating: true, count: peaks.length, period: meanAndSpread(spacings), decrement: meanAndSpread(ratios) };
}

/**
 * The peaks of a method's x(t) and what they measure: {peaks, oscillating, count, period, decrement}.
 * @param {ArrayLike<number>} t
 * @param {ArrayLike<number>} x
 * @param {number} [equilibrium]
 * @returns {PeakMeasures & {peaks: {t: number, x: number, amplitude: number}[]}}
 */
export function readPeaks(t, x, equilibrium = 0) {
  const peaks = findPeaks(t, x, equilibrium);
  return { peaks, ...measurePeaks(peaks) };
}
