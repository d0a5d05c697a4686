// The results as text: the status line, one box per method, the table of final states, the summary of
// the system, the warnings and the legends. Labels and colours come from the catalogue; every number from
// the API reaches the DOM through textContent.

import { el, swatch } from "./dom.js";
import { formatCount, formatNumber, formatQuantity } from "./format.js";
import { language, t } from "./i18n.js";
import { ENERGY_LABELS, ENERGY_TERMS } from "./run.js";

/** @import { Catalogue } from "./catalogue.js" */
/** @import { Run, RunMethod } from "./run.js" */

/**
 * The page's element of this id, typed as the caller takes it (an input where a field is read): the template writes
 * every id the page asks for.
 * @template {HTMLElement} [T=HTMLElement]
 * @param {string} id
 * @returns {T}
 */
const $ = (id) => /** @type {T} */ (document.getElementById(id));

/**
 * The page's status line; kind is info, busy, ok or error.
 * @param {string} text
 * @param {string} [kind]
 */
export function setStatus(text, kind = "info") {
  const node = $("status");
  node.textContent = text;
  node.dataset.kind = kind;
}

/**
 * Colour the swatches the template wrote ([data-swatch] holds the method's name).
 * @param {ParentNode} root
 * @param {Catalogue} catalogue
 */
export function paintSwatches(root, catalogue) {
  for (const node of /** @type {NodeListOf<HTMLElement>} */ (root.querySelectorAll("[data-swatch]"))) node.style.setProperty("--swatch", catalogue.methodColour(node.dataset.swatch));
}

/**
 * @param {string} field
 * @param {number | null | undefined} value
 * @param {number} [digits]
 */
function valueSpan(field, value, digits = 6) {
  const span = el("span", "value", formatNumber(value, digits));
  span.dataset.field = field;
  span.dataset.value = value === null || value === undefined ? "" : String(value);
  return span;
}

/**
 * @param {string} field
 * @param {number | null | undefined} value
 */
function countSpan(field, value) {
  const span = el("span", "value", value === null || value === undefined ? "—" : formatCount(value));
  span.dataset.field = field;
  span.dataset.value = value === null || value === undefined ? "" : String(value);
  return span;
}

/**
 * @param {HTMLElement} dl
 * @param {string} term
 * @param {...(Node | string)} content
 */
function row(dl, term, ...content) {
  const div = el("div");
  div.append(el("dt", "", term));
  const dd = el("dd");
  dd.append(...content);
  div.append(dd);
  dl.append(div);
  return dd;
}

/**
 * One box per method: its final state, its cost, its errors, and whether (and where) it diverged.
 * @param {Run} run
 * @param {Catalogue} catalogue
 */
export function renderFinals(run, catalogue) {
  const box = $("finals");
  box.replaceChildren();
  $("finals-time").textContent = `t = ${formatNumber(run.duration)} s`;
  for (const m of run.methods) {
    const r = m.result;
    const card = el("article", `final-box${r.diverged ? " is-diverged" : ""}`);
    card.dataset.method = m.name;
    const head = el("h4");
    head.append(swatch(m.color), el("code", "", m.name), el("span", "badge", catalogue.kindLabel(r.kind)));
    head.title = catalogue.methodLabel(m.name);
    card.append(head);
    const dl = el("dl");
    row(dl, "x(T)", valueSpan("final-x", r.final.x_m), " m");
    row(dl, "v(T)", valueSpan("final-v", r.final.v_m_per_s), " m/s");
    row(dl, t("js.results.steps"), countSpan("steps", r.steps));
    row(dl, t("js.results.evaluations"), countSpan("rhs-evaluations", r.rhs_evaluations));
    if (m.name === run.truthName) row(dl, t("js.results.error"), el("span", "muted", t("js.results.truth")));
    else {
      row(dl, t("js.results.error_t"), valueSpan("final-error", r.final_abs_error_m, 3), r.final_abs_error_m === null ? "" : " m");
      row(dl, t("js.results.max_error"), valueSpan("max-error", r.max_abs_error_m, 3), r.max_abs_error_m === null ? "" : " m");
    }
    card.append(dl);
    if (r.diverged) {
      const at = r.diverged_at_step;
      const msg = el("p", "diverged", at ? t("js.results.diverged_at", { step: formatCount(at), time: formatNumber(r.diverged_at_t_s, 4) }) : t("js.results.diverged"));
      msg.dataset.field = "diverged";
      card.append(msg);
    } else if (r.largest_stable_time_step_s !== undefined) {
      const h = run.data.parameters.time_step_s;
      const largest = r.largest_stable_time_step_s;
      if (largest === null) card.append(el("p", "note", t("js.results.unstable")));
      else if (largest < h) card.append(el("p", "note", t("js.results.stable_below", { h: formatNumber(largest, 3) })));
    }
    box.append(card);
  }
}

/**
 * The same final states as a table.
 * @param {Run} run
 * @param {Run | null} [pinned]
 */
export function renderTable(run, pinned = null) {
  const body = /** @type {HTMLTableSectionElement} */ ($("final-table").querySelector("tbody"));
  body.replaceChildren();
  /** @type {Element} */ (document.querySelector(".final-table-time")).textContent = pinned
    ? t("js.results.time_pinned", { time: formatNumber(run.duration), pinned: formatNumber(pinned.duration) })
    : `t = ${formatNumber(run.duration)} s`;
  const rows = /** @type {[RunMethod, Run, boolean][]} */ ([...run.methods.map((m) => [m, run, false]), ...(pinned ? pinned.methods.map((m) => [m, pinned, true]) : [])]);
  for (const [m, owner, isPinned] of rows) {
    const r = m.result;
    const tr = el("tr", isPinned ? "pinned-row" : "");
    tr.dataset.method = m.name;
    if (isPinned) tr.dataset.pinned = "true";
    const th = el("th", "", isPinned ? t("js.results.pinned_name", { name: m.name }) : m.name);
    th.scope = "row";
    const isTruth = m.name === owner.truthName;
    tr.append(
      th,
      el("td", "num", formatNumber(r.final.x_m)),
      el("td", "num", formatNumber(r.final.v_m_per_s)),
      el("td", "num", r.steps === null ? "—" : formatCount(r.steps)),
      el("td", "num", formatCount(r.rhs_evaluations)),
      el("td", "num", isTruth ? t("js.results.truth") : formatNumber(r.final_abs_error_m, 3)),
      el("td", "num", isTruth ? t("js.results.truth") : formatNumber(r.max_abs_error_m, 3)),
      el("td", "", r.diverged ? (r.diverged_at_step ? t("js.results.at_step", { step: formatCount(r.diverged_at_step) }) : t("js.results.yes")) : t("js.results.no")),
    );
    body.append(tr);
  }
}

/**
 * Which drag law fits the run's Reynolds numbers, as the service judged it.
 * @param {any} s the answer's system
 * @param {Catalogue} catalogue
 * @returns {string}
 */
function reynoldsNote(s, catalogue) {
  if (s.max_reynolds_number === null) return t("js.system.inviscid");
  if (s.valid_drag_law === undefined) return "";
  if (s.valid_drag_law === null) return t("js.system.drag_crisis");
  if (s.valid_drag_law === s.drag_law) return t("js.system.law_fits", { law: catalogue.dragLabel(s.drag_law) });
  return t("js.system.law_fits_better", { law: catalogue.dragLabel(s.valid_drag_law) });
}

/**
 * The summary of the system: every figure is one the service computed.
 * @param {any} s the answer's system
 * @param {any} p the answer's parameters
 * @param {Catalogue} catalogue
 */
export function renderSystem(s, p, catalogue) {
  const dl = $("system");
  dl.replaceChildren();
  const add = (key, term, text, note) => {
    const dd = row(dl, term, el("span", "value", text));
    dd.dataset.key = key;
    if (note) dd.append(el("span", "note", note));
  };
  const has = (v) => v !== undefined && v !== null;
  const q = (v, unit, d = 4) => formatQuantity(v, unit, d);
  const law = catalogue.dragLabel(s.drag_law);
  // c is the steady Stokes coefficient whatever the law; the law used may damp differently (below).
  const stokes = catalogue.law("stokes");
  add("drag", t("js.system.drag"), q(s.drag_coefficient_kg_per_s, "kg/s"), `${stokes ? `${stokes.label}, ${stokes.formula}; ` : ""}${t("js.system.law_used", { law })}`);
  if (has(s.effective_damping_kg_per_s) && s.effective_damping_kg_per_s !== s.drag_coefficient_kg_per_s)
    add("damping", t("js.system.damping"), q(s.effective_damping_kg_per_s, "kg/s"), t("js.system.of_law", { law }));
  add("zeta", t("js.system.zeta"), formatNumber(s.damping_ratio, 6), catalogue.regimeLabel(s.regime));
  add("f0", t("js.system.f0"), q(s.natural_frequency_hz, "Hz"), `ω₀ = ${q(s.natural_angular_frequency_rad_per_s, "rad/s")}`);
  const wd = s.damped_angular_frequency_rad_per_s;
  add("wd", t("js.system.wd"), wd === null ? t("js.system.none") : q(wd, "rad/s"), wd === null ? t("js.system.no_oscillation") : "");
  add("period", t("js.system.period"), s.damped_period_s === null ? t("js.system.none") : q(s.damped_period_s, "s"));
  add("q", t("js.system.q"), s.quality_factor === null ? t("js.system.none") : formatNumber(s.quality_factor, 4));
  // Above critical damping the motion fades with its slow root, not with γ: say which the time is.
  const slow = s.regime === "overdamped";
  add("decay", t("js.system.decay"), s.decay_time_s === null ? "∞" : q(s.decay_time_s, "s"), slow ? t("js.system.slow_root") : `1/γ, γ = ${q(s.decay_rate_per_s, "1/s")}`);
  add("logdec", t("js.system.logdec"), s.logarithmic_decrement === null ? t("js.system.none") : formatNumber(s.logarithmic_decrement, 4));
  const re = s.max_reynolds_number;
  add("re", t("js.system.re"), re === null ? t("js.system.none") : formatNumber(re, 3), reynoldsNote(s, catalogue));
  add("peak", t("js.system.peak"), q(s.peak_speed_m_per_s, "m/s"));
  add("energy", t("js.system.energy"), q(s.initial_energy_j, "J"), t("js.system.dissipated", { energy: q(s.energy_dissipated_j, "J"), time: formatNumber(p.duration_s) }));
  if (has(s.effective_mass_kg))
    add("mass", t("js.system.mass"), q(s.effective_mass_kg, "kg"), has(s.added_mass_kg) ? t("js.system.added_mass", { mass: q(s.added_mass_kg, "kg") }) : "");
  add("sphere", t("js.system.sphere"), q(s.sphere_density_kg_m3, "kg/m³"), t(s.lighter_than_fluid ? "js.system.fluid_density_lighter" : "js.system.fluid_density", { density: q(p.fluid.density_kg_m3, "kg/m³") }));
  if (p.orientation === "vertical" && has(s.equilibrium_position_m))
    add("equilibrium", t("js.system.equilibrium"), q(s.equilibrium_position_m, "m"), t("js.system.net_weight", { weight: q(s.net_weight_n, "N") }));
  if (has(s.penetration_depth_m))
    add("delta", t("js.system.delta"), q(s.penetration_depth_m, "m"), t("js.system.at_omega", { omega: q(s.oscillation_angular_frequency_rad_per_s, "rad/s") }));
  if (has(s.container_gap_m))
    add("container", t("js.system.container"), formatNumber(s.viscous_correction, 4), t("js.system.gap", { gap: q(s.container_gap_m, "m"), container: lowerInEnglish(catalogue.containerLabel(p.container)) }));
  add("stiff", t("js.system.stiff"), formatNumber(s.stiffness_ratio, 4));
}

/** A label inside an English sentence reads in lower case; German keeps its capitals (its nouns have them). */
const lowerInEnglish = (label) => (language() === "en" ? label.toLowerCase() : label);

/**
 * @param {string[]} warnings
 */
export function renderWarnings(warnings) {
  $("warning-list").replaceChildren(...warnings.map((w) => el("li", "", w)));
  $("warnings").hidden = warnings.length === 0;
}

/**
 * @param {string} label
 * @param {Node} key
 */
function legendItem(label, key) {
  const li = el("li");
  li.append(key, el("span", "", label));
  return li;
}

/**
 * The legends of the animation and the plots, and the error plot's title (which truth it is against).
 * @param {Run} run
 * @param {Record<string, string>} energyColours
 */
export function renderLegends(run, energyColours) {
  const item = (m) => legendItem(m.name, swatch(m.color, m.truth ? "dashed" : ""));
  for (const ul of document.querySelectorAll('[data-legend="methods"]')) ul.replaceChildren(...run.methods.map(item));
  const others = run.truth ? run.methods.filter((m) => m !== run.truth) : [];
  /** @type {Element} */ (document.querySelector('[data-legend="errors"]')).replaceChildren(...others.map(item));
  /** @type {Element} */ (document
    .querySelector('[data-legend="energy"]'))
    .replaceChildren(
      ...Object.keys(ENERGY_TERMS).map((term) =>
        legendItem(ENERGY_LABELS[term], swatch(energyColours[term], { total: "dashed", error: "dotted" }[term] ?? "")),
      ),
    );
  $("plot-err-title").textContent = t(`js.results.error_title.${run.truthName === "exact" ? "exact" : "reference"}`);
}

/**
 * The methods whose energy can be plotted; the previous choice stays when it is still there.
 * @param {Run} run
 */
export function fillEnergySelect(run) {
  /** @type {HTMLSelectElement} */
  const select = $("energy-method");
  const previous = select.value;
  select.replaceChildren(...run.methods.map((m) => el("option", "", m.name)));
  const names = run.methods.map((m) => m.name);
  select.value = names.includes(previous) ? previous : (run.methods.find((m) => !m.truth)?.name ?? names[0]);
}
