// Measuring tools over the animation, as on a lab bench: a ruler laid in the tank to scale, a stopwatch
// on the simulation's clock, and arrows on the sphere for its velocity and the forces on it. They read the
// drawing and the clock; they compute no physics (the arrows are the service's velocity and forces).

import { pointerAt } from "./canvas.js";
import { formatNumber } from "./format.js";
import { t } from "./i18n.js";

/** @import { Player } from "./player.js" */
/** @import { Scene, SceneLayout } from "./scene.js" */

/** The ruler's length: the largest 1, 2 or 5 x 10^k m that fits this share of the drawn tank. */
const RULER_SHARE = 0.45;
/** Longest velocity arrow [CSS px], for the largest speed of the run. */
const ARROW_MAX_PX = 70;
/** How far the pointer may be from the ruler's body and still take it [CSS px]: a finger's width. */
const RULER_GRAB_PX = 22;
/** The ruler is a pale wooden rule in either colour scheme, so its ink is fixed too (contrast 14:1). */
const RULER_FACE = "rgba(255, 246, 214, 0.94)";
const RULER_INK = "#1d2433";

/**
 * The largest "nice" length (1, 2 or 5 x 10^k) not longer than `most`.
 * @param {number} most
 * @returns {number}
 */
export function niceLength(most) {
  if (!(most > 0)) return 0;
  const decade = 10 ** Math.floor(Math.log10(most));
  for (const m of [5, 2, 1]) if (m * decade <= most) return m * decade;
  return decade;
}

/**
 * Ticks of a ruler of `length` [m]: {at (m from its zero), major} every tenth, majors at 0, the half and the end.
 * @param {number} length
 * @returns {{at: number, major: boolean}[]}
 */
export function rulerTicks(length) {
  return Array.from({ length: 11 }, (_, k) => ({ at: (length * k) / 10, major: k % 5 === 0 }));
}

/**
 * A length as the ruler labels it: in mm, cm or m, whichever reads best.
 * @param {number} m
 * @returns {string}
 */
export function lengthLabel(m) {
  if (m < 0.01) return `${formatNumber(m * 1000, 3)} mm`;
  if (m < 1) return `${formatNumber(m * 100, 3)} cm`;
  return `${formatNumber(m, 3)} m`;
}

/** The stopwatch's reading: the time since it was started, its laps, on the simulation's clock [s]. */
export class Stopwatch {
  /** @type {number | null} the clock's time at the start (moved on by the time it stood stopped) */ start;
  /** @type {number | null} the clock's time it was stopped at */ stopped;
  /** @type {number[]} the elapsed times of the laps */ laps;

  constructor() {
    this.reset();
  }

  reset() {
    this.start = null;
    this.stopped = null;
    this.laps = [];
  }

  /**
   * Start at t, or stop at t when running.
   * @param {number} t
   */
  toggle(t) {
    if (this.start === null || this.stopped !== null) {
      this.start = this.stopped === null || this.start === null ? t : t - (this.stopped - this.start);
      this.stopped = null;
    } else this.stopped = t;
  }

  /**
   * @param {number} t
   */
  lap(t) {
    if (this.running) this.laps.push(t - /** @type {number} */ (this.start));
  }

  get running() {
    return this.start !== null && this.stopped === null;
  }

  /**
   * Elapsed simulated time at clock t [s] (frozen while stopped); 0 before the first start.
   * @param {number} t
   * @returns {number}
   */
  elapsed(t) {
    if (this.start === null) return 0;
    return Math.max(0, (this.stopped ?? t) - this.start);
  }
}

/**
 * @typedef {object} ToolControls
 * @property {HTMLElement} ruler
 * @property {HTMLElement} arrows
 * @property {HTMLElement} forces
 * @property {HTMLElement} watch
 * @property {HTMLButtonElement} lap
 * @property {HTMLElement} watchReset
 * @property {HTMLElement} reading
 * @property {HTMLElement} laps
 */

export class BenchTools {
  /** @type {Scene} */ scene;
  /** @type {Player} */ player;
  /** @type {ToolControls} */ controls;

  /**
   * scene: the Scene; player: the Player; controls: {ruler, arrows, watch, lap, watchReset, reading, laps}.
   * @param {Scene} scene
   * @param {Player} player
   * @param {ToolControls} controls
   */
  constructor(scene, player, controls) {
    Object.assign(this, { scene, player, controls });
    this.watch = new Stopwatch();
    this.ruler = { shown: false, u: NaN, w: NaN, length: 0 };
    this.grab = null;
  }

  listen() {
    const c = this.controls;
    c.ruler.addEventListener("click", () => this.toggleRuler());
    for (const [button, flag] of /** @type {[HTMLElement, "showArrows" | "showForces"][]} */ ([
      [c.arrows, "showArrows"],
      [c.forces, "showForces"],
    ])) {
      button.addEventListener("click", () => {
        const on = button.getAttribute("aria-pressed") !== "true";
        button.setAttribute("aria-pressed", String(on));
        this.scene[flag] = on;
        this.player.draw();
      });
    }
    c.watch.addEventListener("click", () => {
      this.watch.toggle(this.player.t);
      if (this.watch.running && !this.player.playing) this.player.play();
      this.showWatch();
    });
    c.lap.addEventListener("click", () => {
      this.watch.lap(this.player.t);
      this.showWatch();
    });
    c.watchReset.addEventListener("click", () => {
      this.watch.reset();
      this.showWatch();
    });
    this.player.onFrame.push((time) => this.watch.running && this.showReading(time));
    const canvas = this.scene.canvas;
    canvas.addEventListener("pointerdown", (event) => this.takeRuler(event));
    canvas.addEventListener("pointermove", (event) => this.moveRuler(event));
    canvas.addEventListener("pointerup", () => (this.grab = null));
    this.scene.overlays.push((ctx) => this.drawRuler(ctx));
    this.showWatch();
  }

  // ------------------------------------------------ the stopwatch

  /**
   * The running reading only: this runs on every frame while the watch runs, so it writes only what changed.
   * @param {number} time
   */
  showReading(time) {
    const c = this.controls;
    const elapsed = this.watch.elapsed(time);
    const text = `${formatNumber(elapsed, 4)} s`;
    if (text !== c.reading.textContent) c.reading.textContent = text;
    c.reading.dataset.elapsed = String(elapsed);
  }

  /**
   * The whole stopwatch: reading, buttons and laps (after a click).
   * @param {number} [time]
   */
  showWatch(time = this.player.t) {
    const c = this.controls;
    const w = this.watch;
    this.showReading(time);
    c.watch.textContent = t(w.running ? "js.tools.stop" : w.start === null ? "js.tools.start" : "js.tools.resume");
    c.watch.setAttribute("aria-pressed", String(w.running));
    c.lap.disabled = !w.running;
    c.laps.replaceChildren(
      ...w.laps.map((lap, k) => {
        const li = document.createElement("li");
        li.textContent = t(k ? "js.tools.lap_split" : "js.tools.lap", { n: k + 1, time: formatNumber(lap, 4), split: k ? formatNumber(lap - w.laps[k - 1], 4) : "" });
        return li;
      }),
    );
  }

  // ------------------------------------------------ the ruler

  toggleRuler() {
    const r = this.ruler;
    r.shown = !r.shown;
    this.controls.ruler.setAttribute("aria-pressed", String(r.shown));
    if (r.shown && this.scene.layout) {
      const L = this.scene.layout;
      r.length = niceLength(this.scene.spanM() * RULER_SHARE);
      r.u = L.wallPxX; // its zero at the wall, the spring's anchor
      r.w = L.bottom - 14;
    }
    this.scene.canvas.dataset.ruler = r.shown ? String(r.length) : "";
    this.placed();
  }

  /** Say where the ruler lies (its zero's x [m] and its canvas point) and redraw. */
  placed() {
    const r = this.ruler;
    const c = this.scene.canvas;
    const vertical = this.scene.layout?.vertical;
    c.dataset.rulerAt = r.shown ? (vertical ? [r.w, r.u] : [r.u, r.w]).map((v) => v.toFixed(1)).join(",") : "";
    c.dataset.rulerZeroM = r.shown ? String(this.scene.positionAt(r.u, r.u)) : "";
    this.player.draw();
  }

  /** The ruler's zero and its far end along the motion [CSS px]. */
  rulerEnds() {
    const r = this.ruler;
    return [r.u, r.u + r.length * /** @type {SceneLayout} */ (this.scene.layout).scale];
  }

  /**
   * @param {PointerEvent} event
   */
  takeRuler(event) {
    const r = this.ruler;
    if (!r.shown || !this.scene.layout) return;
    const [px, py] = pointerAt(event);
    const [u, w] = this.scene.layout.vertical ? [py, px] : [px, py];
    const [a, b] = this.rulerEnds();
    if (this.scene.hitsSphere(px, py) || u < a - RULER_GRAB_PX || u > b + RULER_GRAB_PX || Math.abs(w - r.w) > RULER_GRAB_PX) return;
    this.scene.canvas.setPointerCapture(event.pointerId);
    this.grab = [u - r.u, w - r.w];
  }

  /**
   * @param {PointerEvent} event
   */
  moveRuler(event) {
    if (!this.grab) return;
    const [px, py] = pointerAt(event);
    const [u, w] = /** @type {SceneLayout} */ (this.scene.layout).vertical ? [py, px] : [px, py];
    this.ruler.u = u - this.grab[0];
    this.ruler.w = w - this.grab[1];
    this.placed();
  }

  /**
   * @param {CanvasRenderingContext2D} ctx
   */
  drawRuler(ctx) {
    const r = this.ruler;
    const L = this.scene.layout;
    if (!r.shown || !L) return;
    const scale = L.scale;
    const c = this.scene.colors;
    ctx.save();
    this.scene.frameTransform(ctx);
    const [a, b] = this.rulerEnds();
    ctx.fillStyle = RULER_FACE;
    ctx.strokeStyle = RULER_INK;
    ctx.lineWidth = 1;
    ctx.fillRect(a - 4, r.w - 10, b - a + 8, 20);
    ctx.strokeRect(a - 4, r.w - 10, b - a + 8, 20);
    ctx.beginPath();
    for (const tick of rulerTicks(r.length)) {
      const u = Math.round(a + tick.at * scale) + 0.5;
      ctx.moveTo(u, r.w - 10);
      ctx.lineTo(u, r.w - (tick.major ? 1 : 5));
    }
    ctx.stroke();
    ctx.restore();
    ctx.fillStyle = RULER_INK;
    ctx.font = `11px ${c.font}`;
    this.scene.text(ctx, "0", a + 2, r.w + 5, "left", "middle");
    this.scene.text(ctx, lengthLabel(r.length), b - 2, r.w + 5, "right", "middle");
  }
}


/**
 * An arrow's scale [px per unit]: the largest of the values drawn ARROW_MAX_PX long (0 when there is none).
 * @param {...ArrayLike<number>} series
 * @returns {number}
 */
export function arrowScale(...series) {
  let most = 0;
  for (const v of series) for (let k = 0; k < v.length; k++) if (Number.isFinite(v[k]) && Math.abs(v[k]) > most) most = Math.abs(v[k]);
  return most > 0 ? ARROW_MAX_PX / most : 0;
}
