// Line plots drawn by hand: linear or logarithmic axes with ticks, labels and units, and a cursor; a read-out of
// the nearest samples under the pointer or the keyboard, and a zoom (a dragged box, + and −) with its reset.

import { logTicks, niceTicks, paddedRange, tickLabel } from "./axis.js";
import { LayeredCanvas, drawAxisLabels, sample } from "./canvas.js";
import { formatNumber, formatQuantity } from "./format.js";
import { t } from "./i18n.js";

/** @import { FrameDrawer, Palette } from "./canvas.js" */

/**
 * series: [{x: Float64Array, y: Float64Array, color, dash?: number[], width?, label, scale?: boolean, markers?: boolean,
 *   joined?: boolean, every?: number}]
 * (markers: a square of half-side `width` at each point, no line; joined: a line and a dot at each point)
 * All series share one sample index (the response's time grid), which the cursor follows; a series kept at
 * every `every`-th sample of that grid only (a fixed-step method coarser than it) is read between its points.
 * @typedef {object} Series
 * @property {ArrayLike<number>} x
 * @property {ArrayLike<number>} y
 * @property {string} color
 * @property {number[]} [dash]
 * @property {number} [width]
 * @property {string} [label]
 * @property {boolean} [scale] false: the series does not set the plot's range (a diverged method)
 * @property {boolean} [markers]
 * @property {boolean} [joined]
 * @property {number} [every]
 * @property {boolean} [pinned] a pinned run's curve (main.js keeps them apart)
 */
/**
 * A point ringed on the curves.
 * @typedef {{x: number, y: number, color?: string}} Mark
 */
/**
 * What is read: {x} on a time axis, {x, y} the pointer elsewhere, {k} a sample by the keyboard.
 * @typedef {{x: number, y?: number, k?: undefined} | {k: number, x?: undefined, y?: undefined}} Readout
 */
/**
 * A sample read, one per series.
 * @typedef {{series: Series, label: string, color: string, x: number, y: number}} Hit
 */
/**
 * The zoom: the x range shown and the y range, or null for y fitted to what x shows.
 * @typedef {{x: number[], y: number[] | null}} View
 */

/**
 * sample() of values kept at every `every`-th interval of the shared grid, at its interval i, fraction f.
 * @param {ArrayLike<number>} values
 * @param {number} i
 * @param {number} f
 * @param {number} [every]
 * @returns {number}
 */
export function sampleEvery(values, i, f, every = 1) {
  if (every === 1) return sample(values, i, f);
  const u = (i + f) / every;
  const j = Math.min(Math.floor(u), values.length - 2);
  return sample(values, j, u - j);
}

/**
 * Whether the finite values of xs never decrease (a time axis): the read-out then goes by x alone.
 * @param {ArrayLike<number>} xs
 */
export function isIncreasing(xs) {
  let last = -Infinity;
  for (let k = 0; k < xs.length; k++) {
    const x = xs[k];
    if (!Number.isFinite(x)) continue;
    if (x < last) return false;
    last = x;
  }
  return true;
}

/**
 * The index of the value of an increasing array nearest to x (binary search); -1 for an empty array.
 * @param {ArrayLike<number>} xs
 * @param {number} x
 * @returns {number}
 */
export function nearestIndex(xs, x) {
  const n = xs.length;
  if (!n) return -1;
  if (!(x > xs[0])) return 0;
  if (x >= xs[n - 1]) return n - 1;
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (xs[mid] <= x) lo = mid;
    else hi = mid;
  }
  return x - xs[lo] <= xs[hi] - x ? lo : hi;
}

/**
 * `range` zoomed by `factor` (below 1: in) about `centre`, kept inside `limits` and no narrower than `minSpan`;
 * null when it would cover the limits (the whole plot again).
 * @param {number[]} range
 * @param {number} centre
 * @param {number} factor
 * @param {number[]} limits
 * @param {number} [minSpan]
 * @returns {number[] | null}
 */
export function zoomAbout(range, centre, factor, limits, minSpan = 0) {
  const span = Math.max(minSpan, (range[1] - range[0]) * factor);
  const full = limits[1] - limits[0];
  if (span >= full) return null;
  const share = range[1] > range[0] ? (centre - range[0]) / (range[1] - range[0]) : 0.5;
  let a = centre - span * Math.min(1, Math.max(0, share));
  a = Math.min(limits[1] - span, Math.max(limits[0], a));
  return [a, a + span];
}

/**
 * The padded range of the y values of the series (those that set the scale) whose x lies in [a, b]; null if none.
 * @param {Series[]} series
 * @param {number[]} range
 * @param {boolean} [log]
 * @returns {number[] | null}
 */
export function fitRange(series, [a, b], log = false) {
  const used = series.filter((s) => s.scale !== false);
  let lo = Infinity;
  let hi = -Infinity;
  for (const s of used.length ? used : series) {
    for (let k = 0; k < s.y.length; k++) {
      const x = s.x[k];
      const y = s.y[k];
      if (!(x >= a && x <= b) || !Number.isFinite(y) || (log && y <= 0)) continue;
      if (y < lo) lo = y;
      if (y > hi) hi = y;
    }
  }
  return lo <= hi ? paddedRange(lo, hi, log) : null;
}

/**
 * An axis label split into its quantity and its unit: "t [s]" → {name: "t", unit: "s"}.
 * @param {string | null | undefined} label
 * @returns {{name: string, unit: string}}
 */
export function splitLabel(label) {
  const m = /^(.*?)\s*\[([^\]]*)\]\s*$/.exec(label ?? "");
  return m ? { name: m[1], unit: m[2] } : { name: label ?? "", unit: "" };
}

/**
 * The plots in `plots` as one stop of the Tab key: the last one used takes the focus, Page Up and Page Down go to
 * the previous and the next (the arrow keys read the samples of the one in focus).
 * @param {Plot[]} plots
 */
export function focusGroup(plots) {
  plots.forEach((plot, k) => {
    plot.group = plots;
    plot.canvas.tabIndex = k === 0 ? 0 : -1;
    plot.hint.textContent = `${plot.hint.textContent} ${t("js.plot.keys_group")}`;
  });
}

export class Plot extends LayeredCanvas {
  // The elements beside the canvas, made by `interact` (in the constructor).
  /** @type {HTMLSpanElement} the keys' description */ hint;
  /** @type {HTMLDivElement} */ readoutEl;
  /** @type {HTMLButtonElement} the zoom's reset */ resetButton;

  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{xLabel: string, yLabel: string, yLog?: boolean, timeCursor?: boolean, colors: Palette}} options
   */
  constructor(canvas, { xLabel, yLabel, yLog = false, timeCursor = true, colors }) {
    super(canvas);
    this.xLabel = xLabel;
    this.yLabel = yLabel;
    this.yLog = yLog;
    this.timeCursor = timeCursor;
    this.colors = colors;
    /** @type {Series[]} */
    this.series = [];
    this.message = t("js.plot.empty");
    this.xr = [0, 1];
    this.yr = [-1, 1];
    this.full = { x: this.xr, y: this.yr }; // the ranges of all the data; xr and yr are those shown
    /** @type {View | null} */
    this.view = null; // the zoom: {x: [a, b], y: [c, d] or null (fitted to what x shows)}; null shows all
    this.box = { left: 48, top: 26, right: 14, bottom: 36 };
    /** @type {Mark[]} */
    this.marks = []; // [{x, y, color}] ringed on the curves (the peaks that were read)
    /** @type {Readout | null} */
    this.readout = null; // what is read: {x} on a time axis, {x, y} the pointer elsewhere, {k} a sample by the keyboard
    /** @type {Hit[]} */
    this.hits = []; // the samples read: [{label, color, x, y}]
    /** @type {{x0: number, y0: number, x1: number, y1: number, id: number} | null} */
    this.dragged = null; // the zoom box being dragged, in canvas pixels
    /** @type {FrameDrawer | null | undefined} */
    this.lastFrame = null;
    this.pendingRefresh = 0;
    /** @type {Plot[] | null} */
    this.group = null;
    this.increasing = true;
    this.interact(canvas);
  }

  /**
   * @param {Series[]} series
   * @param {string} [message] shown over an empty plot
   */
  setSeries(series, message = "") {
    this.series = series;
    this.message = message;
    this.increasing = series.every((s) => isIncreasing(s.x));
    this.computeRanges();
    this.canvas.dataset.series = String(series.length);
    this.invalidate();
    if (this.readout) this.read();
    this.refresh();
  }

  /**
   * Ring these points of the curves ([{x, y, color}]), on the static layer; they stay until set again.
   * @param {Mark[]} marks
   */
  setMarks(marks) {
    this.marks = marks;
    this.canvas.dataset.marks = String(marks.length);
    this.invalidate();
    this.refresh();
  }

  // ---------------------------------------------------------------- the read-out and the zoom

  /**
   * The elements beside the canvas (read-out, reset button, the keys' description) and the pointer and keys.
   * @param {HTMLCanvasElement} canvas
   */
  interact(canvas) {
    const doc = canvas.ownerDocument;
    const box = /** @type {HTMLElement} */ (canvas.parentElement);
    if (!canvas.hasAttribute("tabindex")) canvas.tabIndex = 0;
    const id = canvas.id || `plot-${Math.random().toString(36).slice(2)}`;
    this.hint = doc.createElement("span");
    this.hint.className = "visually-hidden";
    this.hint.id = `${id}-keys`;
    this.hint.textContent = t("js.plot.keys_hint");
    this.readoutEl = doc.createElement("div");
    this.readoutEl.className = "plot-readout";
    this.readoutEl.id = `${id}-readout`;
    this.readoutEl.hidden = true;
    this.readoutEl.setAttribute("aria-live", "off");
    this.resetButton = doc.createElement("button");
    this.resetButton.type = "button";
    this.resetButton.className = "plot-reset";
    this.resetButton.textContent = t("js.plot.reset_zoom");
    this.resetButton.hidden = true;
    this.resetButton.setAttribute("aria-controls", id);
    this.resetButton.addEventListener("click", () => {
      this.setView(null);
      canvas.focus();
    });
    box.append(this.hint, this.readoutEl, this.resetButton);
    canvas.setAttribute("aria-describedby", [canvas.getAttribute("aria-describedby"), this.hint.id, this.readoutEl.id].filter(Boolean).join(" "));
    canvas.classList.add("is-interactive");

    const at = (event) => {
      const r = canvas.getBoundingClientRect();
      return [event.clientX - r.left, event.clientY - r.top];
    };
    canvas.addEventListener("pointerdown", (event) => {
      if (event.button !== 0 || event.pointerType === "touch" || !this.series.length) return;
      const [x, y] = at(event);
      if (!this.inside(x, y)) return;
      this.dragged = { x0: x, y0: y, x1: x, y1: y, id: event.pointerId };
      canvas.setPointerCapture?.(event.pointerId);
    });
    canvas.addEventListener("pointermove", (event) => {
      const [x, y] = at(event);
      if (this.dragged) {
        const area = this.area();
        this.dragged.x1 = Math.max(area.left, Math.min(area.left + area.w, x));
        this.dragged.y1 = Math.max(area.top, Math.min(area.top + area.h, y));
        this.refresh();
        return;
      }
      this.hover(x, y);
    });
    const release = (event, zoom) => {
      const d = this.dragged;
      if (!d) return;
      this.dragged = null;
      canvas.releasePointerCapture?.(d.id);
      if (zoom && Math.abs(d.x1 - d.x0) >= 6) {
        const x = [this.xAt(Math.min(d.x0, d.x1)), this.xAt(Math.max(d.x0, d.x1))];
        // A box taller than a band zooms y too; a band zooms the time and fits y to what it shows.
        const y = Math.abs(d.y1 - d.y0) >= 24 ? [this.yAt(Math.max(d.y0, d.y1)), this.yAt(Math.min(d.y0, d.y1))] : null;
        this.setView({ x, y });
      }
      const [px, py] = at(event);
      this.hover(px, py);
      this.refresh();
    };
    canvas.addEventListener("pointerup", (event) => release(event, true));
    canvas.addEventListener("pointercancel", (event) => release(event, false));
    canvas.addEventListener("pointerleave", () => {
      if (!this.dragged && this.readoutBy === "pointer") this.clearReadout();
    });
    canvas.addEventListener("dblclick", () => this.setView(null));
    canvas.addEventListener("keydown", (event) => this.key(event));
    canvas.addEventListener("blur", () => {
      if (this.readoutBy === "key") this.clearReadout();
    });
    canvas.addEventListener("focus", () => {
      if (!this.group) return;
      for (const plot of this.group) plot.canvas.tabIndex = plot === this ? 0 : -1;
    });
  }

  /** The plot area in canvas pixels. */
  area() {
    const { left, top, right, bottom } = this.box;
    return { left, top, w: this.width - left - right, h: this.height - top - bottom };
  }

  /**
   * @param {number} x
   * @param {number} y
   */
  inside(x, y) {
    const a = this.area();
    return x >= a.left && x <= a.left + a.w && y >= a.top && y <= a.top + a.h;
  }

  /**
   * The data x at a canvas pixel x.
   * @param {number} px
   * @returns {number}
   */
  xAt(px) {
    const { left, w } = this.area();
    return this.xr[0] + ((px - left) / w) * (this.xr[1] - this.xr[0]);
  }

  /**
   * The data y at a canvas pixel y.
   * @param {number} py
   * @returns {number}
   */
  yAt(py) {
    const { top, h } = this.area();
    const u = (top + h - py) / h;
    if (this.yLog) {
      const a = Math.log10(this.yr[0]);
      const b = Math.log10(this.yr[1]);
      return 10 ** (a + u * (b - a));
    }
    return this.yr[0] + u * (this.yr[1] - this.yr[0]);
  }

  /**
   * @param {number} x
   * @param {number} y
   */
  hover(x, y) {
    if (!this.series.length || !this.inside(x, y)) {
      if (this.readoutBy === "pointer") this.clearReadout();
      return;
    }
    this.readoutBy = "pointer";
    this.readoutEl.setAttribute("aria-live", "off");
    this.readout = this.increasing ? { x: this.xAt(x) } : { x: this.xAt(x), y: this.yAt(y) };
    this.read();
  }

  /**
   * The zoomed ranges ({x, y}), or null for all of the data.
   * @param {View | null} view
   */
  setView(view) {
    if (view) {
      const [lo, hi] = this.full.x;
      const a = Math.max(lo, view.x[0]);
      const b = Math.min(hi, view.x[1]);
      const minSpan = (hi - lo) * 1e-9;
      view = b - a > minSpan ? { x: [a, b], y: view.y && view.y[1] > view.y[0] ? view.y : null } : null;
      if (view && !view.y && a <= lo && b >= hi) view = null;
    }
    this.view = view;
    this.applyView();
    this.invalidate();
    if (this.readout) this.read();
    this.refresh();
  }

  /**
   * Zoom the horizontal axis by `factor` (below 1: in) about what is read, else the middle.
   * @param {number} factor
   */
  zoomBy(factor) {
    if (!this.series.length) return;
    const centre = this.hits.length && Number.isFinite(this.hits[0].x) ? this.hits[0].x : (this.xr[0] + this.xr[1]) / 2;
    const x = zoomAbout(this.xr, centre, factor, this.full.x, (this.full.x[1] - this.full.x[0]) * 1e-6);
    this.setView(x ? { x, y: null } : null);
  }

  applyView() {
    const v = this.view;
    this.xr = v ? v.x : this.full.x;
    this.yr = v ? (v.y ?? fitRange(this.series, v.x, this.yLog) ?? this.full.y) : this.full.y;
    const d = this.canvas.dataset;
    d.xRange = this.xr.join(",");
    d.yRange = this.yr.join(",");
    d.zoomed = String(Boolean(v));
    this.resetButton.hidden = !v;
  }

  /** The series that the keyboard walks: the one with the most samples (the finest grid). */
  finest() {
    return this.series.reduce((best, s) => ((s.x.length - 1) * (s.every ?? 1) > (best.x.length - 1) * (best.every ?? 1) ? s : best), this.series[0]);
  }

  /**
   * @param {KeyboardEvent} event
   */
  key(event) {
    if (event.key === "PageDown" || event.key === "PageUp") {
      if (!this.group) return;
      const k = this.group.indexOf(this);
      const next = this.group[(k + (event.key === "PageDown" ? 1 : this.group.length - 1)) % this.group.length];
      event.preventDefault();
      next.canvas.focus();
      return;
    }
    if (event.key === "Escape") {
      if (this.view) this.setView(null);
      else if (this.readout) this.clearReadout();
      else return;
      event.preventDefault();
      return;
    }
    if (!this.series.length) return;
    if (event.key === "+" || event.key === "=") this.zoomBy(0.5);
    else if (event.key === "-" || event.key === "_") this.zoomBy(2);
    else if (["ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown", "Home", "End"].includes(event.key)) {
      if (event.altKey || event.ctrlKey || event.metaKey) return;
      this.step(event.key, event.shiftKey ? 10 : 1);
    } else return;
    event.preventDefault();
  }

  /**
   * Move the read-out by the keyboard: a sample (or ten) on the finest series, or to its first or last.
   * @param {string} key
   * @param {number} count
   */
  step(key, count) {
    const s = this.finest();
    const every = s.every ?? 1;
    const last = this.increasing ? s.x.length - 1 : (s.x.length - 1) * every;
    let k;
    if (this.readoutBy !== "key" || !this.readout) {
      // From the read-out the pointer left, or from the middle of what is shown.
      const x = this.readout?.x ?? (this.xr[0] + this.xr[1]) / 2;
      k = this.increasing ? nearestIndex(s.x, x) : 0;
      if (!this.increasing) k = this.readout?.k ?? 0;
      if (key === "Home") k = 0;
      if (key === "End") k = last;
    } else {
      // A read-out the keys made: {x} on a time axis, {k} elsewhere.
      k = this.increasing ? nearestIndex(s.x, /** @type {number} */ (this.readout.x)) : /** @type {number} */ (this.readout.k);
      const forward = key === "ArrowRight" || key === "ArrowUp";
      if (key === "Home") k = 0;
      else if (key === "End") k = last;
      else k += (forward ? 1 : -1) * count * (this.increasing ? 1 : every);
    }
    k = Math.max(0, Math.min(last, k));
    this.readoutBy = "key";
    this.readoutEl.setAttribute("aria-live", "polite");
    this.readout = this.increasing ? { x: s.x[k] } : { k };
    this.read();
    // Zoomed: the view follows the read-out.
    const x = /** @type {number} */ (this.hits.find((h) => h.series === s)?.x); // none: undefined, not finite
    if (this.view && Number.isFinite(x) && (x < this.xr[0] || x > this.xr[1])) {
      const span = this.xr[1] - this.xr[0];
      const a = x < this.xr[0] ? x : x - span;
      this.setView({ x: [a, a + span], y: null });
    }
  }

  clearReadout() {
    this.readout = null;
    this.readoutBy = null;
    this.hits = [];
    this.readoutEl.hidden = true;
    this.readoutEl.setAttribute("aria-live", "off");
    delete this.canvas.dataset.readout;
    this.refresh();
  }

  /** The samples under the read-out, one per series, into the label beside the cursor and data-readout. */
  read() {
    const r = this.readout;
    if (!r || !this.series.length) return this.clearReadout();
    this.hits = this.series.map((s, n) => {
      let k;
      if (r.k !== undefined) k = Math.min(s.y.length - 1, Math.round(r.k / (s.every ?? 1)));
      else if (this.increasing) k = nearestIndex(s.x, r.x);
      else {
        // The sample nearest the pointer on screen.
        const tx = this.px(r.x);
        const ty = this.py(/** @type {number} */ (r.y)); // the pointer's {x, y} off a time axis
        let best = Infinity;
        k = 0;
        for (let j = 0; j < s.y.length; j++) {
          const d = (this.px(s.x[j]) - tx) ** 2 + (this.py(s.y[j]) - ty) ** 2;
          if (d < best) {
            best = d;
            k = j;
          }
        }
      }
      return { series: s, label: s.label ?? t("js.plot.series", { n: n + 1 }), color: s.color, x: s.x[k], y: s.y[k] };
    });
    this.showReadout();
    this.refresh();
  }

  showReadout() {
    const el = this.readoutEl;
    const xl = splitLabel(this.xLabel);
    const yl = splitLabel(this.yLabel);
    const doc = el.ownerDocument;
    const lines = [];
    const line = (text, color) => {
      const row = doc.createElement("span");
      row.className = "plot-readout-line";
      if (color) {
        const key = doc.createElement("span");
        key.className = "plot-readout-key";
        key.style.setProperty("--swatch", color);
        row.append(key);
      }
      row.append(text);
      lines.push(row);
    };
    const first = this.hits[0].x;
    const shared = this.increasing && this.hits.every((h) => h.x === first);
    if (shared) line(`${xl.name} = ${formatQuantity(first, xl.unit, 6)}`);
    for (const h of this.hits) {
      const y = formatQuantity(h.y, yl.unit, 5);
      if (shared) line(`${h.label}: ${y}`, h.color);
      else if (this.increasing) line(t("js.plot.readout_at", { label: h.label, y, name: xl.name, x: formatNumber(h.x, 6) }), h.color);
      else line(`${h.label}: ${xl.name} = ${formatQuantity(h.x, xl.unit, 5)}, ${yl.name} = ${y}`, h.color);
    }
    el.replaceChildren(...lines);
    el.hidden = false;
    const px = this.px(first);
    const { left, top, w } = this.area();
    const at = Number.isFinite(px) ? Math.max(left, Math.min(left + w, px)) : left;
    el.classList.toggle("is-left", at > left + w / 2);
    el.style.setProperty("--x", `${at.toFixed(1)}px`);
    el.style.setProperty("--y", `${top + 4}px`);
    this.canvas.dataset.readout = JSON.stringify(this.hits.map((h) => ({ series: h.label, x: h.x, y: h.y })));
  }

  /** Paint again on the next frame with the last cursor (the read-out moved, the zoom changed). */
  refresh() {
    if (this.pendingRefresh || typeof requestAnimationFrame !== "function") return;
    this.pendingRefresh = requestAnimationFrame(() => {
      this.pendingRefresh = 0;
      this.present(this.lastFrame);
    });
  }

  /**
   * The static layer and the cursor (`frame`), then the read-out's rings and the zoom box.
   * @override
   * @param {FrameDrawer | null} [frame]
   */
  present(frame) {
    this.lastFrame = frame;
    super.present((ctx, width, height) => {
      if (frame) frame(ctx, width, height);
      this.overlay(ctx);
    });
  }

  /**
   * @param {CanvasRenderingContext2D} ctx
   */
  overlay(ctx) {
    const { left, top, w, h } = this.area();
    const c = this.colors;
    if (this.hits.length) {
      ctx.save();
      ctx.beginPath();
      ctx.rect(left, top, w, h);
      ctx.clip();
      if (this.increasing) {
        const x = Math.round(this.px(this.hits[0].x)) + 0.5;
        ctx.strokeStyle = c.muted;
        ctx.lineWidth = 1;
        ctx.setLineDash([3, 3]);
        ctx.beginPath();
        ctx.moveTo(x, top);
        ctx.lineTo(x, top + h);
        ctx.stroke();
        ctx.setLineDash([]);
      }
      ctx.lineWidth = 2;
      for (const hit of this.hits) {
        const x = this.px(hit.x);
        const y = this.py(hit.y);
        if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
        ctx.strokeStyle = c.ink;
        ctx.beginPath();
        ctx.arc(x, y, 5, 0, Math.PI * 2);
        ctx.stroke();
        ctx.strokeStyle = hit.color;
        ctx.beginPath();
        ctx.arc(x, y, 3, 0, Math.PI * 2);
        ctx.stroke();
      }
      ctx.restore();
    }
    const d = this.dragged;
    if (d) {
      const x = Math.min(d.x0, d.x1);
      const y = Math.abs(d.y1 - d.y0) >= 24 ? Math.min(d.y0, d.y1) : top;
      const bh = Math.abs(d.y1 - d.y0) >= 24 ? Math.abs(d.y1 - d.y0) : h;
      ctx.save();
      ctx.globalAlpha = 0.14;
      ctx.fillStyle = c.cursor;
      ctx.fillRect(x, y, Math.abs(d.x1 - d.x0), bh);
      ctx.globalAlpha = 1;
      ctx.strokeStyle = c.cursor;
      ctx.lineWidth = 1;
      ctx.strokeRect(x + 0.5, y + 0.5, Math.abs(d.x1 - d.x0), bh);
      ctx.restore();
    }
  }

  computeRanges() {
    const used = this.series.filter((s) => s.scale !== false);
    const pool = used.length ? used : this.series;
    let xlo = Infinity;
    let xhi = -Infinity;
    let ylo = Infinity;
    let yhi = -Infinity;
    for (const s of pool) {
      for (let k = 0; k < s.y.length; k++) {
        const x = s.x[k];
        const y = s.y[k];
        if (!Number.isFinite(x) || !Number.isFinite(y) || (this.yLog && y <= 0)) continue;
        if (x < xlo) xlo = x;
        if (x > xhi) xhi = x;
        if (y < ylo) ylo = y;
        if (y > yhi) yhi = y;
      }
    }
    let x;
    if (this.timeCursor && this.series.length) {
      const grid = this.series[0].x;
      const a = grid[0];
      const b = grid[grid.length - 1];
      x = [a, b > a ? b : a + 1];
    } else x = paddedRange(xlo, xhi, false);
    this.full = { x, y: paddedRange(ylo, yhi, this.yLog) };
    // New data keeps the zoom of the time axis where it still falls on the data (a live change of the bench).
    const v = this.view;
    if (v) {
      const a = Math.max(x[0], v.x[0]);
      const b = Math.min(x[1], v.x[1]);
      this.view = b > a ? { x: [a, b], y: null } : null;
    }
    this.applyView();
  }

  /**
   * @param {number} x
   * @returns {number}
   */
  px(x) {
    const { left, right } = this.box;
    return left + ((x - this.xr[0]) / (this.xr[1] - this.xr[0])) * (this.width - left - right);
  }

  /**
   * @param {number} y
   * @returns {number}
   */
  py(y) {
    const { top, bottom } = this.box;
    const h = this.height - top - bottom;
    if (this.yLog) {
      if (!(y > 0)) return NaN;
      const a = Math.log10(this.yr[0]);
      const b = Math.log10(this.yr[1]);
      return top + h - ((Math.log10(y) - a) / (b - a)) * h;
    }
    return top + h - ((y - this.yr[0]) / (this.yr[1] - this.yr[0])) * h;
  }

  yTicks() {
    const h = this.height - this.box.top - this.box.bottom;
    const count = Math.max(2, Math.floor(h / 42));
    return this.yLog ? logTicks(this.yr[0], this.yr[1], count) : niceTicks(this.yr[0], this.yr[1], count);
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
    ctx.textBaseline = "middle";
    const yt = this.yTicks();
    const labels = yt.ticks.map((v) => tickLabel(v, yt.step, yt.log));
    const widest = labels.reduce((w, s) => Math.max(w, ctx.measureText(s).width), 0);
    this.box.left = Math.ceil(widest) + 12;
    const { left, top, right, bottom } = this.box;
    const plotW = width - left - right;
    const plotH = height - top - bottom;
    if (plotW < 20 || plotH < 20) return;

    // Grid and y ticks.
    ctx.lineWidth = 1;
    ctx.strokeStyle = c.grid;
    ctx.fillStyle = c.muted;
    ctx.textAlign = "right";
    yt.ticks.forEach((v, k) => {
      const y = Math.round(this.py(v)) + 0.5;
      if (y < top - 1 || y > top + plotH + 1) return;
      ctx.beginPath();
      ctx.moveTo(left, y);
      ctx.lineTo(left + plotW, y);
      ctx.stroke();
      ctx.fillText(labels[k], left - 6, y);
    });
    const xt = niceTicks(this.xr[0], this.xr[1], Math.max(2, Math.floor(plotW / 70)));
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    for (const v of xt.ticks) {
      const x = Math.round(this.px(v)) + 0.5;
      if (x < left - 1 || x > left + plotW + 1) continue;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + plotH);
      ctx.stroke();
      const label = tickLabel(v, xt.step);
      const half = ctx.measureText(label).width / 2;
      ctx.fillText(label, Math.min(width - half - 2, Math.max(half + 2, x)), top + plotH + 5);
    }
    // Zero line on a linear axis.
    if (!this.yLog && this.yr[0] < 0 && this.yr[1] > 0) {
      ctx.strokeStyle = c.axis;
      const y = Math.round(this.py(0)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(left, y);
      ctx.lineTo(left + plotW, y);
      ctx.stroke();
    }
    // Frame.
    ctx.strokeStyle = c.axis;
    ctx.strokeRect(left + 0.5, top + 0.5, plotW - 1, plotH - 1);
    drawAxisLabels(ctx, c, this.xLabel, this.yLabel, { top, right, width, height });

    // Curves, clipped to the plot area.
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, plotW, plotH);
    ctx.clip();
    ctx.lineJoin = "round";
    const limit = 4 * (plotW + plotH);
    const clampX = (x) => Math.max(left - limit, Math.min(left + plotW + limit, x));
    const clampY = (y) => Math.max(top - limit, Math.min(top + plotH + limit, y));
    for (const s of this.series) {
      if (s.markers) {
        ctx.fillStyle = s.color;
        const r = s.width ?? 1.6;
        for (let k = 0; k < s.y.length; k++) {
          const x = this.px(s.x[k]);
          const y = this.py(s.y[k]);
          if (Number.isFinite(x) && Number.isFinite(y)) ctx.fillRect(x - r, y - r, 2 * r, 2 * r);
        }
        continue;
      }
      ctx.strokeStyle = s.color;
      ctx.lineWidth = s.width ?? 1.6;
      ctx.setLineDash(s.dash ?? []);
      ctx.beginPath();
      let pen = false;
      const n = s.y.length;
      for (let k = 0; k < n; k++) {
        const x = this.px(s.x[k]);
        const y = this.py(s.y[k]);
        if (!Number.isFinite(x) || !Number.isFinite(y)) {
          pen = false;
          continue;
        }
        if (pen) ctx.lineTo(clampX(x), clampY(y));
        else ctx.moveTo(clampX(x), clampY(y));
        pen = true;
      }
      ctx.stroke();
      if (s.joined) {
        ctx.fillStyle = s.color;
        for (let k = 0; k < n; k++) {
          const x = this.px(s.x[k]);
          const y = this.py(s.y[k]);
          if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
          ctx.beginPath();
          ctx.arc(x, y, 2.6, 0, Math.PI * 2);
          ctx.fill();
        }
      }
    }
    // The marks (peaks that were read): a ring of ink about a dot of the curve's colour.
    for (const m of this.marks) {
      const x = this.px(m.x);
      const y = this.py(m.y);
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      ctx.setLineDash([]);
      ctx.lineWidth = 2;
      ctx.strokeStyle = c.ink;
      ctx.fillStyle = c.paper;
      ctx.beginPath();
      ctx.arc(x, y, 6, 0, Math.PI * 2);
      ctx.fill();
      ctx.stroke();
      ctx.fillStyle = m.color ?? c.ink;
      ctx.beginPath();
      ctx.arc(x, y, 2.5, 0, Math.PI * 2);
      ctx.fill();
    }
    ctx.restore();
    ctx.setLineDash([]);

    if (this.message) {
      ctx.fillStyle = c.muted;
      ctx.font = `14px ${c.font}`;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(this.message, left + plotW / 2, top + plotH / 2);
    }
  }

  /**
   * Draw the cursor for time t at grid interval i, fraction f.
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} t
   * @param {number} i
   * @param {number} f
   */
  cursor(ctx, t, i, f) {
    if (!this.series.length) return;
    const { left, top, right, bottom } = this.box;
    const plotW = this.width - left - right;
    const plotH = this.height - top - bottom;
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, plotW, plotH);
    ctx.clip();
    if (this.timeCursor) {
      const x = Math.round(this.px(t)) + 0.5;
      ctx.strokeStyle = this.colors.cursor;
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + plotH);
      ctx.stroke();
    }
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = this.colors.paper;
    for (const s of this.series) {
      const x = this.px(this.timeCursor ? t : sampleEvery(s.x, i, f, s.every));
      const y = this.py(sampleEvery(s.y, i, f, s.every));
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      ctx.fillStyle = s.color;
      ctx.beginPath();
      ctx.arc(x, y, 3.5, 0, Math.PI * 2);
      ctx.fill();
      ctx.stroke();
    }
    ctx.restore();
  }
}
