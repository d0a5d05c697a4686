// A /simulate answer as the page holds it: typed arrays on the shared time grid (a fixed-step method coarser
// than that grid on its own steps, every `every`-th time of it), one entry per method with its colour from
// the catalogue, the truth the errors are measured against, and the series the plots draw.
// Pure: no DOM. Every number is the service's; the page computes no physics of its own.

import { t } from "./i18n.js";

/** @import { Series } from "./plot.js" */

/** The energy terms every method carries with energy_terms=true, by the key the energy plot uses. */
export const ENERGY_TERMS = {
  kinetic: "kinetic_energy_j",
  potential: "potential_energy_j",
  dissipated: "dissipated_energy_j",
  total: "energy_j",
  error: "energy_error_j",
};

/** How each energy term reads in the legend: the drag's work along the true motion, the method's error apart. */
export const ENERGY_LABELS = {
  kinetic: t("js.energy.kinetic"),
  potential: t("js.energy.potential"),
  dissipated: t("js.energy.dissipated"),
  total: t("js.energy.total"),
  error: t("js.energy.error"),
};
const ENERGY_DASHES = { total: [6, 4], error: [2, 3] };

/**
 * A JSON array of numbers (null where a value is missing, e.g. after divergence) as a Float64Array with NaN.
 * @param {ArrayLike<number | null | undefined> | null | undefined} values
 * @returns {Float64Array}
 */
export function toArray(values) {
  const out = new Float64Array(values?.length ?? 0);
  for (let k = 0; k < out.length; k++) {
    const v = /** @type {ArrayLike<number | null | undefined>} */ (values)[k]; // none: no k
    out[k] = v === null || v === undefined ? NaN : v;
  }
  return out;
}

/**
 * A method's times: its own `t_s` (every `every`-th sample of the shared grid t) or the shared grid.
 * @param {Float64Array} t the shared grid
 * @param {any} result a method's result in the answer
 * @returns {{t: Float64Array, every: number}}
 */
export function ownGrid(t, result) {
  if (!Array.isArray(result.t_s) || result.t_s.length < 2) return { t, every: 1 };
  return { t: toArray(result.t_s), every: Math.round((t.length - 1) / (result.t_s.length - 1)) };
}

/**
 * The run on screen, as `readRun` makes it of an answer of /simulate.
 * @typedef {ReturnType<typeof readRun>} Run
 */
/** @typedef {Run["methods"][number]} RunMethod */

/**
 * The run on screen, from an answer of /simulate and the catalogue.
 * @param {any} data the answer of /simulate
 * @param {import("./catalogue.js").Catalogue} catalogue
 */
export function readRun(data, catalogue) {
  const p = data.parameters;
  const s = data.system;
  const t = toArray(data.t_s);
  const methods = Object.entries(data.results).map(([name, result]) => ({
    name,
    result,
    ...ownGrid(t, result),
    x: toArray(result.x_m),
    v: toArray(result.v_m_per_s),
    color: catalogue.methodColour(name),
    truth: catalogue.isTruth(name),
    diverged: result.diverged,
    energy: /** @type {Record<string, Float64Array> | null} */ (null), // energyTerms reads them on first use
  }));
  // What the errors are measured against: the service says (the drag law's truth).
  const truthName = s.error_reference ?? catalogue.truthOf(p.drag);
  const truth = methods.find((m) => m.name === truthName) ?? null;
  const shown = truth ?? methods.find((m) => m.truth) ?? methods[0];
  return {
    data,
    t,
    methods,
    truth,
    truthName,
    ref: shown.name,
    duration: p.duration_s,
    equilibrium: s.equilibrium_position_m ?? 0,
  };
}

/**
 * The methods in drawing order: the truths last, on top of the methods they judge.
 * @param {Run} run
 * @returns {RunMethod[]}
 */
export function drawingOrder(run) {
  return [...run.methods.filter((m) => !m.truth), ...run.methods.filter((m) => m.truth)];
}

// A method on its own coarser steps is drawn as what it is: markers at its steps, joined by straight lines.
/** @param {RunMethod} m */
const lineStyle = (m) => ({ ...(m.truth ? { dash: [7, 5], width: 2 } : { width: 1.6 }), every: m.every, joined: m.every > 1 });

/**
 * Position against time, one line per method (a diverged one does not set the scale).
 * @param {Run} run
 * @returns {Series[]}
 */
export function positionSeries(run) {
  return drawingOrder(run).map((m) => ({ x: m.t, y: m.x, color: m.color, scale: !m.diverged, ...lineStyle(m) }));
}

/**
 * Velocity against position, one curve per method.
 * @param {Run} run
 * @returns {Series[]}
 */
export function phaseSeries(run) {
  return drawingOrder(run).map((m) => ({ x: m.x, y: m.v, color: m.color, scale: !m.diverged, ...lineStyle(m) }));
}

/**
 * |x − x_truth| of every other method at its own times; [] without the truth.
 * @param {Run} run
 * @returns {Series[]}
 */
export function errorSeries(run) {
  if (!run.truth) return [];
  const xe = run.truth.x;
  return run.methods
    .filter((m) => m !== run.truth)
    .map((m) => {
      const e = new Float64Array(m.x.length);
      for (let k = 0; k < e.length; k++) e[k] = Math.abs(m.x[k] - xe[k * m.every]);
      return { x: m.t, y: e, color: m.color, every: m.every, joined: m.every > 1 };
    });
}

/**
 * A method's energy terms as the service sent them ({kinetic, potential, dissipated, total}), or null if it sent none.
 * @param {RunMethod} method
 * @returns {Record<string, Float64Array> | null}
 */
export function energyTerms(method) {
  if (method.energy) return method.energy;
  const r = method.result;
  if (!Object.values(ENERGY_TERMS).every((key) => Array.isArray(r[key]))) return null;
  method.energy = Object.fromEntries(Object.entries(ENERGY_TERMS).map(([term, key]) => [term, toArray(r[key])]));
  return method.energy;
}

/**
 * The energy plot of one method: a line per term, the total dashed; [] when the answer has no energy terms.
 * @param {Run} run
 * @param {RunMethod} method
 * @param {Record<string, string>} colours
 * @returns {Series[]}
 */
export function energySeries(run, method, colours) {
  const terms = energyTerms(method);
  if (!terms) return [];
  return Object.keys(ENERGY_TERMS).map((term) => ({
    x: method.t,
    y: terms[term],
    every: method.every,
    color: colours[term],
    width: term === "total" ? 2 : 1.6,
    dash: ENERGY_DASHES[term] ?? [],
  }));
}

/**
 * `viscospring-<fluid>-<drag law>-<date>`, the name the service gives the run's CSV (ids and the UTC day: safe in a file name).
 * @param {any} parameters the request's, as the service echoes them
 * @param {Date} [day]
 * @returns {string}
 */
export function runFileName(parameters, day = new Date()) {
  const fluid = parameters.fluid?.id ?? "custom";
  return `viscospring-${fluid}-${parameters.drag ?? "stokes"}-${day.toISOString().slice(0, 10)}`;
}
