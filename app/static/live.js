// The bench's live controls: sliders beside the main fields that re-run as they move, the sphere dragged
// in the tank to set x0, results marked out of date (and their links disabled) while the form differs
// from them, and the presets' pressed state. No physics: every number shown still comes from the service.

import { pointerAt } from "./canvas.js";
import { formatNumber } from "./format.js";
import { t } from "./i18n.js";

/** @import { FormControl, ParamsForm } from "./form.js" */
/** @import { Player } from "./player.js" */
/** @import { Scene } from "./scene.js" */

/** Quiet time after the last move of a slider or key before the run is asked for [ms]: the service answers in a few. */
export const LIVE_DEBOUNCE_MS = 90;
/** Positions of a slider: fine enough that a step is under 1 % of a decade on a log slider. */
export const SLIDER_STEPS = 1000;
/** Keyboard steps of the dragged sphere, as fractions of the drawn tank's length (Shift: ten times). */
const KEY_STEP = 0.01;

/**
 * A slider's scale and span [lo, hi] (null: the field's own bounds).
 * @typedef {{scale: "log" | "linear", span: number[] | null}} LiveSpec
 */

/**
 * The sliders' spans: lab values a person explores by hand, inside the API's own bounds (which are wider:
 * they are what the service can run, not what a bench holds). Log sliders for quantities that span decades.
 * A span of null takes the field's own bounds as the page shows them (the temperature: the fluid model's range).
 */
/** @type {Record<string, LiveSpec>} */
export const LIVE_FIELDS = {
  mass_kg: { scale: "log", span: [1e-3, 10] },
  radius_m: { scale: "log", span: [1e-3, 0.2] },
  spring_constant_n_per_m: { scale: "log", span: [0.1, 1000] },
  viscosity_pa_s: { scale: "log", span: [1e-5, 100] },
  initial_position_m: { scale: "linear", span: [-0.3, 0.3] },
  temperature_c: { scale: "linear", span: null },
};

/**
 * A slider's position (0 to SLIDER_STEPS) for a value, on a linear or log scale over [lo, hi].
 * @param {number} value
 * @param {number} lo
 * @param {number} hi
 * @param {string} scale
 * @returns {number}
 */
export function sliderPosition(value, lo, hi, scale) {
  const f = scale === "log" ? Math.log(value / lo) / Math.log(hi / lo) : (value - lo) / (hi - lo);
  return Math.round(Math.min(1, Math.max(0, Number.isFinite(f) ? f : 0)) * SLIDER_STEPS);
}

/**
 * The value at a slider position, rounded to three significant digits (what a hand sets).
 * @param {number} position
 * @param {number} lo
 * @param {number} hi
 * @param {string} scale
 * @returns {number}
 */
export function sliderValue(position, lo, hi, scale) {
  const f = position / SLIDER_STEPS;
  const v = scale === "log" ? lo * (hi / lo) ** f : lo + (hi - lo) * f;
  return Number(v.toPrecision(3));
}

/**
 * A field's slider span: its own, narrowed to the field's bounds [lo, hi] (text or numbers), or those bounds.
 * @param {LiveSpec} spec
 * @param {string | number | undefined} minimum
 * @param {string | number | undefined} maximum
 * @returns {number[] | null}
 */
export function sliderSpan(spec, minimum, maximum) {
  const lo = minimum === undefined || minimum === "" ? -Infinity : Number(minimum);
  const hi = maximum === undefined || maximum === "" ? Infinity : Number(maximum);
  const [a, b] = spec.span ?? [lo, hi];
  const span = [Math.max(a, lo), Math.min(b, hi)];
  return Number.isFinite(span[0]) && Number.isFinite(span[1]) && span[1] > span[0] ? span : null;
}

/**
 * Calls `fn` once `ms` after the last of a burst of calls.
 * @template {unknown[]} A
 * @param {(...args: A) => void} fn
 * @param {number} ms
 * @returns {(...args: A) => void}
 */
function debounce(fn, ms) {
  let timer = 0;
  return (...args) => {
    clearTimeout(timer);
    timer = setTimeout(() => fn(...args), ms);
  };
}

/**
 * @typedef {object} LiveLinks the controls that share the run on screen
 * @property {HTMLInputElement} share the share link's field
 * @property {HTMLButtonElement} copy
 * @property {HTMLAnchorElement[]} anchors the permalink and the downloads
 */
/**
 * @typedef {object} LiveParts
 * @property {ParamsForm} form
 * @property {(options?: {live?: boolean, released?: boolean}) => void} run
 * @property {HTMLElement} results
 * @property {LiveLinks} links
 * @property {Scene} scene
 * @property {Player} player
 * @property {HTMLElement[]} presets
 * @property {HTMLElement} stale
 */

export class LiveBench {
  /** @type {ParamsForm} */ form;
  /** @type {LiveParts["run"]} */ run;
  /** @type {HTMLElement} */ results;
  /** @type {LiveLinks} */ links;
  /** @type {Scene} */ scene;
  /** @type {Player} */ player;
  /** @type {HTMLElement[]} */ presets;
  /** @type {HTMLElement} */ staleNote;

  /**
   * form: the ParamsForm; run({live}) asks for a run; results: the results section; links: the share field, copy
   * button, permalink and downloads; scene and player: the animation.
   * @param {LiveParts} parts
   */
  constructor({ form, run, results, links, scene, player, presets, stale }) {
    Object.assign(this, { form, run, results, links, scene, player, presets, staleNote: stale });
    this.sliders = new Map();
    this.liveRun = debounce(() => this.run({ live: true }), LIVE_DEBOUNCE_MS);
    this.dragging = false;
  }

  listen() {
    for (const [name, spec] of Object.entries(LIVE_FIELDS)) this.addSlider(name, spec);
    const form = this.form.form;
    form.addEventListener("input", (event) => this.edited(event));
    form.addEventListener("change", (event) => this.edited(event));
    this.form.fluidSelect.addEventListener("change", () => this.liveRun());
    this.listenToSphere();
    this.pressPreset(null);
  }

  // ------------------------------------------------ sliders

  /**
   * @param {string} name
   * @param {LiveSpec} spec
   */
  addSlider(name, spec) {
    const input = this.form.input(name);
    if (!input) return;
    const slider = document.createElement("input");
    slider.type = "range";
    slider.className = "live-slider";
    slider.min = "0";
    slider.max = String(SLIDER_STEPS);
    slider.step = "1";
    slider.id = `${name}-live`;
    slider.dataset.liveFor = name;
    const label = input.labels?.[0]?.textContent?.trim() ?? name;
    slider.setAttribute("aria-label", t("js.live.slider_label", { label }));
    (this.form.unitSelect(input) ?? input).insertAdjacentElement("afterend", slider); // after its unit, if it has one
    this.sliders.set(name, { slider, input, spec });
    slider.addEventListener("input", () => {
      const span = this.spanOf(name);
      if (!span) return;
      this.form.setNumber(input, String(sliderValue(Number(slider.value), span[0], span[1], spec.scale)));
      input.dispatchEvent(new Event("input", { bubbles: true }));
      this.syncSlider(name);
      this.liveRun();
    });
    input.addEventListener("input", () => this.syncSlider(name));
    this.syncSlider(name);
  }

  /**
   * @param {string} name
   */
  spanOf(name) {
    const { input, spec } = this.sliders.get(name);
    return sliderSpan(spec, input.dataset.minimum, input.dataset.maximum);
  }

  /**
   * Put a slider where its field's value is (after an edit, a preset, a link, a new temperature range).
   * @param {string} name
   */
  syncSlider(name) {
    const { slider, input, spec } = this.sliders.get(name);
    const span = this.spanOf(name);
    slider.disabled = !span;
    if (!span) return;
    const typed = this.form.numberSI(name);
    const value = Number.isFinite(typed) ? typed : Number(input.dataset.tableValue ?? NaN); // empty: the table's value
    if (Number.isFinite(value)) slider.value = String(sliderPosition(value, span[0], span[1], spec.scale));
    slider.setAttribute("aria-valuetext", `${input.value} ${input.dataset.unit ?? ""}`.trim());
  }

  syncAll() {
    for (const name of this.sliders.keys()) this.syncSlider(name);
  }

  // ------------------------------------------------ out of date

  /**
   * After any edit: the presets no longer describe the form, and the results may not either.
   * @param {Event} [event]
   */
  edited(event) {
    if (event?.isTrusted) this.pressPreset(null);
    this.checkStale();
  }

  /** Whether the form still asks for the run on screen; if not, say so and disable the links that would share it. */
  checkStale() {
    const shown = this.results.dataset.query;
    if (!shown) return;
    this.setStale(this.form.readForm().query !== shown);
  }

  /**
   * @param {boolean} stale
   */
  setStale(stale) {
    this.results.classList.toggle("is-stale", stale);
    this.results.dataset.stale = String(stale);
    this.staleNote.hidden = !stale;
    const { share, copy, anchors } = this.links;
    share.disabled = stale;
    copy.disabled = stale;
    for (const a of anchors) {
      if (stale && a.hasAttribute("href")) {
        a.dataset.href = /** @type {string} */ (a.getAttribute("href"));
        a.removeAttribute("href");
        a.setAttribute("aria-disabled", "true");
      } else if (!stale && a.dataset.href) {
        a.setAttribute("href", a.dataset.href);
        delete a.dataset.href;
        a.removeAttribute("aria-disabled");
      }
    }
  }

  /** A new run is on screen: its links are live again. Links set while stale land in the stored href. */
  fresh() {
    for (const a of this.links.anchors) delete a.dataset.href;
    this.setStale(false);
    this.syncAll();
  }

  /**
   * Mark the preset that filled the form (null: none, after an edit).
   * @param {string | null | undefined} name
   */
  pressPreset(name) {
    for (const button of this.presets) button.setAttribute("aria-pressed", String(button.dataset.preset === name));
  }

  // ------------------------------------------------ the sphere in the tank

  listenToSphere() {
    const canvas = this.scene.canvas;
    canvas.tabIndex = 0;
    canvas.setAttribute("role", "slider");
    canvas.setAttribute("aria-roledescription", t("js.live.sphere_role"));
    canvas.addEventListener("pointerdown", (event) => {
      if (!this.onSphere(event)) return;
      event.preventDefault();
      canvas.setPointerCapture(event.pointerId);
      this.dragging = true;
      this.player.reset();
      this.holdAt(event);
    });
    canvas.addEventListener("pointermove", (event) => {
      if (this.dragging) this.holdAt(event);
      else canvas.classList.toggle("can-grab", this.onSphere(event));
    });
    const release = () => {
      if (!this.dragging) return;
      this.dragging = false;
      this.run({ live: true, released: true });
    };
    canvas.addEventListener("pointerup", release);
    canvas.addEventListener("pointercancel", release);
    canvas.addEventListener("keydown", (event) => this.sphereKey(event));
    this.describeSphere();
  }


  /**
   * @param {PointerEvent} event
   */
  onSphere(event) {
    const [px, py] = pointerAt(event);
    return this.scene.hitsSphere(px, py);
  }

  /**
   * @param {PointerEvent} event
   */
  holdAt(event) {
    const [px, py] = pointerAt(event);
    this.setStart(this.scene.positionAt(px, py));
  }

  /**
   * @param {KeyboardEvent} event
   */
  sphereKey(event) {
    // x grows to the right in a horizontal tank and downwards in a vertical one: both keys of each pair agree.
    const sign = { ArrowRight: 1, ArrowDown: 1, ArrowLeft: -1, ArrowUp: -1 }[event.key];
    if (!sign || !this.scene.layout) return;
    event.preventDefault();
    const x0 = this.form.numberSI("initial_position_m") || 0;
    const step = this.scene.spanM() * KEY_STEP * (event.shiftKey ? 10 : 1);
    this.player.reset();
    this.setStart(x0 + sign * step);
    this.liveRun();
  }

  /**
   * Hold the sphere at x [m] (clamped to the field's bounds and the drawn tank) and write it into the form.
   * @param {number} x
   */
  setStart(x) {
    const input = /** @type {FormControl} */ (this.form.input("initial_position_m"));
    const [lo, hi] = this.scene.heldRange();
    const min = Math.max(lo, Number(input.dataset.minimum ?? -Infinity));
    const max = Math.min(hi, Number(input.dataset.maximum ?? Infinity));
    const held = Number(Math.min(max, Math.max(min, x)).toPrecision(3));
    this.form.setNumber(input, String(held));
    input.dispatchEvent(new Event("input", { bubbles: true }));
    this.scene.hold(held);
    this.player.draw();
    this.describeSphere();
  }

  describeSphere() {
    const input = /** @type {FormControl} */ (this.form.input("initial_position_m"));
    const canvas = this.scene.canvas;
    canvas.setAttribute("aria-label", t("js.live.sphere_label"));
    canvas.setAttribute("aria-valuemin", input.dataset.minimum ?? "");
    canvas.setAttribute("aria-valuemax", input.dataset.maximum ?? "");
    const x0 = this.form.numberSI("initial_position_m");
    canvas.setAttribute("aria-valuenow", String(x0));
    canvas.setAttribute("aria-valuetext", `x0 = ${formatNumber(x0)} m`);
  }
}
