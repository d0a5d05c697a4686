// Axes shared by every plot and chart: round ticks on a linear axis, decades on a logarithmic one,
// padded ranges, and how often a label fits. Pure functions: no DOM, no canvas.

import { formatTick, superscript } from "./format.js";

const NICE = [1, 2, 2.5, 5, 10];
const EPS = 1e-9;

/**
 * About `count` round tick values covering [lo, hi], `step` apart.
 * @param {number} lo
 * @param {number} hi
 * @param {number} count
 * @returns {{ticks: number[], step: number, log?: boolean}}
 */
export function niceTicks(lo, hi, count) {
  const span = hi - lo;
  if (!(span > 0)) return { ticks: [lo], step: 1 };
  const raw = span / Math.max(1, count);
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = power * /** @type {number} */ (NICE.find((n) => n * power >= raw * 0.999)); // 10 always fits
  const ticks = [];
  const first = Math.ceil(lo / step - EPS) * step;
  for (let v = first; v <= hi + step * EPS; v += step) ticks.push(Math.abs(v) < step * EPS ? 0 : v);
  return { ticks, step };
}

/**
 * The decades [a, b] (exponents of ten) from below `lo` to above `hi`; a power of ten is its own bound.
 * @param {number} lo
 * @param {number} hi
 * @returns {[number, number]}
 */
export function decades(lo, hi) {
  // + 0 turns a -0 (the ceiling of a small negative) into 0.
  return [Math.floor(Math.log10(lo) + EPS) + 0, Math.ceil(Math.log10(hi) - EPS) + 0];
}

/**
 * The smallest and largest positive finite values, or null when there is none.
 * @param {Iterable<number>} values
 * @returns {[number, number] | null}
 */
export function positiveExtent(values) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (!(v > 0) || !Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return lo === Infinity ? null : [lo, hi];
}

/**
 * The decades [a, b] that cover the positive finite values, at least one decade wide ([0, 1] for none).
 * @param {Iterable<number>} values
 * @returns {[number, number]}
 */
export function decadeRange(values) {
  const extent = positiveExtent(values);
  if (!extent) return [0, 1];
  const [a, b] = decades(...extent);
  return [a, b <= a ? a + 1 : b];
}

/**
 * The range a plot shows for data from lo to hi: 5 % padding on a linear axis (a flat line gets ±10 %),
 * whole decades on a logarithmic one (widened by a decade each way when the data sit inside one).
 * @param {number} lo
 * @param {number} hi
 * @param {boolean} log
 * @returns {[number, number]}
 */
export function paddedRange(lo, hi, log) {
  if (!Number.isFinite(lo) || !Number.isFinite(hi)) return log ? [1e-12, 1] : [-1, 1];
  if (log) {
    let [a, b] = decades(lo, hi);
    if (b - a < 1) {
      a -= 1;
      b += 1;
    }
    return [10 ** a, 10 ** b];
  }
  if (lo === hi) {
    const d = lo === 0 ? 1 : Math.abs(lo) * 0.1;
    return [lo - d, hi + d];
  }
  const pad = (hi - lo) * 0.05;
  return [lo - pad, hi + pad];
}

/**
 * Every how many decades (or ticks) a label fits, when `pixels` span `count` of them and a label needs `room` pixels.
 * @param {number} count
 * @param {number} pixels
 * @param {number} room
 * @returns {number}
 */
export function labelStride(count, pixels, room) {
  return Math.max(1, Math.ceil((count * room) / Math.max(1, pixels)));
}

/**
 * Powers of ten from lo to hi (a logarithmic range), at most about `count` of them.
 * @param {number} lo
 * @param {number} hi
 * @param {number} count
 * @returns {{ticks: number[], step: number, log: boolean}}
 */
export function logTicks(lo, hi, count) {
  const a = Math.round(Math.log10(lo));
  const b = Math.round(Math.log10(hi));
  const every = Math.max(1, Math.ceil((b - a) / Math.max(1, count)));
  const ticks = [];
  for (let e = a; e <= b; e += every) ticks.push(10 ** e);
  return { ticks, step: every, log: true };
}

/**
 * "10⁻³" for the exponent -3.
 * @param {number} exponent
 * @returns {string}
 */
export function decadeLabel(exponent) {
  return `10${superscript(exponent)}`;
}

/**
 * The label of a tick: a power of ten on a logarithmic axis, else a round number `step` apart from its neighbours.
 * @param {number} value
 * @param {number} step
 * @param {boolean} [log]
 * @returns {string}
 */
export function tickLabel(value, step, log = false) {
  return log ? decadeLabel(Math.round(Math.log10(value))) : formatTick(value, step);
}
