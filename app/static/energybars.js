// The energy of one method at the animation's time as bars: kinetic, potential, dissipated by drag, their total and
// the method's energy error, each as the service sent it, on one scale fixed for the run (so the bars can be
// compared as the animation goes on). The labels and the scale are the static layer; the bars follow the cursor.

import { niceTicks, tickLabel } from "./axis.js";
import { LayeredCanvas } from "./canvas.js";
import { formatQuantity } from "./format.js";
import { t } from "./i18n.js";
import { sampleEvery } from "./plot.js";
import { ENERGY_LABELS, ENERGY_TERMS, energyTerms } from "./run.js";

/** @import { Palette } from "./canvas.js" */
/** @import { RunMethod } from "./run.js" */

/**
 * The range of a bar scale that holds every value of every term, and zero.
 * @param {Record<string, Iterable<number>>} terms
 * @returns {number[]}
 */
export function barRange(terms) {
  let lo = 0;
  let hi = 0;
  for (const values of Object.values(terms)) {
    for (const v of values) {
      if (!Number.isFinite(v)) continue;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  if (lo === hi) return [0, 1];
  const pad = (hi - lo) * 0.04;
  return [lo < 0 ? lo - pad : 0, hi > 0 ? hi + pad : 0];
}

export class EnergyBars extends LayeredCanvas {
  /**
   * colours: a function giving the energy terms' colours as they are now ({kinetic, ...}).
   * @param {HTMLCanvasElement} canvas
   * @param {Palette} colors
   * @param {() => Record<string, string>} colours
   */
  constructor(canvas, colors, colours) {
    super(canvas);
    this.colors = colors;
    this.colours = colours;
    this.keys = Object.keys(ENERGY_TERMS);
    this.terms = null;
    this.every = 1;
    this.range = [0, 1];
    this.message = t("js.energybars.empty");
    this.values = new Float64Array(this.keys.length); // the last frame's values, their labels and widths
    this.labels = [];
    this.labelWidths = [];
    this.shownTime = NaN;
    this.barColours = {};
    this.box = { left: 8, top: 6, right: 10, bottom: 22 };
  }

  /**
   * The terms of `method` (a run's method, or null for none).
   * @param {RunMethod | null} method
   */
  setMethod(method) {
    this.terms = method ? energyTerms(method) : null;
    this.every = method?.every ?? 1;
    this.labels = [];
    this.shownTime = NaN;
    this.barColours = this.colours(); // read with the palette as it is now, not on every frame
    this.message = this.terms ? "" : t(method ? "js.energybars.no_energy" : "js.energybars.empty");
    this.range = this.terms ? barRange(this.terms) : [0, 1];
    this.canvas.dataset.method = method?.name ?? "";
    this.canvas.dataset.range = this.range.join(",");
    this.invalidate();
  }

  /**
   * @param {number} v
   */
  px(v) {
    const { left, right } = this.box;
    return left + ((v - this.range[0]) / (this.range[1] - this.range[0])) * (this.width - left - right);
  }

  /**
   * Row k: the baseline of its text and the top and height of its bar.
   * @param {number} k
   */
  row(k) {
    const { top, bottom } = this.box;
    const h = (this.height - top - bottom) / this.keys.length;
    const y = top + k * h;
    return { text: y + 13, bar: y + 17, height: Math.max(4, Math.min(12, h - 20)) };
  }

  /**
   * @override
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} width
   * @param {number} height
   */
  draw(ctx, width, height) {
    const c = this.colors;
    ctx.fillStyle = c.paper;
    ctx.fillRect(0, 0, width, height);
    const { left, right, bottom } = this.box;
    const plotW = width - left - right;
    ctx.font = `12px ${c.font}`;
    if (!this.terms) {
      ctx.fillStyle = c.muted;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(this.message, width / 2, height / 2);
      return;
    }
    // The scale: ticks along the bottom, their grid lines, and the zero line.
    const xt = niceTicks(this.range[0], this.range[1], Math.max(2, Math.floor(plotW / 80)));
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    ctx.lineWidth = 1;
    for (const v of xt.ticks) {
      const x = Math.round(this.px(v)) + 0.5;
      if (x < left - 1 || x > left + plotW + 1) continue;
      ctx.strokeStyle = c.grid;
      ctx.beginPath();
      ctx.moveTo(x, this.box.top);
      ctx.lineTo(x, height - bottom);
      ctx.stroke();
      const label = tickLabel(v, xt.step);
      const half = ctx.measureText(label).width / 2;
      ctx.fillStyle = c.muted;
      ctx.fillText(label, Math.min(width - half - 2, Math.max(half + 2, x)), height - bottom + 4);
    }
    ctx.strokeStyle = c.axis;
    const zero = Math.round(this.px(0)) + 0.5;
    ctx.beginPath();
    ctx.moveTo(zero, this.box.top);
    ctx.lineTo(zero, height - bottom);
    ctx.stroke();
    ctx.textAlign = "right";
    ctx.fillStyle = c.ink;
    ctx.font = `600 12px ${c.font}`;
    ctx.textBaseline = "bottom";
    ctx.fillText("E [J]", width - right, height - 1);
    // The terms' names, above their bars.
    ctx.textAlign = "left";
    ctx.textBaseline = "alphabetic";
    ctx.font = `12px ${c.font}`;
    this.keys.forEach((key, k) => {
      const { text } = this.row(k);
      const label = ENERGY_LABELS[key];
      ctx.fillStyle = c.paper; // over the grid and the zero line
      ctx.fillRect(left, text - 12, ctx.measureText(label).width + 6, 15);
      ctx.fillStyle = c.ink;
      ctx.fillText(label, left + 3, text);
    });
  }

  /**
   * The bars at time t (grid interval i, fraction f), each with its value at the right of its name.
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} t
   * @param {number} i
   * @param {number} f
   */
  cursor(ctx, t, i, f) {
    if (!this.terms) return;
    const c = this.colors;
    const colours = this.barColours;
    const zero = this.px(0);
    const values = this.values;
    ctx.font = `12px ${c.font}`;
    ctx.textAlign = "right";
    ctx.textBaseline = "alphabetic";
    this.keys.forEach((key, k) => {
      const v = sampleEvery(/** @type {Record<string, Float64Array>} */ (this.terms)[key], i, f, this.every);
      if (!Object.is(v, values[k]) || this.labels[k] === undefined) {
        // Formatted and measured again only when the value moved: this runs on every frame.
        values[k] = v;
        this.labels[k] = formatQuantity(v, "J", 4);
        this.labelWidths[k] = ctx.measureText(this.labels[k]).width;
      }
      const label = this.labels[k];
      const { text, bar, height } = this.row(k);
      const right = this.width - this.box.right;
      ctx.fillStyle = c.paper;
      ctx.fillRect(right - this.labelWidths[k] - 4, text - 12, this.labelWidths[k] + 6, 15);
      ctx.fillStyle = c.ink;
      ctx.fillText(label, right, text);
      if (!Number.isFinite(v)) return;
      const end = this.px(v);
      ctx.fillStyle = colours[key];
      // At least a hairline, so that a term of zero still shows where its bar is.
      const w = Math.abs(end - zero);
      ctx.fillRect(Math.min(zero, end), bar, Math.max(1, w), height);
    });
    // The test hooks, written only when they change (this runs on every frame).
    if (t !== this.shownTime) {
      this.shownTime = t;
      this.canvas.dataset.values = JSON.stringify(Array.from(values, (v) => (Number.isFinite(v) ? v : null)));
      this.canvas.dataset.time = String(t);
    }
  }
}
