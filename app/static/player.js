// The animation clock: play, pause, step, seek and speed; each frame draws the scene's moving parts and
// the plots' cursors over their static layers. While playing only the plots on screen follow the cursor.

import { locate } from "./canvas.js";
import { formatClock, formatNumber, localDecimal } from "./format.js";
import { t } from "./i18n.js";

/** @import { Run } from "./run.js" */
/** @import { Scene } from "./scene.js" */

/**
 * The player's speed at a slider position v (−1 to 1): 10^v times real time, and how it reads ("0.1×").
 * @param {number} v
 * @returns {{speed: number, text: string}}
 */
export function speedOf(v) {
  const speed = 10 ** v;
  return { speed, text: `${speed < 1 ? localDecimal(speed.toFixed(2).replace(/0$/, "")) : formatNumber(speed, 2)}×` };
}

/**
 * The sample time before t on the grid (0 at the start).
 * @param {ArrayLike<number>} grid
 * @param {number} t
 * @param {number[]} [loc]
 * @returns {number}
 */
export function previousSample(grid, t, loc = [0, 0]) {
  const [i, f] = locate(grid, t, loc, loc[0]);
  if (f > 0 && f < 1) return grid[i];
  const at = f === 1 ? i + 1 : i;
  return grid[Math.max(0, at - 1)];
}

/**
 * The next sample time after t on the grid (the last one at the end).
 * @param {ArrayLike<number>} grid
 * @param {number} t
 * @param {number[]} [loc]
 * @returns {number}
 */
export function nextSample(grid, t, loc = [0, 0]) {
  const [i] = locate(grid, t, loc, loc[0]);
  const last = grid.length - 1;
  let next = grid[Math.min(i + 1, last)];
  if (next <= t) next = grid[Math.min(i + 2, last)];
  return next;
}

/**
 * @typedef {object} PlayerControls
 * @property {HTMLElement} play
 * @property {HTMLElement} restart
 * @property {HTMLElement} step
 * @property {HTMLElement} [stepBack]
 * @property {HTMLInputElement} speed
 * @property {HTMLElement} speedValue
 * @property {HTMLInputElement} scrub
 * @property {HTMLElement} clock
 * @property {HTMLElement} note
 */
/**
 * What the player draws a cursor on each frame: a plot or the energy bars.
 * @typedef {import("./plot.js").Plot | import("./energybars.js").EnergyBars} Cursored
 */

export class Player {
  /** @type {Scene} */ scene;
  /** @type {Cursored[]} */ plots;
  /** @type {PlayerControls} */ controls;

  /**
   * controls: {play, restart, step, speed, speedValue, scrub, clock, note} elements.
   * @param {Scene} scene
   * @param {Cursored[]} plots
   * @param {PlayerControls} controls
   */
  constructor(scene, plots, controls) {
    Object.assign(this, { scene, plots, controls });
    /** @type {Run | null} */
    this.run = null;
    this.t = 0;
    this.playing = false;
    this.speed = 1;
    this.last = 0;
    this.raf = 0;
    this.pending = 0;
    this.loc = [0, 0];
    this.clockText = "";
    this.frameMs = 0;
    this.frames = 0;
    this.visible = new Set(plots);
    this.extras = []; // more scenes in step with this one: {renderAt(t)} (a pinned run's tank)
    this.onFrame = []; // (t) => void after each frame (the stopwatch's reading)
    this.observer = new IntersectionObserver((entries) => {
      for (const entry of entries) {
        const plot = /** @type {Cursored} */ (plots.find((p) => p.canvas === entry.target)); // only theirs are observed
        if (entry.isIntersecting) this.visible.add(plot);
        else this.visible.delete(plot);
      }
      this.draw();
    });
    plots.forEach((p) => this.observer.observe(p.canvas));
    for (const layered of [scene, ...plots]) layered.onResize = () => this.draw();
  }

  listen() {
    const c = this.controls;
    c.play.addEventListener("click", () => (this.playing ? this.pause() : this.play()));
    c.restart.addEventListener("click", () => {
      const was = this.playing;
      this.reset();
      if (was) this.play();
    });
    c.step.addEventListener("click", () => this.step());
    c.stepBack?.addEventListener("click", () => this.stepBack());
    c.speed.addEventListener("input", () => this.speedFromSlider());
    c.scrub.addEventListener("input", () => {
      this.pause();
      this.seek(Number(c.scrub.value));
    });
    this.speedFromSlider();
  }

  /**
   * A new run: back to t = 0, or (`keep`: a live change of the same bench) on from the same time, playing if it was.
   * @param {Run} run
   * @param {boolean} [keep]
   */
  setRun(run, keep = false) {
    this.run = run;
    this.loc = [0, 0];
    this.controls.scrub.max = String(run.duration);
    if (!keep) {
      this.reset();
      return;
    }
    this.t = Math.min(this.t, run.duration);
    if (this.playing) this.render();
    else this.draw();
  }

  reset() {
    this.pause();
    this.t = 0;
    this.draw();
  }

  play() {
    if (!this.run) return;
    if (this.t >= this.run.duration) this.t = 0;
    this.playing = true;
    this.last = performance.now();
    this.controls.play.textContent = t("js.player.pause");
    this.controls.play.setAttribute("aria-pressed", "true");
    cancelAnimationFrame(this.pending);
    this.raf = requestAnimationFrame((now) => this.tick(now));
  }

  pause() {
    this.playing = false;
    cancelAnimationFrame(this.raf);
    this.controls.play.textContent = t("js.player.play");
    this.controls.play.setAttribute("aria-pressed", "false");
  }

  /**
   * @param {number} now
   */
  tick(now) {
    if (!this.playing) return;
    const dt = Math.min(0.25, Math.max(0, (now - this.last) / 1000));
    this.last = now;
    this.t += dt * this.speed;
    if (this.t >= /** @type {Run} */ (this.run).duration) {
      // Paused before the last frame, so that it is drawn in full: the slider reaches the end.
      this.t = /** @type {Run} */ (this.run).duration;
      this.pause();
      this.render();
      return;
    }
    this.render();
    this.raf = requestAnimationFrame((n) => this.tick(n));
  }

  /** To the next output sample. */
  step() {
    if (!this.run) return;
    this.pause();
    this.t = Math.min(this.run.duration, nextSample(this.run.t, this.t, this.loc));
    this.draw();
  }

  /** To the output sample before the current time. */
  stepBack() {
    if (!this.run) return;
    this.pause();
    this.t = Math.max(0, previousSample(this.run.t, this.t, this.loc));
    this.draw();
  }

  /**
   * @param {number} t
   */
  seek(t) {
    this.t = Math.max(0, Math.min(this.run ? this.run.duration : 0, t));
    this.draw();
  }

  speedFromSlider() {
    const { speed, text } = speedOf(Number(this.controls.speed.value));
    this.speed = speed;
    this.controls.speedValue.textContent = text;
    this.controls.speed.setAttribute("aria-valuetext", t("js.player.speed_valuetext", { speed: text }));
  }

  /** Draw once on the next frame (when paused). */
  draw() {
    if (this.playing) return;
    cancelAnimationFrame(this.pending);
    this.pending = requestAnimationFrame(() => this.render());
  }

  render() {
    const start = performance.now();
    const run = this.run;
    const t = this.t;
    let i = 0;
    let f = 0;
    if (run) [i, f] = locate(run.t, t, this.loc, this.loc[0]);
    let x = NaN;
    const scene = this.scene;
    scene.present((ctx) => {
      x = scene.frame(ctx, i, f);
    });
    // While playing only the plots on screen follow the cursor; a paused redraw paints them all.
    for (const plot of this.playing ? this.visible : this.plots) plot.present((ctx) => run && plot.cursor(ctx, t, i, f));
    for (const extra of this.extras) extra.renderAt(t);
    for (const listener of this.onFrame) listener(t);
    if (run) {
      const c = this.controls;
      const text = `t = ${formatClock(t, run.duration)} s / ${formatNumber(run.duration)} s`;
      if (text !== this.clockText) {
        this.clockText = text;
        c.clock.textContent = text;
      }
      c.clock.dataset.time = String(t);
      const canvas = scene.canvas;
      canvas.dataset.time = String(t);
      canvas.dataset.sphereXM = Number.isFinite(x) ? String(x) : "";
      canvas.dataset.spherePx = Number.isFinite(x) ? scene.spherePx.toFixed(2) : "";
      if (!this.playing || this.frames % 6 === 0) c.scrub.value = String(t);
      c.note.textContent = scene.note;
    }
    const ms = performance.now() - start;
    this.frames += 1;
    this.frameMs = this.frames === 1 ? ms : this.frameMs * 0.9 + ms * 0.1;
    if (this.frames % 30 === 0 || !this.playing) scene.canvas.dataset.frameMs = this.frameMs.toFixed(3);
  }
}
