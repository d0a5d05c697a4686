// The four plots of a run: position, error against the truth, energy of one method, and the phase portrait; the
// energy bars at the animation's time; the peaks read off x(t) beside the service's period and decrement.

import { EnergyBars } from "./energybars.js";
import { formatNumber } from "./format.js";
import { t } from "./i18n.js";
import { readPeaks } from "./peaks.js";
import { Plot, focusGroup } from "./plot.js";
import { ENERGY_LABELS, ENERGY_TERMS, drawingOrder, energySeries, errorSeries, phaseSeries, positionSeries } from "./run.js";

/** @import { Palette } from "./canvas.js" */
/** @import { Run } from "./run.js" */

/**
 * The energy terms' colours, from the style sheet as it is now (light or dark).
 * @param {Palette} theme
 * @returns {Record<string, string>}
 */
export function energyColours(theme) {
  return {
    kinetic: theme.read("--e-kinetic", "#d97706"),
    potential: theme.read("--e-potential", "#2563eb"),
    dissipated: theme.read("--e-dissipated", "#b91c1c"),
    total: theme.read("--e-total", "#1d2433"),
    error: theme.read("--e-error", "#7c3aed"),
  };
}

/** Series named after what they draw (the read-out's labels). */
const named = (series, names) => series.map((s, k) => ({ ...s, label: names[k] }));

/** "1.40497 s ± 2.1 × 10⁻⁵ s": a mean and its spread. */
const plusMinus = (m, unit = "") => `${formatNumber(m.mean, 6)}${unit} ± ${formatNumber(m.spread, 2)}${unit}`;

export class Figures {
  /**
   * @param {Document} doc
   * @param {Palette} colors
   */
  constructor(doc, colors) {
    /**
     * The element of this id, typed as the caller takes it: the page has every id the figures ask for.
     * @template {HTMLElement} [T=HTMLElement]
     * @param {string} id
     * @returns {T}
     */
    const $ = (id) => /** @type {T} */ (doc.getElementById(id));
    this.doc = doc;
    this.colors = colors;
    /** @type {HTMLSelectElement} */
    this.energySelect = $("energy-method");
    this.plots = {
      x: new Plot($("plot-x"), { xLabel: "t [s]", yLabel: "x [m]", colors }),
      err: new Plot($("plot-err"), { xLabel: "t [s]", yLabel: "|x − x_exact| [m]", yLog: true, colors }),
      energy: new Plot($("plot-e"), { xLabel: "t [s]", yLabel: "E [J]", colors }),
      phase: new Plot($("plot-phase"), { xLabel: "x [m]", yLabel: "v [m/s]", timeCursor: false, colors }),
    };
    focusGroup(Object.values(this.plots));
    this.bars = new EnergyBars($("plot-e-bars"), colors, () => this.energyColours);
    this.peaks = { button: $("read-peaks"), method: /** @type {HTMLSelectElement} */ ($("peaks-method")), out: $("peaks-reading") };
    this.peaks.button.addEventListener("click", () => {
      const on = this.peaks.button.getAttribute("aria-pressed") !== "true";
      this.peaks.button.setAttribute("aria-pressed", String(on));
      this.showPeaks();
    });
    this.peaks.method.addEventListener("change", () => this.showPeaks());
    this.run = null;
  }

  /** Read at each use, so that a change of colour scheme reaches the next energy plot and legend. */
  get energyColours() {
    return energyColours(this.colors);
  }

  /** Everything the player draws a cursor on, each frame: the plots and the energy bars. */
  all() {
    return [...Object.values(this.plots), this.bars];
  }

  /**
   * @param {Run} run
   */
  show(run) {
    this.run = run;
    const { x, err, phase } = this.plots;
    const order = drawingOrder(run).map((m) => m.name);
    x.setSeries(named(positionSeries(run), order));
    phase.setSeries(named(phaseSeries(run), order));
    err.yLabel = `|x − x_${run.truthName}| [m]`;
    if (!run.truth) err.setSeries([], t("js.figures.tick_truth", { name: run.truthName }));
    else {
      const series = named(
        errorSeries(run),
        run.methods.filter((m) => m !== run.truth).map((m) => m.name),
      );
      err.setSeries(series, series.length ? "" : t("js.figures.only_truth", { name: run.truthName }));
    }
    this.fillPeaksSelect(run);
    this.showPeaks();
    this.showEnergy();
  }

  /** The energy terms the service sent for the method chosen in the list, as lines and as bars. */
  showEnergy() {
    const run = this.run;
    if (!run) return;
    const method = run.methods.find((m) => m.name === this.energySelect.value) ?? run.methods[0];
    const series = named(
      energySeries(run, method, this.energyColours),
      Object.keys(ENERGY_TERMS).map((term) => ENERGY_LABELS[term]),
    );
    this.plots.energy.setSeries(series, series.length ? "" : t("js.figures.no_energy"));
    this.bars.setMethod(method);
  }

  /**
   * The methods whose peaks can be read; the previous choice stays, else the truth.
   * @param {Run} run
   */
  fillPeaksSelect(run) {
    const select = this.peaks.method;
    const previous = select.value;
    select.replaceChildren(
      ...run.methods.map((m) => {
        const option = this.doc.createElement("option");
        option.textContent = m.name;
        return option;
      }),
    );
    const names = run.methods.map((m) => m.name);
    select.value = names.includes(previous) ? previous : run.ref;
  }

  /** Read the peaks of the chosen method's x(t), ring them on the plot and set the reading beside the theory. */
  showPeaks() {
    const { button, method: select, out } = this.peaks;
    const run = this.run;
    const x = this.plots.x;
    if (button.getAttribute("aria-pressed") !== "true" || !run) {
      if (x.marks.length) x.setMarks([]);
      out.hidden = true;
      return;
    }
    const method = run.methods.find((m) => m.name === select.value) ?? run.methods[0];
    const reading = readPeaks(method.t, method.x, run.equilibrium);
    x.setMarks(reading.peaks.map((p) => ({ x: p.t, y: p.x, color: method.color })));
    const s = run.data.system;
    const el = (tag, text = "", className = "") => {
      const node = this.doc.createElement(tag);
      if (text) node.textContent = text;
      if (className) node.className = className;
      return node;
    };
    const d = out.dataset;
    d.method = method.name;
    d.count = String(reading.count);
    d.state = reading.oscillating ? "oscillating" : "not-oscillating";
    const theory = (value, unit = "") => (value === null || value === undefined ? t("js.figures.theory_none") : `${formatNumber(value, 6)}${unit}`);
    const heading = el(
      "p",
      reading.oscillating
        ? t("js.figures.peaks", { method: method.name, count: reading.count })
        : t(reading.count === 1 ? "js.figures.not_oscillating_one" : "js.figures.not_oscillating_none", { method: method.name }),
      "peaks-note",
    );
    const table = el("table", "", "peaks-table");
    const head = el("tr");
    head.append(el("th", ""), el("th", t("js.figures.measured")), el("th", t("js.figures.theory")));
    const row = (name, measured, expected) => {
      const tr = el("tr");
      const th = el("th", name);
      th.scope = "row";
      tr.append(th, el("td", measured), el("td", expected));
      return tr;
    };
    if (reading.oscillating) {
      d.period = String(reading.period.mean);
      d.periodSpread = String(reading.period.spread);
      d.decrement = String(reading.decrement.mean);
      d.decrementSpread = String(reading.decrement.spread);
    } else for (const key of ["period", "periodSpread", "decrement", "decrementSpread"]) delete d[key];
    const measured = (m, unit) => (m ? plusMinus(m, unit) : t("js.figures.measured_none"));
    const thead = el("thead");
    thead.append(head);
    const tbody = el("tbody");
    tbody.append(
      row(t("js.figures.period"), measured(reading.period, " s"), theory(s.damped_period_s, " s")),
      row(t("js.figures.decrement"), measured(reading.decrement, ""), theory(s.logarithmic_decrement)),
    );
    table.append(thead, tbody);
    const note = el("p", t("js.figures.peaks_note"), "hint");
    out.replaceChildren(heading, table, note);
    out.hidden = false;
  }
}
