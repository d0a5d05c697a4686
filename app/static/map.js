// Map two parameters: the form's sphere swept over a grid of two of its fields (POST /sweep), drawn as a heatmap of
// one metric with its colour scale; the damping ratio's map also carries the zeta = 1 contour. Hover or move with
// the arrow keys to read a cell; click or press Enter to take that case into the form.

import { LayeredCanvas, drawAxisLabels } from "./canvas.js";
import { formatNumber } from "./format.js";
import { t } from "./i18n.js";
import { Study } from "./studies.js";

/** @import { Palette } from "./canvas.js" */
/** @import { Catalogue } from "./catalogue.js" */
/** @import { ParamsForm } from "./form.js" */

/**
 * The page's element of this id, typed as the caller takes it (an input where a field is read): the template writes
 * every id the page asks for.
 * @template {HTMLElement} [T=HTMLElement]
 * @param {string} id
 * @returns {T}
 */
const $ = (id) => /** @type {T} */ (document.getElementById(id));

/** The form's fields a sweep's base takes: the sphere, the law, the fluid and the duration. */
export const MAP_BASE_FIELDS = [
  "mass_kg", "radius_m", "spring_constant_n_per_m", "spring_mass_kg", "initial_position_m", "initial_velocity_m_per_s",
  "drag", "drag_coefficient_cd", "added_mass", "orientation", "gravity_m_per_s2", "container", "wall_distance_m",
  "container_radius_m", "fluid", "temperature_c", "mass_fraction", "viscosity_pa_s", "density_kg_m3", "duration_s",
]; // prettier-ignore

/**
 * The value's position in [0, 1] on a linear or logarithmic scale from lo to hi (null for a missing value).
 * @param {number | null | undefined} value
 * @param {number} lo
 * @param {number} hi
 * @param {boolean} log
 * @returns {number | null}
 */
export function scaleOf(value, lo, hi, log) {
  if (value === null || value === undefined || !Number.isFinite(value) || (log && value <= 0)) return null;
  const [a, b, v] = log ? [Math.log10(lo), Math.log10(hi), Math.log10(value)] : [lo, hi, value];
  return b > a ? Math.min(1, Math.max(0, (v - a) / (b - a))) : 0.5;
}

/**
 * A perceptually ordered ramp (dark blue to yellow, as viridis) at u in [0, 1].
 * @param {number} u
 * @returns {string}
 */
export function ramp(u) {
  const stops = [
    [68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37],
  ]; // prettier-ignore
  const x = Math.min(0.999999, Math.max(0, u)) * (stops.length - 1);
  const i = Math.floor(x);
  const f = x - i;
  const c = stops[i].map((v, k) => Math.round(v + f * (stops[i + 1][k] - v)));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

class Heatmap extends LayeredCanvas {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {Palette} colors
   */
  constructor(canvas, colors) {
    super(canvas);
    this.colors = colors;
    this.data = null;
    this.box = { left: 56, top: 24, right: 110, bottom: 36 };
    this.cursor = null; // [i, j]
  }

  setData(data) {
    this.data = data;
    this.cursor = null;
    this.invalidate();
    this.present((ctx) => this.drawCursor(ctx));
  }

  /**
   * @param {number} x
   * @param {number} y
   * @returns {[number, number] | null}
   */
  cellAt(x, y) {
    if (!this.data) return null;
    const { left, top, right, bottom } = this.box;
    const w = this.width - left - right;
    const h = this.height - top - bottom;
    const [n0, n1] = this.data.shape;
    const j = Math.floor(((x - left) / w) * n1);
    const i = Math.floor(((top + h - y) / h) * n0);
    return i >= 0 && i < n0 && j >= 0 && j < n1 ? [i, j] : null;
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
    if (!this.data) return;
    const { cells, shape, lo, hi, log, categories, categoryLabels, xLabel, yLabel, contour, xValues, yValues } = this.data;
    const { left, top, right, bottom } = this.box;
    const w = width - left - right;
    const h = height - top - bottom;
    if (w < 20 || h < 20) return;
    const [n0, n1] = shape;
    const cw = w / n1;
    const ch = h / n0;
    for (let i = 0; i < n0; i++) {
      for (let j = 0; j < n1; j++) {
        const v = cells[i][j];
        ctx.fillStyle = categories ? (categories[v] ?? c.grid) : (() => {
          const u = scaleOf(v, lo, hi, log);
          return u === null ? c.grid : ramp(u);
        })();
        ctx.fillRect(left + j * cw, top + h - (i + 1) * ch, Math.ceil(cw), Math.ceil(ch));
      }
    }
    if (contour) {
      // zeta = 1 between neighbouring cells on either side of it
      ctx.strokeStyle = "#ffffff";
      ctx.lineWidth = 2;
      ctx.beginPath();
      for (let i = 0; i < n0; i++) {
        for (let j = 0; j < n1; j++) {
          const here = contour[i][j];
          if (j + 1 < n1 && (here - 1) * (contour[i][j + 1] - 1) < 0) {
            ctx.moveTo(left + (j + 1) * cw, top + h - i * ch);
            ctx.lineTo(left + (j + 1) * cw, top + h - (i + 1) * ch);
          }
          if (i + 1 < n0 && (here - 1) * (contour[i + 1][j] - 1) < 0) {
            ctx.moveTo(left + j * cw, top + h - (i + 1) * ch);
            ctx.lineTo(left + (j + 1) * cw, top + h - (i + 1) * ch);
          }
        }
      }
      ctx.stroke();
    }
    ctx.strokeStyle = c.axis;
    ctx.lineWidth = 1;
    ctx.strokeRect(left + 0.5, top + 0.5, w - 1, h - 1);
    ctx.fillStyle = c.muted;
    ctx.font = `12px ${c.font}`;
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    for (const j of [0, Math.floor((n1 - 1) / 2), n1 - 1]) ctx.fillText(formatNumber(xValues[j], 3), left + (j + 0.5) * cw, top + h + 5);
    ctx.textAlign = "right";
    ctx.textBaseline = "middle";
    for (const i of [0, Math.floor((n0 - 1) / 2), n0 - 1]) ctx.fillText(formatNumber(yValues[i], 3), left - 6, top + h - (i + 0.5) * ch);
    drawAxisLabels(ctx, c, xLabel, yLabel, { top, right, width, height });
    // the colour scale
    const sx = width - right + 16;
    if (categories) {
      let y = top;
      ctx.textAlign = "left";
      for (const [name, colour] of Object.entries(categories)) {
        ctx.fillStyle = colour;
        ctx.fillRect(sx, y, 12, 12);
        ctx.fillStyle = c.ink;
        ctx.fillText(categoryLabels?.[name] ?? name.replace("_", " "), sx + 16, y + 6);
        y += 18;
      }
      return;
    }
    for (let k = 0; k < h; k++) {
      ctx.fillStyle = ramp(1 - k / h);
      ctx.fillRect(sx, top + k, 12, 1);
    }
    ctx.fillStyle = c.ink;
    ctx.textAlign = "left";
    ctx.fillText(formatNumber(hi, 2), sx + 16, top + 6);
    ctx.fillText(formatNumber(lo, 2), sx + 16, top + h - 6);
    if (log) ctx.fillText(t("js.map.log_scale"), sx + 16, top + h / 2);
  }

  /**
   * @param {CanvasRenderingContext2D} ctx
   */
  drawCursor(ctx) {
    if (!this.data || !this.cursor) return;
    const { left, top, right, bottom } = this.box;
    const [n0, n1] = this.data.shape;
    const cw = (this.width - left - right) / n1;
    const ch = (this.height - top - bottom) / n0;
    const [i, j] = this.cursor;
    ctx.strokeStyle = this.colors.cursor;
    ctx.lineWidth = 2;
    ctx.strokeRect(left + j * cw, this.height - bottom - (i + 1) * ch, cw, ch);
  }
}

/**
 * @param {ParamsForm} page
 * @param {Palette} colors
 * @param {Catalogue} catalogue
 */
export function initMap(page, colors, catalogue) {
  /** A swept field as the form names it: its label and unit ("Radius r [m]"), the API name where it has none. */
  const fieldText = (name) => {
    const f = catalogue.field(name);
    if (!f?.label) return name;
    return `${f.label}${f.symbol ? ` ${f.symbol}` : ""}${f.unit && f.unit !== "1" ? ` [${f.unit}]` : ""}`;
  };
  /** @type {HTMLCanvasElement} */
  const canvas = $("plot-map");
  const heatmap = new Heatmap(canvas, colors);
  heatmap.onResize = () => heatmap.present((ctx) => heatmap.drawCursor(ctx));
  const readout = $("map-readout");
  /** @type {any} the answer of POST /sweep on screen */
  let answer = null;
  const regimeColours = Object.fromEntries(catalogue.regimes.map((r) => [r.name, r.colour]));
  const regimeLabels = Object.fromEntries(catalogue.regimes.map((r) => [r.name, catalogue.regimeLabel(r.name)]));

  function axis(k) {
    const field = /** @type {HTMLSelectElement} */ ($(`map-field-${k}`)).value;
    const body = { field, from: Number(/** @type {HTMLInputElement} */ ($(`map-from-${k}`)).value), to: Number(/** @type {HTMLInputElement} */ ($(`map-to-${k}`)).value), count: Number(/** @type {HTMLInputElement} */ ($(`map-count-${k}`)).value) };
    body.scale = /** @type {HTMLSelectElement} */ ($(`map-scale-${k}`)).value;
    return body;
  }

  function read() {
    const { errors, body } = page.readFields(MAP_BASE_FIELDS);
    const axes = [axis(0), axis(1)];
    for (const a of axes) delete body[a.field];
    if (axes[0].field === axes[1].field) errors.push(["form", t("js.map.same_fields")]);
    return { errors, body: { base: body, axes, metrics: [/** @type {HTMLSelectElement} */ ($("map-metric")).value, "damping_ratio"].filter((m, i, all) => all.indexOf(m) === i) } };
  }

  function show(i, j) {
    if (!answer) return;
    heatmap.cursor = [i, j];
    heatmap.present((ctx) => heatmap.drawCursor(ctx));
    const metric = /** @type {HTMLSelectElement} */ ($("map-metric")).value;
    const [a, b] = answer.axes;
    const v = answer.metrics[metric][i][j];
    const unit = answer.units[metric] && answer.units[metric] !== "1" ? ` ${answer.units[metric]}` : "";
    readout.textContent = `${fieldText(a.field)} = ${formatNumber(a.values[i], 4)}, ${fieldText(b.field)} = ${formatNumber(b.values[j], 4)}: ${metric} = ${
      typeof v === "number" ? formatNumber(v, 4) + unit : (v ?? t("js.map.not_defined"))
    }`;
  }

  function use(i, j) {
    if (!answer) return;
    const [a, b] = answer.axes;
    // Four significant digits, as a hand would type them; the cell's own values are in the read-out.
    const fields = { [a.field]: Number(a.values[i].toPrecision(4)), [b.field]: Number(b.values[j].toPrecision(4)) };
    const fluid = answer.parameters.fluid;
    if ("viscosity_pa_s" in fields || "density_kg_m3" in fields) {
      // a swept property: the case's fluid is the custom one the sweep ran, with the other property kept
      fields.fluid = "custom";
      fields.viscosity_pa_s ??= fluid.viscosity_pa_s;
      fields.density_kg_m3 ??= fluid.density_kg_m3;
    }
    page.applyFields(fields);
    readout.textContent += t("js.map.taken");
  }

  canvas.addEventListener("mousemove", (event) => {
    const box = canvas.getBoundingClientRect();
    const cell = heatmap.cellAt(event.clientX - box.left, event.clientY - box.top);
    if (cell) show(...cell);
  });
  canvas.addEventListener("click", (event) => {
    const box = canvas.getBoundingClientRect();
    const cell = heatmap.cellAt(event.clientX - box.left, event.clientY - box.top);
    if (cell) use(...cell);
  });
  canvas.addEventListener("keydown", (event) => {
    if (!answer) return;
    const [n0, n1] = answer.shape;
    let [i, j] = heatmap.cursor ?? [0, 0];
    const moves = { ArrowUp: [1, 0], ArrowDown: [-1, 0], ArrowRight: [0, 1], ArrowLeft: [0, -1] };
    if (event.key in moves) {
      i = Math.min(n0 - 1, Math.max(0, i + moves[event.key][0]));
      j = Math.min(n1 - 1, Math.max(0, j + moves[event.key][1]));
      show(i, j);
      event.preventDefault();
    } else if (event.key === "Enter") use(i, j);
  });

  function render(data) {
    answer = data;
    const metric = /** @type {HTMLSelectElement} */ ($("map-metric")).value;
    const cells = data.metrics[metric];
    const flat = cells.flat().filter((v) => typeof v === "number" && Number.isFinite(v));
    const positive = flat.filter((v) => v > 0);
    const lo = Math.min(...(positive.length ? positive : flat));
    const hi = Math.max(...flat);
    const log = positive.length === flat.length && hi / lo > 100;
    const [a, b] = data.axes;
    heatmap.setData({
      cells,
      shape: data.shape,
      lo,
      hi,
      log,
      categories: metric === "regime" ? regimeColours : null,
      categoryLabels: regimeLabels,
      contour: data.metrics.damping_ratio,
      xValues: b.values,
      yValues: a.values,
      xLabel: fieldText(b.field),
      yLabel: fieldText(a.field),
    });
    canvas.dataset.shape = data.shape.join("x");
    canvas.setAttribute("aria-label", t("js.map.aria", { metric, up: fieldText(a.field), across: fieldText(b.field), cases: data.cases }));
    return t("js.map.mapped", { cases: data.cases });
  }

  return new Study(page, { section: $("map"), button: $("run-map"), status: $("map-status"), body: $("map-body"), url: "/sweep", what: t("js.map.what"), read, render });
}
