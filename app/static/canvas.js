// A canvas that keeps its backing store at device resolution and its static layer offscreen.
//
// `draw(ctx, width, height)` paints the static layer (axes, curves, tank) once per data change
// or resize into an offscreen canvas; `frame(ctx, width, height)` is called for each animation
// frame after that layer is copied, and draws only what moves (cursor, sphere, spring).

/**
 * Draws on a canvas (the static layer, or a frame over it) at its size in CSS pixels.
 * @typedef {(ctx: CanvasRenderingContext2D, width: number, height: number) => void} FrameDrawer
 */

export class LayeredCanvas {
  /** @param {HTMLCanvasElement} canvas in a box (its parent) that sets its size */
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = /** @type {CanvasRenderingContext2D} */ (canvas.getContext("2d"));
    this.base = document.createElement("canvas");
    this.baseCtx = /** @type {CanvasRenderingContext2D} */ (this.base.getContext("2d"));
    this.width = 0;
    this.height = 0;
    this.dpr = 1;
    this.dirty = true;
    /** @type {(() => void) | null} */
    this.onResize = null;
    const box = /** @type {HTMLElement} */ (canvas.parentElement);
    this.observer = new ResizeObserver(() => this.measure());
    this.observer.observe(box);
    this.measure();
  }

  /**
   * The size to draw at, in CSS pixels: the box's by default.
   * @param {HTMLElement} box
   * @returns {[number, number]}
   */
  size(box) {
    return [box.clientWidth, box.clientHeight];
  }

  measure() {
    const [w, h] = this.size(/** @type {HTMLElement} */ (this.canvas.parentElement));
    const width = Math.max(1, Math.round(w));
    const height = Math.max(1, Math.round(h));
    const dpr = Math.min(3, window.devicePixelRatio || 1);
    if (width === this.width && height === this.height && dpr === this.dpr) return;
    this.width = width;
    this.height = height;
    this.dpr = dpr;
    const pw = Math.round(width * dpr);
    const ph = Math.round(height * dpr);
    for (const c of [this.canvas, this.base]) {
      c.width = pw;
      c.height = ph;
    }
    this.dirty = true;
    if (this.onResize) this.onResize();
  }

  /** Repaint the static layer on the next present(). */
  invalidate() {
    this.dirty = true;
  }

  /**
   * Copy the static layer (painted again first when it is out of date), then draw `frame` over it.
   * @param {FrameDrawer | null} [frame]
   */
  present(frame) {
    if (this.dirty) {
      this.dirty = false;
      const b = this.baseCtx;
      b.setTransform(1, 0, 0, 1, 0, 0);
      b.clearRect(0, 0, this.base.width, this.base.height);
      b.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      this.draw(b, this.width, this.height);
      this.layers = (this.layers ?? 0) + 1;
      this.canvas.dataset.layers = String(this.layers);
    }
    const ctx = this.ctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.drawImage(this.base, 0, 0);
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    if (frame) frame(ctx, this.width, this.height);
  }

  /**
   * Paint the static layer (each kind of canvas has its own).
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} width
   * @param {number} height
   */
  // eslint-disable-next-line no-unused-vars
  draw(ctx, width, height) {}
}

/**
 * The axis labels of a plot (they carry the units): y above the frame on the left, x at the bottom right.
 * @param {CanvasRenderingContext2D} ctx
 * @param {Palette} colors
 * @param {string} xLabel
 * @param {string} yLabel
 * @param {{top: number, right: number, width: number, height: number}} frame
 */
export function drawAxisLabels(ctx, colors, xLabel, yLabel, { top, right, width, height }) {
  ctx.fillStyle = colors.ink;
  ctx.font = `600 12px ${colors.font}`;
  ctx.textAlign = "left";
  ctx.textBaseline = "bottom";
  ctx.fillText(yLabel, 4, top - 8);
  ctx.textAlign = "right";
  ctx.fillText(xLabel, width - right, height - 1);
}

/**
 * The event the window receives when the page's palette changes (the reader's colour scheme switched between
 * light and dark): `event.detail` is the palette, already updated in place. A canvas that keeps colours of its own
 * (series built from the palette, a copy of it) reads them again and redraws on it.
 */
export const THEME_CHANGE = "viscospring:themechange";

const DARK = "(prefers-color-scheme: dark)";
/**
 * The page's colours and fonts as the style sheet sets them (`read(name, fallback)` reads any other custom property).
 * @typedef {object} Palette
 * @property {(name: string, fallback: string) => string} read
 * @property {boolean} dark
 * @property {string} font
 * @property {string} ink
 * @property {string} muted
 * @property {string} grid
 * @property {string} axis
 * @property {string} paper
 * @property {string} cursor
 */
/** @type {Palette | null} */
let palette = null;

/**
 * Fill `into` with the style sheet's colours and fonts as they are now.
 * @param {object} into
 * @returns {Palette}
 */
function readPalette(into) {
  // A live declaration: `read` always answers with the current value.
  const style = getComputedStyle(document.documentElement);
  /** @type {Palette["read"]} */
  const read = (name, fallback) => style.getPropertyValue(name).trim() || fallback;
  return Object.assign(into, {
    read,
    dark: typeof matchMedia === "function" && matchMedia(DARK).matches,
    font: read("--font-sans", "system-ui, sans-serif"),
    ink: read("--ink", "#1d2433"),
    muted: read("--muted", "#5b6475"),
    grid: read("--grid", "#e6e9ef"),
    axis: read("--axis", "#7b8494"),
    paper: read("--paper", "#ffffff"),
    cursor: read("--cursor", "#c2410c"),
  });
}

/**
 * Colours and fonts from the style sheet: one palette for the page, read on first use and updated in place
 * when the colour scheme changes (then THEME_CHANGE is dispatched on the window).
 * @returns {Palette}
 */
export function theme() {
  if (palette) return palette;
  palette = readPalette({});
  if (typeof matchMedia === "function") {
    matchMedia(DARK).addEventListener("change", () => {
      readPalette(/** @type {Palette} */ (palette));
      window.dispatchEvent(new CustomEvent(THEME_CHANGE, { detail: palette }));
    });
  }
  return palette;
}

/**
 * Call `redraw(palette)` after each change of the palette; returns a function that stops doing so.
 * @param {(palette: Palette) => void} redraw
 * @returns {() => void}
 */
export function onThemeChange(redraw) {
  /** @param {Event} event */
  const listener = (event) => redraw(/** @type {CustomEvent<Palette>} */ (event).detail);
  window.addEventListener(THEME_CHANGE, listener);
  return () => window.removeEventListener(THEME_CHANGE, listener);
}

/**
 * Locate t on an increasing grid: writes the interval index and fraction into `out` ([i, f]).
 * @param {ArrayLike<number>} grid
 * @param {number} t
 * @param {number[]} out
 * @param {number} [hint]
 * @returns {number[]}
 */
export function locate(grid, t, out, hint = 0) {
  const n = grid.length;
  if (n < 2 || t <= grid[0]) {
    out[0] = 0;
    out[1] = 0;
    return out;
  }
  if (t >= grid[n - 1]) {
    out[0] = n - 2;
    out[1] = 1;
    return out;
  }
  let i = hint > 0 && hint < n - 1 && grid[hint] <= t ? hint : 0;
  if (grid[i + 1] <= t) {
    if (i + 2 < n && grid[i + 2] > t) i += 1;
    else {
      let lo = i;
      let hi = n - 1;
      while (hi - lo > 1) {
        const mid = (lo + hi) >> 1;
        if (grid[mid] <= t) lo = mid;
        else hi = mid;
      }
      i = lo;
    }
  }
  out[0] = i;
  out[1] = (t - grid[i]) / (grid[i + 1] - grid[i]);
  return out;
}

/**
 * A pointer event's point in an element's CSS pixels (the element the listener is on, by default): [x, y].
 * @param {MouseEvent} event
 * @param {Element} [element]
 * @returns {[number, number]}
 */
export function pointerAt(event, element = /** @type {Element} */ (event.currentTarget)) {
  const box = element.getBoundingClientRect();
  return [event.clientX - box.left, event.clientY - box.top];
}

/**
 * Linear interpolation of a sampled series at interval i, fraction f; NaN where a sample is missing.
 * @param {ArrayLike<number>} values
 * @param {number} i
 * @param {number} f
 * @returns {number}
 */
export function sample(values, i, f) {
  const a = values[i];
  if (f === 0) return a;
  const b = values[i + 1];
  if (f === 1) return b;
  return a + (b - a) * f;
}
