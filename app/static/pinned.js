// A pinned run beside the current one, as two setups on one bench: its own tank animated on the same clock,
// its x(t) on the position plot and its final states in the table. The pinned answer is kept as the service
// sent it; it is only resampled onto the current run's time grid so that one cursor reads both.

import { locate, sample } from "./canvas.js";
import { formatNumber } from "./format.js";
import { fluidName, t } from "./i18n.js";
import { drawingOrder } from "./run.js";

/** @import { Series } from "./plot.js" */
/** @import { Run } from "./run.js" */
/** @import { Scene } from "./scene.js" */

/**
 * Values `y` on times `tp` read at times `t` by linear interpolation; NaN outside [tp[0], tp[end]].
 * @param {ArrayLike<number>} t
 * @param {ArrayLike<number>} tp
 * @param {ArrayLike<number>} y
 * @returns {Float64Array}
 */
export function resample(t, tp, y) {
  const out = new Float64Array(t.length);
  const loc = [0, 0];
  const end = tp[tp.length - 1];
  for (let k = 0; k < t.length; k++) {
    if (!(t[k] >= tp[0] && t[k] <= end)) {
      out[k] = NaN;
      continue;
    }
    const [i, f] = locate(tp, t[k], loc, loc[0]);
    out[k] = sample(y, i, f);
  }
  return out;
}

/**
 * What sets a run apart, in a line: fluid, sphere and spring, start, drag law (the request's own values).
 * @param {any} p the request's parameters, as the service echoes them
 * @param {(law: string) => string} [dragLabel]
 * @returns {string}
 */
export function setupLabel(p, dragLabel = (law) => law) {
  const unit = (v, u) => `${formatNumber(v, 4)} ${u}`;
  const name = fluidName(p.fluid) || t("js.pinned.custom_fluid");
  const hasTemperature = p.fluid?.temperature_c !== undefined && p.fluid?.temperature_c !== null;
  return [
    hasTemperature ? t("js.pinned.fluid_at", { name, temperature: formatNumber(p.fluid.temperature_c, 4) }) : name,
    `m ${unit(p.mass_kg, "kg")}`,
    `r ${unit(p.radius_m, "m")}`,
    `k ${unit(p.spring_constant_n_per_m, "N/m")}`,
    `x0 ${unit(p.initial_position_m, "m")}`,
    t("js.pinned.drag", { law: dragLabel(p.drag) }),
  ].join(", ");
}

/**
 * @typedef {object} PinnedControls
 * @property {HTMLElement} pin the button that pins and unpins
 * @property {HTMLElement} panel
 * @property {HTMLElement} label
 * @property {HTMLElement} box
 */

export class PinnedRun {
  /** @type {Scene} */ scene;
  /** @type {PinnedControls} */ controls;
  /** @type {(law: string) => string} */ dragLabel;

  /**
   * scene: the pinned tank's Scene; controls: {pin (button), panel, label, box}; dragLabel(id): a drag law's label.
   * @param {Scene} scene
   * @param {PinnedControls} controls
   * @param {(law: string) => string} [dragLabel]
   */
  constructor(scene, controls, dragLabel = (law) => law) {
    Object.assign(this, { scene, controls, dragLabel });
    this.run = null;
    this.loc = [0, 0];
  }

  /**
   * Pin `run` (the run on screen), or unpin when one is pinned. Returns whether a run is pinned now.
   * @param {Run | null} run
   */
  toggle(run) {
    if (this.run || !run) this.clear();
    else this.pin(run);
    return Boolean(this.run);
  }

  /**
   * @param {Run} run
   */
  pin(run) {
    this.run = run;
    const p = run.data.parameters;
    const c = this.controls;
    c.label.textContent = setupLabel(p, this.dragLabel);
    c.panel.hidden = false;
    c.box.classList.toggle("is-vertical", p.orientation === "vertical");
    c.pin.textContent = t("js.pinned.unpin");
    c.pin.setAttribute("aria-pressed", "true");
    this.scene.setData({
      t: run.t,
      radius: p.radius_m,
      fluid: p.fluid,
      ref: run.ref,
      equilibrium: run.equilibrium,
      vertical: p.orientation === "vertical",
      gravity: p.gravity_m_per_s2,
      boundary: null,
      methods: run.methods.map((m) => ({ name: m.name, x: m.x, every: m.every, color: m.color, scale: !m.diverged })),
    });
  }

  clear() {
    this.run = null;
    const c = this.controls;
    c.panel.hidden = true;
    c.pin.textContent = t("js.pinned.pin");
    c.pin.setAttribute("aria-pressed", "false");
  }

  /**
   * Draw the pinned tank at time t [s] of the shared clock (held at its end past its duration).
   * @param {number} t
   */
  renderAt(t) {
    const run = this.run;
    if (!run) return;
    const [i, f] = locate(run.t, Math.min(t, run.duration), this.loc, this.loc[0]);
    let x = NaN;
    this.scene.present((ctx) => {
      x = this.scene.frame(ctx, i, f);
    });
    this.scene.canvas.dataset.sphereXM = Number.isFinite(x) ? String(x) : "";
    this.scene.canvas.dataset.time = String(Math.min(t, run.duration));
  }

  /**
   * The pinned run's x(t), each method dotted, on the current run's grid: for the position plot.
   * @param {Run} current
   * @returns {Series[]}
   */
  positionSeries(current) {
    if (!this.run) return [];
    return drawingOrder(this.run).map((m) => ({
      x: current.t,
      y: resample(current.t, m.t, m.x),
      color: m.color,
      dash: [2, 3],
      width: 1.4,
      scale: !m.diverged,
      label: t("js.pinned.series", { name: m.name }),
      pinned: true,
    }));
  }
}
