// The two studies below the run: a work-precision diagram (POST /convergence) and the same sphere in
// every fluid (POST /compare-fluids). The form is read and marked through the form's own methods
// (`page`, a ParamsForm); the fields each study sends, its labels, colours and defaults come from the
// catalogue; every number from the API reaches the DOM through textContent.

import { postJson } from "./api.js";
import { LogBarChart, MARKER_GLYPHS, MARKERS, WorkPrecisionPlot } from "./charts.js";
import { el, paint, swatch } from "./dom.js";
import { formatCount, formatNumber, formatPower, localDecimal } from "./format.js";
import { fluidName, language, t } from "./i18n.js";

/** @import { Palette } from "./canvas.js" */
/** @import { Catalogue } from "./catalogue.js" */
/** @import { ChartPalette } from "./charts.js" */
/** @import { ParamsForm } from "./form.js" */

// Fields a study sets itself rather than reading them from the form.
const STUDY_OWN_FIELDS = ["methods", "time_steps_s", "tolerances", "fluids"];
// Of those, the ones the form has no control for: a proposal's value is kept by the study until the form changes.
const STUDY_ONLY_FIELDS = STUDY_OWN_FIELDS.filter((name) => name !== "methods");

/**
 * The page's element of this id, typed as the caller takes it (an input where a field is read): the template writes
 * every id the page asks for.
 * @template {HTMLElement} [T=HTMLElement]
 * @param {string} id
 * @returns {T}
 */
const $ = (id) => /** @type {T} */ (document.getElementById(id));
/** "Glycerin" of "Glycerin (glycerol, anhydrous)": the table and the bars are narrow; the form lists the full names. */
const shortName = (name) => name.split(" (")[0];

/**
 * @param {HTMLElement} node
 * @param {string} text
 * @param {string} [kind]
 */
function setStatus(node, text, kind = "info") {
  node.textContent = text;
  node.dataset.kind = kind;
}

/**
 * "m = 0.5 kg": a field's value by the catalogue's symbol and unit (no unit for a pure number).
 * @param {Catalogue} catalogue
 * @param {string} name
 * @param {number | null | undefined} value
 * @param {number} [digits]
 */
function fieldText(catalogue, name, value, digits = 6) {
  const spec = catalogue.field(name);
  const unit = spec?.unit && spec.unit !== "1" && spec.unit !== "count" ? ` ${spec.unit}` : "";
  return `${spec?.symbol || name} = ${formatNumber(value, digits)}${unit}`;
}

/**
 * "Glycerin, Stokes drag, m = 0.5 kg, r = 0.05 m, k = 10 N/m, T = 10 s" from a study's parameters.
 * @param {any} p a study's parameters, as the service echoes them
 * @param {string} fluidName
 * @param {Catalogue} catalogue
 * @returns {string}
 */
export function describeSetup(p, fluidName, catalogue) {
  const parts = [];
  const say = (name, digits) => parts.push(fieldText(catalogue, name, p[name], digits));
  if (fluidName) parts.push(fluidName);
  // The law's own fields (a drag coefficient) by their symbols.
  const own = catalogue
    .fieldsOfLaw(p.drag)
    .filter((name) => p[name] !== undefined)
    .map((name) => fieldText(catalogue, name, p[name], 3));
  parts.push(t("js.studies.drag", { law: catalogue.dragLabel(p.drag), own: own.length ? ` (${own.join(", ")})` : "" }));
  if (p.added_mass) parts.push(t("js.studies.added_mass"));
  if (p.orientation === "vertical") parts.push(t("js.studies.vertical", { gravity: fieldText(catalogue, "gravity_m_per_s2", p.gravity_m_per_s2, 5) }));
  for (const name of ["mass_kg", "radius_m", "spring_constant_n_per_m", "initial_position_m"]) say(name);
  if (p.initial_velocity_m_per_s) say("initial_velocity_m_per_s");
  say("duration_s");
  return parts.join(", ");
}

/**
 * The changes a 422 proposes, each of which the service says fits its budget:
 * [{fields: {name: value}, advice: "leave radau out of methods"}] (none for other refusals).
 * @param {any} body a 422's body
 * @returns {{fields: Record<string, any>, advice: string}[]}
 */
export function proposalsOf(body) {
  const detail = Array.isArray(body?.detail) ? body.detail : [];
  return detail.flatMap((item) => (Array.isArray(item.proposals) ? item.proposals : [])).filter((p) => p && typeof p.fields === "object");
}

/**
 * A proposal's fields split into those the form shows ({form}) and those only the study sends ({own}). A proposed
 * `methods` lists the integrators to study; the truths ticked in the form (`truths`) stay ticked.
 * @param {Record<string, any>} fields
 * @param {string[]} [truths]
 * @returns {{form: Record<string, any>, own: Record<string, any>}}
 */
export function splitProposal(fields, truths = []) {
  const form = {};
  const own = {};
  for (const [name, value] of Object.entries(fields)) {
    if (name === "methods") form.methods = [...value, ...truths.filter((truth) => !value.includes(truth))];
    else if (STUDY_ONLY_FIELDS.includes(name)) own[name] = value;
    else form[name] = value;
  }
  return { form, own };
}

/**
 * @param {"th" | "td"} tag
 * @param {string} className
 * @param {string | undefined} text
 * @param {unknown} value
 */
function cell(tag, className, text, value) {
  const node = el(tag, className, text);
  if (value !== undefined) node.dataset.value = value === null ? "" : String(value);
  return node;
}

/**
 * @typedef {object} StudyParts
 * @property {HTMLElement} section
 * @property {HTMLElement} button
 * @property {HTMLElement} status
 * @property {HTMLElement} body
 * @property {string} url
 * @property {() => {errors: [string, string][], body: Record<string, any>}} read
 * @property {(data: any) => string} render
 * @property {string} what
 * @property {(field: string, message: string) => [string, string] | null} [explain]
 * @property {HTMLElement | null} [proposals]
 * @property {() => string[]} [truths]
 */
/**
 * One study: its button, status line, busy state and request, and the refusals shown next to the form's fields.
 * `read()` returns {errors, body}; `render(data)` shows an answer. A refusal that proposes changes shows each as a
 * button in `proposals` (when given) that applies it and runs the study again; `truths()` names the ticked methods a
 * proposed list of methods leaves ticked.
 */
export class Study {
  /** @type {ParamsForm} */ page;
  /** @type {HTMLElement} */ section;
  /** @type {HTMLElement} */ button;
  /** @type {HTMLElement} */ status;
  /** @type {HTMLElement} */ body;
  /** @type {string} */ url;
  /** @type {StudyParts["read"]} */ read;
  /** @type {StudyParts["render"]} */ render;
  /** @type {string} */ what;
  /** @type {StudyParts["explain"]} */ explain;
  /** @type {HTMLElement | null} */ proposals;
  /** @type {() => string[]} */ truths;

  /**
   * @param {ParamsForm} page
   * @param {StudyParts} parts
   */
  constructor(page, { section, button, status, body, url, read, render, what, explain, proposals = null, truths = () => [] }) {
    Object.assign(this, { page, section, button, status, body, url, read, render, what, explain, proposals, truths });
    this.controller = null;
    this.runs = 0;
    this.own = {}; // fields the form has no control for, as a proposal set them; forgotten when the form changes
    button.addEventListener("click", () => this.run());
    for (const type of ["input", "change"]) page.form?.addEventListener(type, () => (this.own = {}));
  }

  /** Offer each proposed change as a button that applies it and runs again (none: the offer is withdrawn). */
  showProposals(list) {
    if (!this.proposals) return;
    this.proposals.replaceChildren(
      ...list.map((proposal) => {
        const button = el("button", "proposal", t("js.studies.apply_proposal", { advice: proposal.advice }));
        button.type = "button";
        button.addEventListener("click", () => this.apply(proposal.fields));
        return button;
      }),
    );
    this.proposals.hidden = list.length === 0;
  }

  /** Put a proposal's fields into the form (and the study's own) and run the study again. */
  apply(fields) {
    const { form, own } = splitProposal(fields, this.truths());
    this.page.applyFields(form);
    this.page.form?.dispatchEvent(new Event("change", { bubbles: true })); // the form's listeners see its new values
    this.own = own;
    this.button.focus(); // the offer goes away with the run: focus stays in the study
    this.run();
  }

  async run() {
    const { errors, body } = this.read();
    Object.assign(body, this.own);
    this.showProposals([]);
    if (errors.length) {
      this.page.showErrors(errors);
      setStatus(this.status, t("js.studies.not_run", { errors: errors.map(([, m]) => m).join("; ") }), "error");
      return;
    }
    this.controller?.abort();
    this.controller = new AbortController();
    const started = performance.now();
    this.section.setAttribute("aria-busy", "true");
    this.section.dataset.state = "busy";
    setStatus(this.status, t("js.studies.running", { what: this.what }), "busy");
    try {
      const answer = await postJson(this.url, body, this.controller.signal);
      if (answer.status === 422 && answer.data) {
        const refused = this.page.apiErrors(answer.data).map(([field, message]) => this.explain?.(field, message) ?? [field, message]);
        this.page.showErrors(refused.filter(([field]) => field !== "form"));
        const marked = refused.some(([field]) => field !== "form");
        const proposals = proposalsOf(answer.data);
        setStatus(
          this.status,
          t("js.studies.refused", { what: this.what, reasons: refused.map(([, m]) => m).join("; "), marked: marked ? t("js.studies.marked") : "" }) +
            (proposals.length && this.proposals ? t("js.studies.proposals_fit") : "") +
            (this.runs ? t("js.studies.previous") : ""),
          "error",
        );
        this.showProposals(proposals);
        this.section.dataset.state = this.runs ? "ready" : "error";
        return;
      }
      if (!answer.ok || !answer.data) {
        const detail = typeof answer.data?.detail === "string" ? ` (${answer.data.detail})` : "";
        setStatus(this.status, t(this.runs ? "js.studies.http_kept" : "js.studies.http_none", { status: answer.status, detail }), "error");
        this.section.dataset.state = this.runs ? "ready" : "error";
        return;
      }
      this.body.hidden = false;
      const summary = this.render(answer.data);
      this.runs += 1;
      this.section.dataset.run = String(this.runs);
      this.section.dataset.state = "ready";
      setStatus(this.status, t("js.studies.done", { summary, ms: Math.round(performance.now() - started) }), "ok");
    } catch (error) {
      if (/** @type {Error} */ (error).name === "AbortError") return;
      setStatus(this.status, t(this.runs ? "js.studies.failed_kept" : "js.studies.failed_none", { error: /** @type {Error} */ (error).message }), "error");
      this.section.dataset.state = this.runs ? "ready" : "error";
    } finally {
      this.section.setAttribute("aria-busy", "false");
    }
  }
}

// ---------------------------------------------------------------- the work-precision study

/**
 * @param {ParamsForm} page
 * @param {ChartPalette} colors
 * @param {Catalogue} catalogue
 */
function accuracyStudy(page, colors, catalogue) {
  const studies = catalogue.studies;
  const plot = new WorkPrecisionPlot($("plot-wp"), {
    xLabel: t("js.studies.wp_x"),
    yLabel: t("js.studies.wp_y"),
    colors,
  });
  plot.onResize = () => plot.present();
  const markerOf = (name) => MARKERS[Math.max(0, catalogue.methodNames.indexOf(name)) % MARKERS.length];
  const tolerances = studies.default_tolerances;
  $("accuracy-tolerances").textContent = t("js.studies.tolerance_range", { loosest: formatPower(Math.max(...tolerances)), tightest: formatPower(Math.min(...tolerances)) });

  function read() {
    const { errors, body } = page.readFields(catalogue.request("convergence").filter((n) => !STUDY_OWN_FIELDS.includes(n)));
    page.clearFieldError("methods");
    // Only the integrators: the truths are what they are measured against.
    const methods = page.checkedMethods().filter((m) => !catalogue.isTruth(m.name)).map((m) => m.name);
    if (!methods.length) errors.push(["methods", t("js.studies.no_integrator")]);
    body.methods = methods;
    return { errors, body };
  }

  function legendItem(name, diverged) {
    const li = el("li");
    const colour = catalogue.methodColour(name);
    const line = swatch(colour);
    const glyph = paint(el("span", "glyph", MARKER_GLYPHS[markerOf(name)]), colour);
    glyph.setAttribute("aria-hidden", "true");
    li.append(line, glyph, el("span", "", diverged ? t("js.studies.diverged_everywhere", { name }) : name));
    return li;
  }

  function rungTable(name, result) {
    const fixed = result.kind === "fixed_step";
    const details = el("details", "rung-details");
    details.dataset.method = name;
    const summary = el("summary");
    summary.append(el("code", "", name), t(fixed ? "js.studies.rungs_steps" : "js.studies.rungs_tolerances", { count: result.rungs.length }));
    details.append(summary);
    const scroll = el("div", "table-scroll");
    const table = el("table", "rung-table");
    table.append(el("caption", "", t(fixed ? "js.studies.rung_caption_steps" : "js.studies.rung_caption_tolerances", { name })));
    const head = el("tr");
    const headKeys = ["js.studies.col_max_error", "js.studies.col_final_error", "js.studies.col_steps", "js.studies.col_evaluations", "js.studies.col_wall_time"];
    for (const text of [fixed ? t("js.studies.col_step") : "rtol", ...headKeys.map((key) => t(key))]) {
      const th = el("th", "", text);
      th.scope = "col";
      head.append(th);
    }
    table.append(el("thead"));
    /** @type {HTMLTableSectionElement} */ (table.tHead).append(head);
    const tbody = el("tbody");
    for (const r of result.rungs) {
      const tr = el("tr");
      const knob = fixed ? r.time_step_s : r.rtol;
      const th = cell("th", "num", formatNumber(knob, 4), knob);
      th.scope = "row";
      tr.append(
        th,
        cell("td", "num", r.diverged ? t("js.studies.diverged") : formatNumber(r.max_abs_error_m, 3), r.max_abs_error_m),
        cell("td", "num", r.diverged ? t("js.studies.diverged") : formatNumber(r.final_abs_error_m, 3), r.final_abs_error_m),
        cell("td", "num", formatCount(r.steps), r.steps),
        cell("td", "num", formatCount(r.rhs_evaluations), r.rhs_evaluations),
        cell("td", "num", formatNumber(r.wall_time_s * 1000, 3), r.wall_time_s * 1000),
      );
      tbody.append(tr);
    }
    table.append(tbody);
    scroll.append(table);
    details.append(scroll);
    return details;
  }

  function render(data) {
    const names = Object.keys(data.results);
    const exact = data.error_reference === "exact";
    $("accuracy-truth").textContent = t("js.studies.truth", {
      setup: describeSetup(data.parameters, fluidName(data.parameters.fluid), catalogue),
      against: exact
        ? t("js.studies.against_exact")
        : t("js.studies.against_reference", { rtol: formatPower(studies.reference_rtol), error: formatNumber(data.reference_error_m, 2) }),
      samples: formatCount(studies.ladder_samples),
      amplitude: formatNumber(data.amplitude_m, 3),
    });
    $("accuracy").dataset.errorReference = data.error_reference;

    plot.setSeries(
      names.map((name) => ({
        name,
        color: catalogue.methodColour(name),
        marker: markerOf(name),
        points: data.results[name].rungs.map((r) => [
          r.rhs_evaluations,
          r.diverged ? null : r.max_abs_error_m,
          r.rtol === null || r.rtol === undefined
            ? t("js.studies.rung_step", { h: formatNumber(r.time_step_s, 3) })
            : t("js.studies.rung_tolerance", { rtol: formatPower(r.rtol) }),
        ]),
      })),
      names.every((n) => data.results[n].rungs.every((r) => r.diverged)) ? t("js.studies.all_diverged") : "",
    );
    plot.measure();
    plot.present();

    /** @type {Element} */ (document
      .querySelector('[data-legend="work-precision"]'))
      .replaceChildren(...names.map((n) => legendItem(n, data.results[n].rungs.every((r) => r.diverged))));

    const tbody = /** @type {HTMLTableElement} */ ($("order-table")).tBodies[0];
    tbody.replaceChildren(
      ...names.map((name) => {
        const r = data.results[name];
        const tr = el("tr");
        tr.dataset.method = name;
        const th = el("th");
        th.scope = "row";
        th.append(swatch(catalogue.methodColour(name)), el("code", "", name));
        const errors = r.rungs.map((g) => g.max_abs_error_m).filter((e) => e !== null);
        const best = errors.length ? Math.min(...errors) : null;
        const fitted = cell("td", "num", r.fitted_order === null ? "—" : localDecimal(r.fitted_order.toFixed(2)), r.fitted_order);
        fitted.dataset.field = "fitted-order";
        if (r.fitted_order === null)
          fitted.title = r.kind === "adaptive" ? t("js.studies.no_fit_adaptive") : t("js.studies.no_fit_few");
        const order = cell("td", "num", String(r.order), r.order);
        order.dataset.field = "order";
        tr.append(th, el("td", "", catalogue.kindLabel(r.kind)), order, fitted, cell("td", "num", formatNumber(best, 3), best));
        return tr;
      }),
    );
    $("rungs").replaceChildren(...names.map((name) => rungTable(name, data.results[name])));
    const rungs = names.reduce((n, name) => n + data.results[name].rungs.length, 0);
    return t(names.length === 1 ? "js.studies.studied_one" : "js.studies.studied_many", { n: names.length, rungs });
  }

  return new Study(page, {
    section: $("accuracy"),
    button: $("run-convergence"),
    status: $("accuracy-status"),
    body: $("accuracy-body"),
    url: "/convergence",
    what: t("js.studies.what_accuracy"),
    proposals: $("accuracy-proposals"),
    truths: () => page.checkedMethods().filter((m) => catalogue.isTruth(m.name)).map((m) => m.name),
    // The form sets no ladder: its steps follow from the duration, so a ladder too long is marked on the duration.
    explain: (field, message) =>
      field === "form" && message.startsWith("time_steps_s:")
        ? ["duration_s", t("js.studies.ladder_from_duration", { message })]
        : null,
    read,
    render,
  });
}

// ---------------------------------------------------------------- the fluid comparison

/** The fluid table's columns: how each cell reads and, where it differs from its value, how it sorts. */
const columns = (catalogue) => [
  { key: "name", text: (f) => shortName(fluidName(f)), type: "text" },
  { key: "viscosity_pa_s", text: (f) => formatNumber(f.viscosity_pa_s, 3) },
  { key: "density_kg_m3", text: (f) => formatNumber(f.density_kg_m3, 5) },
  { key: "temperature_c", text: (f) => formatNumber(f.temperature_c, 4) },
  { key: "damping_ratio", text: (f) => formatNumber(f.damping_ratio, 3) },
  { key: "regime", text: (f) => catalogue.regimeLabel(f.regime), type: "text", rank: (f) => catalogue.regimeRank(f.regime) },
  { key: "decay_time_s", text: (f) => (f.decay_time_s === null ? "∞" : formatNumber(f.decay_time_s, 4)), rank: (f) => f.decay_time_s ?? Infinity },
  { key: "max_reynolds_number", text: (f) => formatNumber(f.max_reynolds_number, 3) },
  {
    key: "valid_drag_law",
    type: "text",
    text: (f) => (f.valid_drag_law ? catalogue.dragLabel(f.valid_drag_law) : f.max_reynolds_number === null ? "—" : t("js.studies.drag_crisis")),
  },
  { key: "final_position_m", text: (f) => formatNumber(f.final_position_m, 3) },
];

/**
 * Compare two values of a column, nulls last whichever the direction.
 * @param {any} a
 * @param {any} b
 * @param {number} dir 1 or -1
 * @returns {number}
 */
function compare(a, b, dir) {
  if (a === null || a === undefined || (typeof a === "number" && Number.isNaN(a))) return b === null || b === undefined ? 0 : 1;
  if (b === null || b === undefined || (typeof b === "number" && Number.isNaN(b))) return -1;
  const order = typeof a === "string" ? a.localeCompare(b, language(), { sensitivity: "base" }) : a - b;
  return dir * order;
}

/**
 * @param {ParamsForm} page
 * @param {ChartPalette} colors
 * @param {Catalogue} catalogue
 */
function comparisonStudy(page, colors, catalogue) {
  const COLUMNS = columns(catalogue);
  const table = /** @type {HTMLTableElement} */ ($("fluid-table"));
  const tbody = table.tBodies[0];
  const headers = [.../** @type {NodeListOf<HTMLTableCellElement>} */ (/** @type {HTMLTableSectionElement} */ (table.tHead).querySelectorAll("th[data-key]"))];
  const regimeColor = (regime) => catalogue.regimeColour(regime);
  const critical = catalogue.regimeLabel("critically_damped");
  const chart = new LogBarChart($("plot-zeta"), {
    axisLabel: t("js.studies.zeta_axis"),
    reference: 1,
    referenceLabel: critical,
    colors,
  });
  chart.onResize = () => chart.present();
  /** @type {any[]} */
  let rows = []; // the API's order
  /** @type {{key: string, dir: number} | null} */
  let sort = null; // {key, dir}
  /** @type {string | null} */
  let chosen = null;

  function read() {
    return page.readFields(catalogue.request("compare_fluids").filter((n) => !STUDY_OWN_FIELDS.includes(n)));
  }

  function ordered() {
    if (!sort) return rows;
    // `sort` is set (and every sort key is a column's) in what follows, though TypeScript cannot see it in the callbacks.
    const column = /** @type {ReturnType<typeof columns>[number]} */ (COLUMNS.find((c) => c.key === /** @type {{key: string}} */ (sort).key));
    const value = column.rank ?? ((f) => (column.key === "valid_drag_law" ? column.text(f) : f[column.key]));
    return [...rows].sort((a, b) => compare(value(a), value(b), /** @type {{dir: number}} */ (sort).dir) || rows.indexOf(a) - rows.indexOf(b));
  }

  function showOrder() {
    const list = ordered();
    const byId = new Map([...tbody.rows].map((tr) => [tr.dataset.fluid, tr]));
    tbody.append(...list.map((f) => /** @type {HTMLTableRowElement} */ (byId.get(f.id))));
    for (const th of headers) {
      if (sort && th.dataset.key === sort.key) th.setAttribute("aria-sort", sort.dir > 0 ? "ascending" : "descending");
      else th.removeAttribute("aria-sort");
    }
    chart.setRows(list.map((f) => ({ id: f.id, label: shortName(fluidName(f)), value: f.damping_ratio, color: regimeColor(f.regime) })));
    chart.present();
    $("comparison").dataset.order = list.map((f) => f.id).join(",");
  }

  function markChosen(id) {
    chosen = id;
    for (const tr of tbody.rows) {
      const on = tr.dataset.fluid === id;
      tr.classList.toggle("is-current", on);
      if (on) tr.setAttribute("aria-current", "true");
      else tr.removeAttribute("aria-current");
    }
    chart.select(id);
    chart.present();
  }

  /** Take a fluid into the form, run it, and bring the animation into view. */
  function use(id) {
    const f = rows.find((r) => r.id === id);
    if (!f) return;
    page.selectFluid(id);
    setStatus($("comparison-status"), t("js.studies.fluid_taken", { fluid: fluidName(f) }), "ok");
    /** @type {HTMLFormElement} */ ($("params")).requestSubmit();
    const smooth = !matchMedia("(prefers-reduced-motion: reduce)").matches;
    $("scene-title").scrollIntoView({ behavior: smooth ? "smooth" : "auto", block: "start" });
  }

  function render(data) {
    rows = data.fluids;
    $("comparison-setup").textContent = t("js.studies.in_fluids", { setup: describeSetup(data.parameters, "", catalogue), n: rows.length });
    const warnings = data.warnings ?? [];
    $("comparison-warning-list").replaceChildren(...warnings.map((w) => el("li", "", w)));
    $("comparison-warnings").hidden = warnings.length === 0;
    tbody.replaceChildren(
      ...rows.map((f) => {
        const tr = el("tr");
        tr.dataset.fluid = f.id;
        COLUMNS.forEach((c, k) => {
          const node = cell(k === 0 ? "th" : "td", c.type === "text" ? "" : "num", k === 0 ? undefined : c.text(f), c.type === "text" && !c.rank ? undefined : f[c.key]);
          node.dataset.key = c.key;
          if (k === 0) {
            // The name is the button that takes the fluid into the form.
            node.scope = "row";
            const button = el("button", "use", c.text(f));
            button.type = "button";
            button.title = fluidName(f);
            button.setAttribute("aria-label", t("js.studies.run_fluid", { fluid: fluidName(f) }));
            node.append(button);
          }
          if (c.key === "regime") {
            node.classList.add("regime", `regime-${f.regime}`);
            paint(node, regimeColor(f.regime));
          }
          tr.append(node);
        });
        return tr;
      }),
    );
    const present = catalogue.regimes.map((r) => r.name).filter((r) => rows.some((f) => f.regime === r));
    /** @type {Element} */ (document.querySelector('[data-legend="regimes"]')).replaceChildren(
      ...present.map((r) => {
        const li = el("li");
        li.append(swatch(regimeColor(r), "regime-swatch"), el("span", "", catalogue.regimeLabel(r)));
        return li;
      }),
      (() => {
        const li = el("li");
        li.append(swatch(colors.reference, "dashed"), el("span", "", `${critical}, ζ = 1`));
        return li;
      })(),
    );
    chart.measure();
    showOrder();
    markChosen(page.currentFluid());
    const counts = present.map((r) => `${rows.filter((f) => f.regime === r).length} ${catalogue.regimeLabel(r)}`).join(", ");
    return t("js.studies.compared", { n: rows.length, counts });
  }

  for (const th of headers) {
    /** @type {HTMLButtonElement} */ (th.querySelector("button")).addEventListener("click", () => {
      const key = /** @type {string} */ (th.dataset.key);
      sort = { key, dir: sort && sort.key === key ? -sort.dir : 1 };
      showOrder();
    });
  }
  tbody.addEventListener("click", (event) => {
    const tr = /** @type {HTMLTableRowElement | null} */ (/** @type {Element} */ (event.target).closest("tr[data-fluid]"));
    if (tr) use(tr.dataset.fluid);
  });
  chart.canvas.addEventListener("click", (event) => {
    const box = chart.canvas.getBoundingClientRect();
    const row = chart.rowAt(event.clientY - box.top);
    if (row) use(row.id);
  });
  page.onFluidShown((id) => {
    if (rows.length && id !== chosen) markChosen(id);
  });

  return new Study(page, {
    section: $("comparison"),
    button: $("run-comparison"),
    status: $("comparison-status"),
    body: $("comparison-body"),
    url: "/compare-fluids",
    what: t("js.studies.what_comparison"),
    read,
    render,
  });
}

/**
 * Wire both studies. `page` gives: readFields(names) -> {errors, body}, showErrors([[field, message]]),
 * clearFieldError(field), apiErrors(body) -> [[field | "form", message]], checkedMethods() -> [{name, kind}],
 * selectFluid(id), currentFluid(), onFluidShown(callback). `catalogue` is the indexed catalogue.
 * @param {ParamsForm} page
 * @param {Palette} theme
 * @param {Catalogue} catalogue
 */
export function initStudies(page, theme, catalogue) {
  const colors = {
    ...theme,
    highlight: theme.read("--highlight", "#eef2fd"),
    reference: theme.read("--critical-line", "#b42318"),
  };
  return { accuracy: accuracyStudy(page, colors, catalogue), comparison: comparisonStudy(page, colors, catalogue) };
}
