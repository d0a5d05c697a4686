// The form: its values and checks, the errors next to the fields, the fluid list, the drag law's own
// fields, the presets, and the state a link carries. The functions above `ParamsForm` are pure (they
// work on plain descriptions of the controls) so that they run under Node's test runner too.

import { postJson, refusals } from "./api.js";
import { requestOfEndpoint } from "./catalogue.js";
import { formatNumber } from "./format.js";
import { fluidName, t } from "./i18n.js";

/** @import { Catalogue } from "./catalogue.js" */

const TRUE_WORDS = ["true", "1", "yes", "on"];

/**
 * Lab units the form offers beside a field, by the field's SI unit: [name, factor to SI]. The API stays SI: a
 * value shown in grams is sent in kilograms. 1 mPa·s = 1 cP.
 */
export const UNIT_CHOICES = {
  kg: [
    ["g", 1e-3],
    ["kg", 1],
  ],
  m: [
    ["mm", 1e-3],
    ["cm", 1e-2],
    ["m", 1],
  ],
  "Pa·s": [
    ["mPa·s (cP)", 1e-3],
    ["Pa·s", 1],
  ],
};
/** Digits kept when a value changes unit: enough for any value typed, few enough to hide the binary rounding of 1e-3. */
const UNIT_DIGITS = 12;

/**
 * A value times a unit's factor, without the rounding noise of the product (0.1 m is 100 mm, not 100.00000000000001).
 * @param {number} value
 * @param {number} factor
 * @returns {number}
 */
export function scaled(value, factor) {
  return factor === 1 ? value : Number((value * factor).toPrecision(UNIT_DIGITS));
}

/**
 * A displayed number's text in SI (the text as it is if it is no number).
 * @param {string} text
 * @param {number} factor
 * @returns {string}
 */
export function toSI(text, factor) {
  if (factor === 1) return text;
  const { value } = parseDecimal(text);
  return value === undefined ? text : String(scaled(value, factor));
}

/**
 * An SI value's text in a unit of factor `factor`.
 * @param {string | number} text
 * @param {number} factor
 * @returns {string}
 */
export function fromSI(text, factor) {
  if (factor === 1 || String(text).trim() === "") return String(text);
  const { value } = parseDecimal(text);
  return value === undefined ? String(text) : String(scaled(value, 1 / factor));
}

/**
 * The link's `units` parameter: "mass_kg:g,radius_m:mm" for the fields not shown in SI.
 * @param {Record<string, string | undefined>} choices
 * @returns {string}
 */
export function unitsParam(choices) {
  return Object.entries(choices)
    .filter(([, unit]) => unit)
    .map(([name, unit]) => `${name}:${unit}`)
    .join(",");
}

/**
 * The choices a link's `units` parameter names: {field: unit}.
 * @param {string | null | undefined} text
 * @returns {Record<string, string>}
 */
export function readUnitsParam(text) {
  const out = {};
  for (const part of String(text ?? "").split(",")) {
    const [name, unit] = part.split(":");
    if (name && unit) out[name.trim()] = unit.trim();
  }
  return out;
}

// ---------------------------------------------------------------- pure: checks, values, queries

/**
 * A control as the pure functions read it: what `describe` makes of a field of the form (the tests write them by hand).
 * @typedef {object} Control
 * @property {string} name
 * @property {string} kind number, boolean, choice, text, fluid or methods
 * @property {string} value the text as typed (numbers in SI; empty for the methods)
 * @property {boolean} [checked]
 * @property {string[]} methods the ticked methods (for the methods; empty for the others)
 * @property {boolean} shown
 * @property {boolean} [optional]
 * @property {string | number | null | undefined} [minimum]
 * @property {string | number | null | undefined} [maximum]
 * @property {string | undefined} [type]
 * @property {string | undefined} [unit]
 * @property {boolean} [badInput]
 */

/**
 * "; allowed: 1e-06 <= mass_kg <= 1000" from a field's bounds (either may be missing).
 * @param {string} name
 * @param {string | number | null | undefined} minimum
 * @param {string | number | null | undefined} maximum
 * @returns {string}
 */
export function rangeText(name, minimum, maximum) {
  const lo = minimum ?? undefined;
  const hi = maximum ?? undefined;
  if (lo !== undefined && hi !== undefined) return `; allowed: ${lo} <= ${name} <= ${hi}`;
  if (lo !== undefined) return `; allowed: ${name} >= ${lo}`;
  if (hi !== undefined) return `; allowed: ${name} <= ${hi}`;
  return "";
}

const DECIMAL = /^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i;

/**
 * A number as typed, in any locale: a point or a single comma is the decimal separator ("1,5" is 1.5);
 * {value} or {problem}. A text with both, or with several commas, is refused: thousands separators are
 * not read, so that "1,500" can never silently become 1500 or 15.
 * @param {unknown} text
 * @returns {{value: number, problem?: undefined} | {value?: undefined, problem: string}}
 */
export function parseDecimal(text) {
  const t = String(text ?? "").trim();
  if (t === "") return { problem: "a value is required" };
  const commas = (t.match(/,/g) ?? []).length;
  if (commas > 1 || (commas === 1 && t.includes("."))) {
    return { problem: "use one decimal separator, a point or a comma (no thousands separators)" };
  }
  const plain = t.replace(",", ".");
  if (!DECIMAL.test(plain)) return { problem: "not a number" };
  const value = Number(plain);
  return Number.isFinite(value) ? { value } : { problem: "not a finite number" };
}

/**
 * A number field's text as the API reads it: the decimal comma turned into a point; the text as it is if it is no number.
 * @param {unknown} text
 * @returns {string}
 */
export function apiNumber(text) {
  const { value } = parseDecimal(text);
  return value === undefined ? String(text ?? "").trim() : String(text).trim().replace(",", ".");
}

/**
 * An error as a person reads it: the field's label instead of its API name and the range in words, with the
 * API's own message kept for a second line. "mass_kg: must be at least 1e-06 kg; allowed: 1e-06 <= mass_kg <= 1000"
 * reads "Mass: must be at least 1e-06 kg (allowed: 1e-06 to 1000 kg)". {text, api}; api is null when nothing changed.
 * @param {unknown} message
 * @param {string} name
 * @param {string | undefined} label
 * @param {string} [unit]
 * @returns {{text: string, api: string | null}}
 */
export function humanMessage(message, name, label, unit = "") {
  const m = String(message);
  if (!label || !name || !m.startsWith(`${name}: `)) return { text: m, api: null };
  const u = unit && unit !== "1" && unit !== "count" ? ` ${unit}` : "";
  const esc = name.replace(/[.*+?^${}()|[\]\\]/g, "\\$&");
  const rest = m
    .slice(name.length + 2)
    .replace(new RegExp(`; allowed: (\\S+) <= ${esc} <= (\\S+)`), (_, lo, hi) => t("js.form.allowed_range", { lo, hi, unit: u }))
    .replace(new RegExp(`; allowed: ${esc} >= (\\S+)`), (_, lo) => t("js.form.allowed_min", { lo, unit: u }))
    .replace(new RegExp(`; allowed: ${esc} <= (\\S+)`), (_, hi) => t("js.form.allowed_max", { hi, unit: u }))
    .replace(/^must be at least (\S+)/, (_, lo) => t("js.form.at_least", { lo }))
    .replace(/^must be at most (\S+)/, (_, hi) => t("js.form.at_most", { hi }))
    .replace(/^must be a whole number/, () => t("js.form.whole"))
    .replace(/^not a number/, () => t("js.form.not_a_number"))
    .replace(/^not a finite number/, () => t("js.form.not_finite"))
    .replace(/^a value is required/, () => t("js.form.required"))
    .replace(/^use one decimal separator, a point or a comma \(no thousands separators\)/, () => t("js.form.separator"));
  return { text: `${label}: ${rest}`, api: m };
}

/**
 * The browser-side check of one number field, with the API's bounds; null when valid.
 * control: {name, value (text), minimum?, maximum? (text, as the data attributes hold them), type?, unit?, badInput?}
 * @param {Control} control
 * @returns {string | null}
 */
export function checkNumber(control) {
  const { name, minimum, maximum } = control;
  const unit = control.unit && control.unit !== "1" && control.unit !== "count" ? ` ${control.unit}` : "";
  const range = rangeText(name, minimum, maximum);
  if (control.badInput) return `${name}: not a number${range}`;
  const { value, problem } = parseDecimal(control.value);
  if (problem) return `${name}: ${problem}${range}`;
  if (control.type === "integer" && !Number.isInteger(value)) return `${name}: must be a whole number${range}`;
  if (minimum !== undefined && minimum !== null && /** @type {number} */ (value) < Number(minimum)) return `${name}: must be at least ${minimum}${unit}${range}`;
  if (maximum !== undefined && maximum !== null && /** @type {number} */ (value) > Number(maximum)) return `${name}: must be at most ${maximum}${unit}${range}`;
  return null;
}

/**
 * "a=1&methods=rk4,exact": values URI-encoded, the commas of a list kept readable.
 * @param {[string, string][]} pairs
 * @returns {string}
 */
export function toQuery(pairs) {
  return pairs.map(([k, v]) => `${k}=${encodeURIComponent(v).replace(/%2C/gi, ",")}`).join("&");
}

/**
 * Check the controls and read them as a query: {errors: [[field, message]], query}.
 * controls: [{name, kind: number|boolean|choice|text|fluid|methods, value, checked?, methods?, shown, ...}];
 * a control that is not shown is left to the API's default. `knownFluid(id)` says whether a fluid id can be run.
 * @param {Control[]} controls
 * @param {(id: string) => boolean} [knownFluid]
 * @returns {{errors: [string, string][], query: string}}
 */
export function readQuery(controls, knownFluid = () => true) {
  const errors = [];
  const pairs = [];
  for (const c of controls) {
    if (!c.shown) continue;
    switch (c.kind) {
      case "number": {
        if (c.optional && String(c.value ?? "").trim() === "") break; // left empty: the API's default
        const problem = checkNumber(c);
        if (problem) errors.push([c.name, problem]);
        pairs.push([c.name, apiNumber(c.value)]);
        break;
      }
      case "boolean":
        pairs.push([c.name, c.checked ? "true" : "false"]);
        break;
      case "fluid":
        if (!knownFluid(c.value)) errors.push([c.name, "fluid: choose a fluid from the list"]);
        pairs.push([c.name, c.value]);
        break;
      case "methods":
        if (!c.methods.length) errors.push([c.name, "methods: tick at least one method"]);
        pairs.push([c.name, c.methods.join(",")]);
        break;
      default:
        pairs.push([c.name, c.value]);
    }
  }
  return { errors, query: toQuery(pairs) };
}

/**
 * The typed values of the named controls that are shown, checked as for a run: {errors, body} for a JSON request
 * (numbers as numbers, booleans as booleans). Names without a control are skipped.
 * @param {Control[]} controls
 * @param {string[]} names
 * @param {(id: string) => boolean} [knownFluid]
 * @returns {{errors: [string, string][], body: Record<string, any>}}
 */
export function readBody(controls, names, knownFluid = () => true) {
  const errors = [];
  const body = {};
  const byName = new Map(controls.map((c) => [c.name, c]));
  for (const name of names) {
    const c = byName.get(name);
    if (!c || !c.shown) continue;
    switch (c.kind) {
      case "number": {
        if (c.optional && String(c.value ?? "").trim() === "") break; // left empty: the API's default
        const problem = checkNumber(c);
        if (problem) errors.push([name, problem]);
        else body[name] = parseDecimal(c.value).value;
        break;
      }
      case "boolean":
        body[name] = Boolean(c.checked);
        break;
      case "fluid":
        if (!knownFluid(c.value)) errors.push([name, "fluid: choose a fluid from the list"]);
        body[name] = c.value;
        break;
      case "methods":
        body[name] = [...c.methods];
        break;
      default:
        body[name] = c.value;
    }
  }
  return { errors, body };
}

/**
 * The methods a link asks for: every `methods` parameter, each repeated or comma-separated.
 * @param {URLSearchParams} query
 * @returns {string[]}
 */
export function linkMethods(query) {
  return query
    .getAll("methods")
    .flatMap((v) => v.split(","))
    .map((v) => v.trim())
    .filter(Boolean);
}

/**
 * A boolean as a link writes it.
 * @param {unknown} value
 * @returns {boolean}
 */
export function linkBoolean(value) {
  return TRUE_WORDS.includes(String(value).toLowerCase());
}

/**
 * Which truths to tick when the drag law changes: a law without a closed form cannot run the exact solution,
 * so its truth (the reference) takes the place of any other ticked truth; a law with one goes back to its own
 * truth when only another truth is ticked. law: {truth, exact}; checked: the ticked method names.
 * Returns {uncheck: [...], check: [...], replaced: bool} (replaced: a truth was taken away that this law cannot run).
 * @param {{truth?: string | null, exact?: boolean} | null | undefined} law
 * @param {string[]} checked
 * @param {string[]} truths
 * @returns {{uncheck: string[], check: string[], replaced: boolean}}
 */
export function truthChange(law, checked, truths) {
  const none = { uncheck: [], check: [], replaced: false };
  if (!law || !law.truth) return none;
  const wanted = law.truth;
  const others = truths.filter((t) => t !== wanted && checked.includes(t));
  if (!others.length) return none;
  if (law.exact && checked.includes(wanted)) return none;
  return { uncheck: others, check: checked.includes(wanted) ? [] : [wanted], replaced: !law.exact };
}

// ---------------------------------------------------------------- the form in the page

/**
 * A field of the form ([data-param]): an <input>, a <select> or (the methods) a <fieldset>, read by its data-kind.
 * Which members it has follows from that kind, so it is typed as an input and a select at once.
 * @typedef {HTMLInputElement & HTMLSelectElement & {dataset: {param: string, kind: string}}} FormControl
 */
/**
 * A lab unit's choice beside a number field (see `addUnitChoices`).
 * @typedef {HTMLSelectElement & {dataset: {unitFor: string}}} UnitSelect
 */

/**
 * The factor from a number field's shown unit to SI (1 when it is shown in SI).
 * @param {HTMLElement} el
 * @returns {number}
 */
function unitFactor(el) {
  return Number(el.dataset.factor ?? 1);
}

/**
 * A control of the form as the pure functions above read it (numbers in SI, whatever unit they are shown in).
 * @param {FormControl} el
 * @returns {Control}
 */
function describe(el) {
  const kind = el.dataset.kind;
  return {
    name: el.dataset.param,
    kind,
    value: kind === "methods" ? "" : kind === "number" ? toSI(el.value, unitFactor(el)) : el.value,
    checked: Boolean(el.checked),
    methods: kind === "methods" ? [.../** @type {NodeListOf<HTMLInputElement>} */ (el.querySelectorAll('input[name="methods"]:checked'))].map((b) => b.value) : [],
    shown: !el.closest("[hidden]"),
    optional: Boolean(el.closest("[data-optional-field]")),
    minimum: el.dataset.minimum,
    maximum: el.dataset.maximum,
    type: el.dataset.type,
    unit: el.dataset.unit,
    badInput: Boolean(el.validity?.badInput),
  };
}

/**
 * The fluid as the list shows it: "Water — η 0.0010016 Pa·s, ρ 998.21 kg/m³, 20 °C".
 * @param {any} f a fluid of GET /fluids
 * @param {Record<string, any> | undefined} fields the catalogue's fields
 * @returns {string}
 */
export function fluidOptionText(f, fields) {
  const eta = fields?.viscosity_pa_s;
  const rho = fields?.density_kg_m3;
  const t = formatNumber(f.temperature_c, 4);
  return `${fluidName(f)} — ${eta?.symbol ?? "η"} ${formatNumber(f.viscosity_pa_s, 4)} ${eta?.unit ?? "Pa·s"}, ${rho?.symbol ?? "ρ"} ${formatNumber(f.density_kg_m3, 5)} ${rho?.unit ?? "kg/m³"}, ${t} °C`;
}

/**
 * The parameter form. `status(text, kind)` reports on the page's status line.
 * Fields are found by their data-param; errors go into the [data-error-for] slot of their field, or #form-error.
 */
export class ParamsForm {
  /**
   * @param {HTMLFormElement} form
   * @param {Catalogue} catalogue
   * @param {{status: (text: string, kind?: string) => void}} options
   */
  constructor(form, catalogue, { status }) {
    this.form = form;
    this.cat = catalogue;
    this.status = status;
    /** @type {string} */
    this.custom = catalogue.customFluid;
    this.fluidSelect = /** @type {FormControl} */ (this.input("fluid"));
    this.methodBoxes = [.../** @type {NodeListOf<HTMLInputElement>} */ (form.querySelectorAll('input[name="methods"]'))];
    this.gravityButtons = [.../** @type {NodeListOf<HTMLButtonElement>} */ (form.querySelectorAll("[data-gravity]"))];
    this.formError = /** @type {HTMLElement} */ (form.querySelector("#form-error"));
    /** @type {any[]} the table's fluids, as GET /fluids lists them */
    this.fluids = [];
    /** @type {Map<string, any>} */
    this.fluidById = new Map();
    /** @type {any} */
    this.lastTableFluid = null;
    /** @type {((id: string) => void)[]} */
    this.fluidListeners = [];
  }

  // ------------------------------------------------ lab units

  /** A unit choice beside every number field whose SI unit has lab units (mass, lengths, viscosity). */
  addUnitChoices() {
    for (const el of this.params()) {
      const choices = el.dataset.kind === "number" ? UNIT_CHOICES[el.dataset.unit] : undefined;
      if (!choices) continue;
      const select = document.createElement("select");
      select.className = "unit-choice";
      select.id = `${el.id}-unit`;
      select.dataset.unitFor = el.dataset.param;
      const label = el.labels?.[0]?.textContent?.replace(/\s*\[.*\]\s*$/, "").trim() ?? el.dataset.param;
      select.setAttribute("aria-label", `Unit of ${label}`);
      for (const [unit, factor] of choices) {
        const option = document.createElement("option");
        option.value = unit;
        option.textContent = unit;
        option.dataset.factor = String(factor);
        option.selected = factor === 1;
        select.append(option);
      }
      el.insertAdjacentElement("afterend", select);
      select.addEventListener("change", () => this.changeUnit(el, select));
    }
  }

  /**
   * @param {FormControl} el
   * @returns {HTMLSelectElement | null}
   */
  unitSelect(el) {
    return this.form.querySelector(`select[data-unit-for="${CSS.escape(el.dataset.param)}"]`);
  }

  /**
   * Show a number field in another unit: the same quantity, written anew; the label says the unit.
   * @param {FormControl} el
   * @param {HTMLSelectElement} select
   */
  changeUnit(el, select) {
    const si = toSI(el.value, unitFactor(el));
    const option = select.selectedOptions[0];
    el.dataset.factor = option.dataset.factor;
    el.value = fromSI(si, unitFactor(el));
    const unit = el.labels?.[0]?.querySelector(".unit");
    if (unit) unit.textContent = `[${option.value.replace(/ \(.*\)$/, "")}]`;
    el.dispatchEvent(new Event("input", { bubbles: true }));
  }

  /** Choose the units a link names ({field: unit}); the rest shown in SI. */
  setUnits(choices) {
    for (const select of /** @type {NodeListOf<UnitSelect>} */ (this.form.querySelectorAll("select[data-unit-for]"))) {
      const el = this.input(select.dataset.unitFor);
      const wanted = [...select.options].find((o) => o.value === choices[select.dataset.unitFor]) ?? [...select.options].find((o) => o.dataset.factor === "1");
      if (!wanted || !el || wanted.selected) continue;
      wanted.selected = true;
      this.changeUnit(el, select);
    }
  }

  /** The fields shown in lab units, for the share link: {field: unit}. */
  shownUnits() {
    const out = {};
    for (const select of /** @type {NodeListOf<UnitSelect>} */ (this.form.querySelectorAll("select[data-unit-for]"))) {
      const option = select.selectedOptions[0];
      if (option && option.dataset.factor !== "1") out[select.dataset.unitFor] = option.value;
    }
    return out;
  }

  /** The share link's query: the run's (SI, as the API reads it) and the units the form shows, if not SI. */
  linkQuery(query) {
    const units = unitsParam(this.shownUnits());
    return units ? `${query}&units=${units}` : query;
  }

  /**
   * Write an SI value (text) into a number field, in the unit it is shown in.
   * @param {FormControl} el
   * @param {string} siText
   */
  setNumber(el, siText) {
    el.value = fromSI(siText, unitFactor(el));
  }

  /** A number field's value in SI (NaN when it is empty or no number). */
  numberSI(name) {
    const el = this.input(name);
    const value = el ? parseDecimal(toSI(el.value, unitFactor(el))).value : undefined;
    return value ?? NaN; // empty or no number: NaN (Number("") would be 0)
  }

  /** Wire the form's own controls (the run and the presets are wired by the page). */
  listen() {
    this.addUnitChoices();
    this.form.addEventListener("input", (event) => {
      const target = /** @type {HTMLInputElement} */ (event.target);
      if (target.name === "methods") this.clearFieldError("methods");
      else if (target.id) this.clearFieldError(target.id);
    });
    this.fluidSelect.addEventListener("change", () => this.onFluidChange());
    this.input("drag")?.addEventListener("change", () => this.onDragChange());
    this.input("orientation")?.addEventListener("change", () => this.updateVisibility());
    this.input("container")?.addEventListener("change", () => this.updateVisibility());
    this.input("gravity_m_per_s2")?.addEventListener("input", () => this.showGravityPreset());
    for (const button of this.gravityButtons) button.addEventListener("click", () => this.useGravityPreset(button));
  }

  // ------------------------------------------------ controls and errors

  /**
   * Every request control in form order: number, boolean, choice and text fields, the fluid and the methods.
   * @returns {FormControl[]}
   */
  params() {
    return [.../** @type {NodeListOf<FormControl>} */ (this.form.querySelectorAll("[data-param]"))];
  }

  /**
   * The field of a request field's name, if the form has it.
   * @param {string} name
   * @returns {FormControl | null}
   */
  input(name) {
    return this.form.querySelector(`[data-param="${CSS.escape(name)}"]`);
  }

  isShown(name) {
    const control = this.input(name);
    return Boolean(control) && !/** @type {FormControl} */ (control).closest("[hidden]");
  }

  isCustom() {
    return this.fluidSelect.value === this.custom;
  }

  knownFluid = (id) => id === this.custom || this.fluidById.has(id);

  /**
   * @param {string} field
   * @returns {HTMLElement | null}
   */
  errorSlot(field) {
    return this.form.querySelector(`[data-error-for="${CSS.escape(field)}"]`);
  }

  /** Show an error in its field's slot: in words with the field's label, the API's own message on a second line. */
  setFieldError(field, message) {
    const slot = this.errorSlot(field) ?? this.formError;
    const named = String(message).match(/^([a-z][a-z0-9_]*): /)?.[1] ?? field;
    const spec = this.cat.field?.(named);
    const { text, api } = humanMessage(message, named, spec?.label, spec?.unit);
    if (slot.textContent.includes(text)) return;
    const line = document.createElement("span");
    line.className = "error-text";
    line.textContent = text;
    if (slot.childNodes.length) slot.append(" ");
    slot.append(line);
    if (api) {
      const code = document.createElement("code");
      code.className = "api-message";
      code.textContent = api;
      slot.append(code);
    }
    slot.hidden = false;
    const control = this.input(field);
    if (control) {
      control.setAttribute("aria-invalid", "true");
      control.closest(".field, .methods")?.classList.add("has-error");
    }
  }

  clearFieldError(field) {
    const slot = this.errorSlot(field);
    if (slot) {
      slot.textContent = "";
      slot.hidden = true;
    }
    const control = this.input(field);
    if (control) {
      control.removeAttribute("aria-invalid");
      control.closest(".field, .methods")?.classList.remove("has-error");
    }
  }

  clearErrors() {
    for (const slot of /** @type {NodeListOf<HTMLElement>} */ (this.form.querySelectorAll("[data-error-for]"))) this.clearFieldError(slot.dataset.errorFor);
    this.formError.textContent = "";
    this.formError.hidden = true;
  }

  hasErrors() {
    return Boolean(this.form.querySelector("[aria-invalid]"));
  }

  showErrors(errors) {
    for (const [field, message] of errors) this.setFieldError(field, message);
    const first = errors[0]?.[0];
    const target = first === "methods" ? this.methodBoxes[0] : first ? this.input(first) : null;
    if (target && !target.closest("[hidden]")) target.focus();
  }

  /** A 422 body as [[field, message]]: a field the form shows, else "form". */
  apiErrors(body) {
    return refusals(body, (field) => this.isShown(field));
  }

  // ------------------------------------------------ values

  /** Check the whole form; {errors, query}. The query is the run's share state. */
  readForm() {
    return readQuery(this.params().map(describe), this.knownFluid);
  }

  /** The typed values of the named fields that are shown, checked as for a run; their old errors cleared. */
  readFields(names) {
    for (const name of names) if (this.isShown(name)) this.clearFieldError(name);
    return readBody(this.params().map(describe), names, this.knownFluid);
  }

  /** The ticked methods with their kinds. */
  checkedMethods() {
    return this.methodBoxes.filter((b) => b.checked).map((b) => ({ name: b.value, kind: b.dataset.kind }));
  }

  currentFluid() {
    return this.fluidSelect.value;
  }

  onFluidShown(listener) {
    this.fluidListeners.push(listener);
  }

  // ------------------------------------------------ what is shown

  /** Show the fields that only matter for some choices: the custom fluid's, the drag law's own, the vertical's. */
  updateVisibility() {
    for (const block of /** @type {NodeListOf<HTMLElement>} */ (this.form.querySelectorAll("[data-show-when]"))) {
      const [name, value] = /** @type {string} */ (block.dataset.showWhen).split("=");
      const control = this.input(name);
      block.hidden = !control || control.value !== value;
    }
    const law = this.input("drag")?.value;
    const used = this.cat.fieldsOfLaw(law);
    for (const block of /** @type {NodeListOf<HTMLElement>} */ (this.form.querySelectorAll("[data-law-field]"))) block.hidden = !used.includes(block.dataset.lawField);
    this.showLaw();
    this.showGravityPreset();
  }

  /** The chosen drag law's formula and description, under the list. */
  showLaw() {
    const box = /** @type {HTMLElement | null} */ (this.form.querySelector("#drag-law"));
    const law = this.cat.law(this.input("drag")?.value);
    if (!box || !law) return;
    /** @type {Element} */ (box.querySelector(".law-formula")).textContent = law.formula;
    /** @type {Element} */ (box.querySelector(".law-description")).textContent = law.description;
    box.title = law.reference;
  }

  showGravityPreset() {
    const g = this.input("gravity_m_per_s2");
    for (const button of this.gravityButtons)
      button.setAttribute("aria-pressed", String(Boolean(g) && Number(/** @type {FormControl} */ (g).value) === Number(button.dataset.gravity)));
  }

  useGravityPreset(button) {
    /** @type {FormControl} */ (this.input("gravity_m_per_s2")).value = /** @type {string} */ (button.dataset.gravity);
    this.clearFieldError("gravity_m_per_s2");
    this.showGravityPreset();
  }

  // ------------------------------------------------ fluids

  /** Fill the fluid list from GET /fluids (the custom fluid stays last). */
  setFluids(fluids) {
    this.fluids = fluids;
    const custom = this.fluidSelect.querySelector(`option[value="${CSS.escape(this.custom)}"]`);
    for (const f of fluids) {
      this.fluidById.set(f.id, f);
      const option = document.createElement("option");
      option.value = f.id;
      option.textContent = fluidOptionText(f, this.cat.fields);
      this.fluidSelect.insertBefore(option, custom);
    }
  }

  showFluidInfo() {
    this.updateVisibility();
    for (const listener of this.fluidListeners) listener(this.fluidSelect.value);
    const info = /** @type {HTMLElement} */ (this.form.querySelector("#fluid-info"));
    const summary = /** @type {Element} */ (info.querySelector(".fluid-summary"));
    const f = this.fluidById.get(this.fluidSelect.value);
    /** @type {HTMLElement} */ (info.querySelector(".fluid-source")).hidden = this.isCustom() || !f;
    if (this.isCustom() || !f) {
      summary.textContent = this.isCustom() ? t("js.fluid.enter_custom") : "";
      this.showTemperature(null); // a custom fluid has its properties, not a state: no temperature or fraction to send
      return;
    }
    this.lastTableFluid = f;
    const eta = this.cat.field("viscosity_pa_s");
    const rho = this.cat.field("density_kg_m3");
    summary.textContent = t("js.fluid.summary", {
      eta: `${eta?.symbol ?? "η"} = ${formatNumber(f.viscosity_pa_s, 5)} ${eta?.unit ?? "Pa·s"}`,
      rho: `${rho?.symbol ?? "ρ"} = ${formatNumber(f.density_kg_m3, 5)} ${rho?.unit ?? "kg/m³"}`,
      temperature: formatNumber(f.temperature_c, 4),
    });
    /** @type {Element} */ (info.querySelector(".fluid-notes")).textContent = f.notes;
    /** @type {Element} */ (info.querySelector(".fluid-cite")).textContent = t("js.fluid.source", { source: f.source });
    this.showTemperature(f);
  }

  /** A fluid with a property model takes a temperature within its range, a mixture a mass fraction; empty, the table's own. */
  showTemperature(f) {
    const box = /** @type {HTMLElement | null} */ (this.form.querySelector("#fluid-temperature"));
    const control = this.input("temperature_c");
    if (!box || !control) return;
    const range = f?.model ? f.temperature_range_c : null;
    box.hidden = this.isCustom() || !range;
    if (box.hidden) return;
    if (this.temperatureFluid !== f.id) control.value = "";
    this.temperatureFluid = f.id;
    this.showTemperatureRange(f);
    control.placeholder = t("js.fluid.table_value", { value: formatNumber(f.temperature_c, 4) });
    control.dataset.tableValue = String(f.reference_temperature_c ?? f.temperature_c); // where an empty field's slider sits
    const fraction = this.input("mass_fraction");
    const fractionBox = /** @type {HTMLElement | null | undefined} */ (fraction?.closest("[data-field]"));
    if (!fraction || !fractionBox) return;
    const fractions = f.mass_fraction_range;
    fractionBox.hidden = !fractions;
    if (!fractions) return;
    if (this.fractionFluid !== f.id) fraction.value = "";
    this.fractionFluid = f.id;
    fraction.min = fraction.dataset.minimum = String(fractions[0]);
    fraction.max = fraction.dataset.maximum = String(fractions[1]);
    fraction.placeholder = t("js.fluid.table_value", { value: formatNumber(f.mass_fraction, 4) });
    const hint = this.form.querySelector("#mass_fraction-hint");
    if (hint) hint.textContent = t("js.fluid.fraction_hint", {
        lo: formatNumber(fractions[0], 4),
        hi: formatNumber(fractions[1], 4),
        table: formatNumber(f.mass_fraction, 4),
      });
  }

  /** The temperature control's range and hint for the fluid's state (a mixture's range follows its fraction). */
  showTemperatureRange(f) {
    const control = this.input("temperature_c");
    const range = f?.temperature_range_c;
    if (!control || !range || f.model_kind === "fixed_point") return;
    control.min = control.dataset.minimum = String(range[0]);
    control.max = control.dataset.maximum = String(range[1]);
    const hint = this.form.querySelector("#temperature_c-hint");
    const table = formatNumber(f.reference_temperature_c ?? f.temperature_c, 4);
    if (hint) hint.textContent = t("js.fluid.temperature_hint", { lo: formatNumber(range[0], 5), hi: formatNumber(range[1], 5), table });
  }

  /**
   * The fluid's state as the form asks for it: [id, temperature, fraction], "" for what is left to the table; null for a custom fluid.
   * @returns {[string, string, string] | null}
   */
  fluidState() {
    if (this.isCustom()) return null;
    /** @param {string} name */
    const value = (name) => (this.isShown(name) ? apiNumber(toSI(/** @type {FormControl} */ (this.input(name)).value, unitFactor(/** @type {FormControl} */ (this.input(name))))) : "");
    return [this.fluidSelect.value, value("temperature_c"), value("mass_fraction")];
  }

  /** Take a fluid of the table into the form (as choosing it in the list would). */
  selectFluid(id) {
    if (!this.fluidById.has(id)) return;
    this.fluidSelect.value = id;
    this.onFluidChange();
  }

  onFluidChange() {
    this.clearFieldError("fluid");
    if (this.isCustom() && this.lastTableFluid) {
      for (const name of ["viscosity_pa_s", "density_kg_m3"]) {
        const control = this.input(name);
        if (control && !control.value) this.setNumber(control, String(this.lastTableFluid[name]));
      }
    }
    if (!this.isCustom()) ["viscosity_pa_s", "density_kg_m3"].forEach((n) => this.clearFieldError(n));
    this.showFluidInfo();
  }

  /** A drag law without a closed form: offer its truth (the reference solution) in place of the exact one. */
  onDragChange() {
    this.updateVisibility();
    const law = this.cat.law(this.input("drag")?.value);
    /** @type {(name: string) => HTMLInputElement | null} */
    const box = (name) => this.form.querySelector(`input[name="methods"][value="${CSS.escape(name)}"]`);
    const checked = this.methodBoxes.filter((b) => b.checked).map((b) => b.value);
    const change = truthChange(law, checked, this.cat.truths.filter((t) => box(t)));
    // Every method of the catalogue has its box (the truths changed are among those that have one).
    for (const name of change.uncheck) /** @type {HTMLInputElement} */ (box(name)).checked = false;
    for (const name of change.check) /** @type {HTMLInputElement} */ (box(name)).checked = true;
    if (change.replaced) {
      const gone = change.uncheck.map((n) => this.cat.methodLabel(n).toLowerCase()).join(", ");
      const used = this.cat.methodLabel(law.truth).toLowerCase();
      this.status(t("js.form.truth_change", { law: law.label, used, gone }), "info");
    }
  }

  // ------------------------------------------------ defaults, presets, links

  setDefaults() {
    for (const el of this.params()) {
      const kind = el.dataset.kind;
      if (kind === "number") this.setNumber(el, el.dataset.default ?? "");
      else if (kind === "text") el.value = el.dataset.default ?? "";
      else if (kind === "boolean") el.checked = el.dataset.default === "true";
      else if (kind === "choice") el.value = /** @type {string} */ (el.dataset.default);
    }
    const defaults = /** @type {string} */ (this.form.dataset.defaultMethods).split(",");
    for (const box of this.methodBoxes) box.checked = defaults.includes(box.value);
    this.fluidSelect.value = /** @type {string} */ (this.form.dataset.defaultFluid);
    this.clearErrors();
    this.showFluidInfo();
  }

  /** Put values into the form, by request field name (a preset's fields, or the service's answer). */
  applyFields(fields) {
    for (const [name, value] of Object.entries(fields)) {
      const el = this.input(name);
      if (!el) continue;
      this.clearFieldError(name);
      switch (el.dataset.kind) {
        case "fluid":
          if (this.knownFluid(value)) el.value = value;
          else this.setFieldError(name, `fluid: unknown fluid id "${value}"; choose one from the list`);
          break;
        case "boolean":
          el.checked = value === true;
          break;
        case "methods":
          for (const box of this.methodBoxes) box.checked = value.includes(box.value);
          break;
        case "number":
          this.setNumber(el, String(value));
          break;
        default:
          el.value = String(value);
      }
    }
    const fluid = fields.fluid ?? this.fluidSelect.value;
    if ("temperature_c" in fields) this.temperatureFluid = fluid; // keep the given temperature for this fluid
    if ("mass_fraction" in fields) this.fractionFluid = fluid;
    this.showFluidInfo();
    this.onDragChange();
  }

  /**
   * Use a preset of the catalogue: a fluid preset's fields on the defaults, or a computed preset from the service
   * (its endpoint takes the form's fields and answers the fields to apply). True when the form is ready to run.
   */
  async usePreset(name) {
    const preset = this.cat.preset(name);
    if (!preset) return false;
    if (!preset.endpoint) {
      this.setDefaults();
      this.applyFields(preset.fields ?? {});
      return !this.hasErrors();
    }
    this.clearErrors();
    const { errors, body } = this.readFields(this.cat.request(requestOfEndpoint(preset.endpoint)));
    if (errors.length) {
      this.showErrors(errors);
      this.status(t("js.preset.invalid", { preset: preset.label }), "error");
      return false;
    }
    this.status(t("js.preset.asking", { preset: preset.label.toLowerCase() }), "busy");
    let answer;
    try {
      answer = await postJson(preset.endpoint, body);
    } catch (error) {
      this.status(t("js.preset.failed", { preset: preset.label.toLowerCase(), error: /** @type {Error} */ (error).message }), "error");
      return false;
    }
    if (answer.status === 422 && answer.data) {
      const refused = this.apiErrors(answer.data);
      this.showErrors(refused);
      this.status(t("js.preset.refused", { preset: preset.label.toLowerCase(), reasons: refused.map(([, m]) => m).join("; ") }), "error");
      return false;
    }
    if (!answer.ok || !answer.data?.fields) {
      this.status(t("js.preset.http", { preset: preset.label.toLowerCase(), status: answer.status }), "error");
      return false;
    }
    this.applyFields(answer.data.fields);
    return !this.hasErrors();
  }

  /** Fill the form from a link's query; false when the query holds no field of the form. */
  applyQuery(search) {
    const query = new URLSearchParams(search);
    const known = this.params().map((el) => el.dataset.param);
    if (![...query.keys()].some((k) => known.includes(k))) return false;
    this.setUnits(readUnitsParam(query.get("units")));
    this.setDefaults();
    for (const el of this.params()) {
      const name = el.dataset.param;
      if (!query.has(name) || ["fluid", "methods"].includes(el.dataset.kind)) continue;
      const value = /** @type {string} */ (query.get(name));
      if (el.dataset.kind === "boolean") el.checked = linkBoolean(value);
      else if (el.dataset.kind === "choice") {
        if ([...el.options].some((o) => o.value === value)) el.value = value;
        else this.setFieldError(name, `${name}: unknown choice "${value}" in the link`);
      } else if (el.dataset.kind === "number") this.setNumber(el, value);
      else el.value = value;
    }
    if (query.has("temperature_c")) this.temperatureFluid = query.get("fluid"); // keep the link's temperature
    if (query.has("mass_fraction")) this.fractionFluid = query.get("fluid");
    const custom = query.get("fluid") === this.custom || (!query.has("fluid") && query.has("viscosity_pa_s"));
    if (custom) this.fluidSelect.value = this.custom;
    else if (query.has("fluid")) {
      const id = /** @type {string} */ (query.get("fluid"));
      if (this.fluidById.has(id)) this.fluidSelect.value = id;
      else this.setFieldError("fluid", `fluid: unknown fluid id "${id}" in the link; choose one from the list`);
    }
    if (query.has("methods")) {
      const wanted = linkMethods(query);
      for (const box of this.methodBoxes) box.checked = wanted.includes(box.value);
      const unknown = wanted.filter((w) => !this.methodBoxes.some((b) => b.value === w));
      if (unknown.length) this.setFieldError("methods", `methods: unknown method ${unknown.join(", ")} in the link`);
    }
    this.showFluidInfo();
    return true;
  }
}

// ---------------------------------------------------------------- share state

/**
 * The page's address now holds the run's query: the share field and the permalink follow it.
 * @param {string} query
 * @param {{field: HTMLInputElement, permalink: HTMLAnchorElement}} controls
 */
export function showShareLink(query, { field, permalink }) {
  history.replaceState(null, "", `${location.pathname}?${query}`);
  const url = location.href;
  field.value = url;
  permalink.href = url;
}

/**
 * Copy the share link, or select it where the clipboard is not allowed.
 * @param {HTMLInputElement} field
 * @param {HTMLElement} button
 */
export async function copyLink(field, button) {
  const url = field.value || location.href;
  try {
    await navigator.clipboard.writeText(url);
    button.textContent = t("js.share.copied");
  } catch {
    field.select();
    button.textContent = t("js.share.select");
  }
  setTimeout(() => {
    button.textContent = t("js.share.copy");
  }, 2000);
}
