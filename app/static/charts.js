// The studies' charts, drawn by hand on a LayeredCanvas: a log-log work-precision diagram and a
// horizontal bar chart on a logarithmic axis. Both paint their static layer once per data change or
// resize; nothing in them moves.

import { decadeLabel, decadeRange, labelStride } from "./axis.js";
import { LayeredCanvas, drawAxisLabels } from "./canvas.js";
import { formatNumber } from "./format.js";
import { t } from "./i18n.js";

/** @import { Palette } from "./canvas.js" */

/**
 * The studies' palette: the page's, with the chosen row's highlight and the reference line's colour.
 * @typedef {Palette & {highlight: string, reference: string}} ChartPalette
 */

const EPS = 1e-9;

/** The point markers of the diagram, one shape per method (its colour is not the only cue). */
export const MARKERS = ["circle", "square", "triangle", "diamond", "down", "plus", "cross", "ring"];
export const MARKER_GLYPHS = { circle: "●", square: "■", triangle: "▲", diamond: "◆", down: "▼", plus: "✚", cross: "✖", ring: "○" };

/**
 * @param {CanvasRenderingContext2D} ctx
 * @param {string} shape one of MARKERS
 * @param {number} x
 * @param {number} y
 * @param {number} r
 */
function marker(ctx, shape, x, y, r) {
  ctx.beginPath();
  switch (shape) {
    case "square":
      ctx.rect(x - r * 0.85, y - r * 0.85, r * 1.7, r * 1.7);
      break;
    case "triangle":
      ctx.moveTo(x, y - r * 1.1);
      ctx.lineTo(x + r, y + r * 0.75);
      ctx.lineTo(x - r, y + r * 0.75);
      ctx.closePath();
      break;
    case "down":
      ctx.moveTo(x, y + r * 1.1);
      ctx.lineTo(x + r, y - r * 0.75);
      ctx.lineTo(x - r, y - r * 0.75);
      ctx.closePath();
      break;
    case "diamond":
      ctx.moveTo(x, y - r * 1.2);
      ctx.lineTo(x + r, y);
      ctx.lineTo(x, y + r * 1.2);
      ctx.lineTo(x - r, y);
      ctx.closePath();
      break;
    case "plus":
    case "cross": {
      const a = shape === "cross" ? Math.PI / 4 : 0;
      const w = r * 0.45;
      for (let k = 0; k < 4; k++) {
        const angle = a + (k * Math.PI) / 2;
        const c = Math.cos(angle);
        const s = Math.sin(angle);
        /** @type {(u: number, v: number) => [number, number]} */
        const px = (u, v) => [x + u * c - v * s, y + u * s + v * c];
        const pts = [px(w, -w), px(r * 1.15, -w), px(r * 1.15, w), px(w, w)];
        if (k === 0) ctx.moveTo(...pts[0]);
        else ctx.lineTo(...pts[0]);
        for (const p of pts.slice(1)) ctx.lineTo(...p);
      }
      ctx.closePath();
      break;
    }
    default:
      ctx.arc(x, y, r, 0, Math.PI * 2);
  }
}

/** How near a marker the pointer must be to read it [CSS px]: a finger's width. */
const WP_PICK_PX = 22;

/**
 * Error against work, both logarithmic: one line with markers per method.
 * series: [{name, color, marker, points: [[work, error | null, label?], ...]}]; a null error (a diverged rung) breaks
 * the line. The pointer or the arrow keys read a rung: its method, label, work and error (`data-readout`).
 * @typedef {{name: string, color: string, marker: string, points: [number, number | null, string?][]}} WorkSeries
 */
export class WorkPrecisionPlot extends LayeredCanvas {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{xLabel: string, yLabel: string, colors: Palette}} options
   */
  constructor(canvas, { xLabel, yLabel, colors }) {
    super(canvas);
    this.xLabel = xLabel;
    this.yLabel = yLabel;
    this.colors = colors;
    /** @type {WorkSeries[]} */
    this.series = [];
    this.message = t("js.charts.empty");
    this.xr = [0, 1];
    this.yr = [0, 1];
    this.box = { left: 48, top: 26, right: 16, bottom: 38 };
    this.picked = -1;
    /** @type {HTMLElement | null} */
    this.readoutEl = null;
    this.listen();
  }

  /** The rungs that can be read, in order: [{s, w, e, label}] (a diverged rung has no point to read). */
  get readable() {
    // The rungs kept have an error (not null).
    return /** @type {{s: WorkSeries, w: number, e: number, label: string | undefined}[]} */ (
      this.series.flatMap((s) => s.points.filter(([w, e]) => e !== null && e > 0 && w > 0).map(([w, e, label]) => ({ s, w, e, label })))
    );
  }

  listen() {
    const canvas = this.canvas;
    const doc = canvas.ownerDocument;
    if (!doc?.createElement) return;
    canvas.tabIndex = 0;
    this.readoutEl = doc.createElement("p");
    this.readoutEl.className = "hint wp-readout";
    this.readoutEl.id = `${canvas.id}-readout`;
    this.readoutEl.setAttribute("aria-live", "polite");
    this.readoutEl.textContent = t("js.charts.wp_hint");
    canvas.closest(".canvas-box")?.insertAdjacentElement("afterend", this.readoutEl);
    canvas.setAttribute("aria-describedby", [canvas.getAttribute("aria-describedby"), this.readoutEl.id].filter(Boolean).join(" "));
    canvas.addEventListener("pointermove", (event) => {
      const box = canvas.getBoundingClientRect();
      this.pickNear(event.clientX - box.left, event.clientY - box.top);
    });
    canvas.addEventListener("keydown", (event) => {
      const step = { ArrowRight: 1, ArrowDown: 1, ArrowLeft: -1, ArrowUp: -1 }[event.key];
      const n = this.readable.length;
      if (!step || !n) return;
      event.preventDefault();
      this.pickIndex(this.picked < 0 ? 0 : (this.picked + step + n) % n);
    });
  }

  /**
   * Read the rung whose marker is nearest canvas point (x, y), if one is within reach.
   * @param {number} x
   * @param {number} y
   */
  pickNear(x, y) {
    let best = -1;
    let nearest = WP_PICK_PX;
    this.readable.forEach((p, k) => {
      const d = Math.hypot(this.px(p.w) - x, this.py(p.e) - y);
      if (d <= nearest) [best, nearest] = [k, d];
    });
    if (best !== this.picked) this.pickIndex(best);
  }

  /**
   * @param {number} k
   */
  pickIndex(k) {
    this.picked = k;
    const p = this.readable[k];
    const text = p
      ? t("js.charts.wp_point", { method: p.s.name, rung: p.label ?? "", evaluations: formatNumber(p.w, 4), error: formatNumber(p.e, 3) })
      : t("js.charts.wp_hint");
    if (this.readoutEl) this.readoutEl.textContent = text;
    this.canvas.dataset.readout = p ? text : "";
    this.present((ctx) => {
      if (!p) return;
      ctx.strokeStyle = this.colors.cursor;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(this.px(p.w), this.py(p.e), 8, 0, Math.PI * 2);
      ctx.stroke();
    });
  }

  /**
   * @param {WorkSeries[]} series
   * @param {string} [message] shown over an empty diagram
   */
  setSeries(series, message = "") {
    this.series = series;
    this.message = message;
    this.picked = -1;
    if (this.readoutEl) this.readoutEl.textContent = t("js.charts.wp_hint");
    this.canvas.dataset.readout = "";
    const points = series.flatMap((s) => s.points.filter(([, e]) => e !== null && e > 0));
    this.xr = decadeRange(points.map(([w]) => w));
    this.yr = decadeRange(points.map(([, e]) => /** @type {number} */ (e))); // the diverged rungs are left out above
    this.canvas.dataset.methods = series.map((s) => s.name).join(",");
    this.canvas.dataset.points = String(points.length);
    this.invalidate();
  }

  /**
   * @param {number} v
   */
  px(v) {
    const { left, right } = this.box;
    const [a, b] = this.xr;
    return left + ((Math.log10(v) - a) / (b - a)) * (this.width - left - right);
  }

  /**
   * @param {number} v
   */
  py(v) {
    const { top, bottom } = this.box;
    const h = this.height - top - bottom;
    const [a, b] = this.yr;
    return top + h - ((Math.log10(v) - a) / (b - a)) * h;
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
    ctx.font = `12px ${c.font}`;
    const [ya, yb] = this.yr;
    const [xa, xb] = this.xr;
    const widest = Math.max(ctx.measureText(decadeLabel(ya)).width, ctx.measureText(decadeLabel(yb)).width);
    this.box.left = Math.ceil(widest) + 14;
    const { left, top, right, bottom } = this.box;
    const plotW = width - left - right;
    const plotH = height - top - bottom;
    if (plotW < 20 || plotH < 20) return;

    // Decade grid, minor ticks where a decade has room for them, and the labels every `stride` decades.
    const yStride = labelStride(yb - ya, plotH, 26);
    const xStride = labelStride(xb - xa, plotW, 46);
    const yDecade = plotH / (yb - ya);
    const xDecade = plotW / (xb - xa);
    ctx.lineWidth = 1;
    ctx.strokeStyle = c.grid;
    ctx.fillStyle = c.muted;
    ctx.textAlign = "right";
    ctx.textBaseline = "middle";
    for (let e = ya; e <= yb; e++) {
      const y = Math.round(this.py(10 ** e)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(left, y);
      ctx.lineTo(left + plotW, y);
      ctx.stroke();
      if ((e - ya) % yStride === 0) ctx.fillText(decadeLabel(e), left - 6, y);
    }
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    for (let e = xa; e <= xb; e++) {
      const x = Math.round(this.px(10 ** e)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + plotH);
      ctx.stroke();
      if ((e - xa) % xStride === 0) {
        const label = decadeLabel(e);
        const half = ctx.measureText(label).width / 2;
        ctx.fillText(label, Math.min(width - half - 2, Math.max(half + 2, x)), top + plotH + 5);
      }
    }
    ctx.strokeStyle = c.axis;
    ctx.beginPath();
    if (yDecade >= 40) {
      for (let e = ya; e < yb; e++)
        for (let m = 2; m < 10; m++) {
          const y = Math.round(this.py(m * 10 ** e)) + 0.5;
          ctx.moveTo(left, y);
          ctx.lineTo(left + 4, y);
        }
    }
    if (xDecade >= 40) {
      for (let e = xa; e < xb; e++)
        for (let m = 2; m < 10; m++) {
          const x = Math.round(this.px(m * 10 ** e)) + 0.5;
          ctx.moveTo(x, top + plotH);
          ctx.lineTo(x, top + plotH - 4);
        }
    }
    ctx.stroke();
    ctx.strokeRect(left + 0.5, top + 0.5, plotW - 1, plotH - 1);

    drawAxisLabels(ctx, c, this.xLabel, this.yLabel, { top, right, width, height });

    // Lines, then markers on top, clipped to the plot area (with room for a marker on the frame).
    ctx.save();
    ctx.beginPath();
    ctx.rect(left - 5, top - 5, plotW + 10, plotH + 10);
    ctx.clip();
    ctx.lineJoin = "round";
    for (const s of this.series) {
      ctx.strokeStyle = s.color;
      ctx.lineWidth = 1.8;
      ctx.beginPath();
      let pen = false;
      for (const [w, e] of s.points) {
        if (e === null || !(e > 0) || !(w > 0)) {
          pen = false;
          continue;
        }
        const x = this.px(w);
        const y = this.py(e);
        if (pen) ctx.lineTo(x, y);
        else ctx.moveTo(x, y);
        pen = true;
      }
      ctx.stroke();
    }
    ctx.lineWidth = 1.25;
    ctx.strokeStyle = c.paper;
    for (const s of this.series) {
      ctx.fillStyle = s.color;
      for (const [w, e] of s.points) {
        if (e === null || !(e > 0) || !(w > 0)) continue;
        marker(ctx, s.marker, this.px(w), this.py(e), 4);
        ctx.fill();
        ctx.stroke();
      }
    }
    ctx.restore();

    if (this.message) {
      ctx.fillStyle = c.muted;
      ctx.font = `14px ${c.font}`;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(this.message, left + plotW / 2, top + plotH / 2);
    }
  }
}

/** Text cut to `room` pixels with an ellipsis. */
function fit(ctx, text, room) {
  if (ctx.measureText(text).width <= room) return text;
  let lo = 0;
  let hi = text.length;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ctx.measureText(`${text.slice(0, mid).trimEnd()}…`).width <= room) lo = mid;
    else hi = mid;
  }
  return `${text.slice(0, lo).trimEnd()}…`;
}

/**
 * One horizontal bar per row on a logarithmic axis, with a labelled reference line; its height follows the rows.
 * rows: [{id, label, value, color}]; `selected` is drawn stronger.
 * @typedef {{id: string, label: string, value: number, color: string}} BarRow
 */
export class LogBarChart extends LayeredCanvas {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{axisLabel: string, reference: number, referenceLabel: string, colors: ChartPalette, rowHeight?: number}} options
   */
  constructor(canvas, { axisLabel, reference, referenceLabel, colors, rowHeight = 19 }) {
    super(canvas);
    this.axisLabel = axisLabel;
    this.reference = reference;
    this.referenceLabel = referenceLabel;
    this.colors = colors;
    this.rowHeight = rowHeight;
    /** @type {BarRow[]} */
    this.rows = [];
    /** @type {string | null} */
    this.selected = null;
    this.xr = [0, 1];
    this.box = { left: 120, top: 34, right: 14, bottom: 40 };
    this.measure();
  }

  /**
   * The box's width; the height the rows take.
   * @override
   * @param {HTMLElement} box
   * @returns {[number, number]}
   */
  size(box) {
    const rows = this.rows?.length ?? 0;
    const { top, bottom } = this.box ?? { top: 0, bottom: 0 };
    return [box.clientWidth, top + bottom + Math.max(1, rows) * (this.rowHeight ?? 19)];
  }

  /** @param {BarRow[]} rows */
  setRows(rows) {
    this.rows = rows;
    const [a, b] = decadeRange([...rows.map((r) => r.value), this.reference]);
    // The reference line never sits on the frame.
    this.xr = [a, this.reference >= 10 ** b * (1 - EPS) ? b + 1 : b];
    this.canvas.dataset.order = rows.map((r) => r.id).join(",");
    this.measure();
    this.invalidate();
  }

  /** @param {string | null} id */
  select(id) {
    if (id === this.selected) return;
    this.selected = id;
    this.canvas.dataset.selected = id ?? "";
    this.invalidate();
  }

  /**
   * The row under a point in CSS pixels, or null.
   * @param {number} y
   */
  rowAt(y) {
    const k = Math.floor((y - this.box.top) / this.rowHeight);
    return k >= 0 && k < this.rows.length ? this.rows[k] : null;
  }

  px(v) {
    const { left, right } = this.box;
    const [a, b] = this.xr;
    return left + ((Math.log10(v) - a) / (b - a)) * (this.width - left - right);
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
    ctx.font = `12px ${c.font}`;
    const names = this.rows.map((r) => r.label);
    const widest = names.reduce((w, s) => Math.max(w, ctx.measureText(s).width), 0);
    this.box.left = Math.ceil(Math.min(widest + 12, width * 0.36, 230));
    const { left, top, right } = this.box;
    const plotW = width - left - right;
    const plotH = this.rows.length * this.rowHeight;
    if (plotW < 40 || !this.rows.length) return;
    const [a, b] = this.xr;

    // Decade grid with labels above and below the bars.
    const stride = labelStride(b - a, plotW, 44);
    ctx.lineWidth = 1;
    ctx.strokeStyle = c.grid;
    ctx.fillStyle = c.muted;
    ctx.textAlign = "center";
    for (let e = a; e <= b; e++) {
      const x = Math.round(this.px(10 ** e)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + plotH);
      ctx.stroke();
      if ((e - a) % stride) continue;
      const label = decadeLabel(e);
      const half = ctx.measureText(label).width / 2;
      const tx = Math.min(width - half - 2, Math.max(left + half, x));
      ctx.textBaseline = "bottom";
      ctx.fillText(label, tx, top - 3);
      ctx.textBaseline = "top";
      ctx.fillText(label, tx, top + plotH + 4);
    }

    // Bars with their names on the left and their values at their ends.
    const barH = Math.max(6, this.rowHeight - 7);
    ctx.textBaseline = "middle";
    this.rows.forEach((row, k) => {
      const y = top + k * this.rowHeight;
      const mid = y + this.rowHeight / 2;
      const chosen = row.id === this.selected;
      if (chosen) {
        ctx.fillStyle = c.highlight;
        ctx.fillRect(0, y, width, this.rowHeight);
      }
      ctx.font = `${chosen ? "700 " : ""}12px ${c.font}`;
      ctx.fillStyle = chosen ? c.ink : c.muted;
      ctx.textAlign = "right";
      ctx.fillText(fit(ctx, row.label, left - 10), left - 6, mid);
      const end = row.value > 0 ? Math.max(left + 1, Math.min(left + plotW, this.px(row.value))) : left;
      ctx.fillStyle = row.color;
      ctx.globalAlpha = chosen || this.selected === null ? 1 : 0.78;
      ctx.fillRect(left, mid - barH / 2, end - left, barH);
      ctx.globalAlpha = 1;
      if (chosen) {
        ctx.strokeStyle = c.ink;
        ctx.lineWidth = 1.5;
        ctx.strokeRect(left + 0.75, mid - barH / 2 + 0.75, end - left - 1.5, barH - 1.5);
      }
      const value = row.value > 0 ? formatNumber(row.value, 3) : "0";
      ctx.font = `11px ${c.font}`;
      const tw = ctx.measureText(value).width;
      ctx.textAlign = "left";
      if (end + 4 + tw <= left + plotW) {
        ctx.fillStyle = c.ink;
        ctx.fillText(value, end + 4, mid);
      } else {
        ctx.fillStyle = c.paper;
        ctx.fillText(value, end - 4 - tw, mid);
      }
    });

    // Frame, the reference line and its label.
    ctx.strokeStyle = c.axis;
    ctx.lineWidth = 1;
    ctx.strokeRect(left + 0.5, top + 0.5, plotW - 1, plotH - 1);
    const rx = Math.round(this.px(this.reference)) + 0.5;
    ctx.strokeStyle = c.reference;
    ctx.lineWidth = 1.5;
    ctx.setLineDash([6, 4]);
    ctx.beginPath();
    ctx.moveTo(rx, top - 2);
    ctx.lineTo(rx, top + plotH + 2);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = c.reference;
    ctx.font = `600 12px ${c.font}`;
    ctx.textBaseline = "bottom";
    ctx.textAlign = "center";
    const tag = this.referenceLabel;
    const half = ctx.measureText(tag).width / 2;
    ctx.fillText(tag, Math.min(width - half - 2, rx), top - 16);

    ctx.fillStyle = c.ink;
    ctx.textAlign = "right";
    ctx.fillText(this.axisLabel, width - right, height - 1);
  }
}

