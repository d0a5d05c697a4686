// Uncertainty: the form's sphere with one or two uncertain inputs (POST /uncertainty): the Monte Carlo band of x(t)
// (5-95 % and 25-75 % with the median) and each input's Sobol indices for a chosen metric, as bars with their
// confidence intervals. The page computes nothing: the percentiles and indices are the API's.

import { el } from "./dom.js";
import { formatNumber } from "./format.js";
import { t } from "./i18n.js";
import { MAP_BASE_FIELDS } from "./map.js";
import { Plot } from "./plot.js";
import { Study } from "./studies.js";

/** @import { Palette } from "./canvas.js" */
/** @import { ParamsForm } from "./form.js" */

/**
 * The page's element of this id, typed as the caller takes it (an input where a field is read): the template writes
 * every id the page asks for.
 * @template {HTMLElement} [T=HTMLElement]
 * @param {string} id
 * @returns {T}
 */
const $ = (id) => /** @type {T} */ (document.getElementById(id));

/**
 * An input's body from its controls: the two numbers mean what the distribution says ("" for the form's value).
 * @param {string} field
 * @param {string} distribution normal, uniform or lognormal
 * @param {string} first
 * @param {string} second
 * @returns {{field: string, distribution: string} & Record<string, string | number>}
 */
export function inputBody(field, distribution, first, second) {
  const names = { normal: ["mean", "std"], uniform: ["low", "high"], lognormal: ["median", "sigma"] }[distribution];
  const body = { field, distribution };
  if (first !== "") body[names[0]] = Number(first);
  if (second !== "") body[names[1]] = Number(second);
  return body;
}

/** Inputs that describe a table fluid's state (its model's temperature or composition). */
const STATE_FIELDS = ["temperature_c", "mass_fraction"];

/**
 * @param {ParamsForm} page
 * @param {Palette} colors
 */
export function initUncertainty(page, colors) {
  const plot = new Plot($("plot-band"), { xLabel: "t [s]", yLabel: "x [m]", timeCursor: false, colors });
  plot.onResize = () => plot.present();
  plot.message = t("js.uncertainty.empty");
  plot.present();
  const rows = [0, 1];
  for (const k of rows) {
    $(`u-dist-${k}`).addEventListener("change", () => relabel(k));
    relabel(k);
  }

  function relabel(k) {
    const names = {
      normal: ["js.uncertainty.mean", "js.uncertainty.sd"],
      uniform: ["js.uncertainty.low", "js.uncertainty.high"],
      lognormal: ["js.uncertainty.median_of", "js.uncertainty.sigma_ln"],
    };
    const [a, b] = names[/** @type {HTMLSelectElement} */ ($(`u-dist-${k}`)).value].map((key) => t(key));
    $(`u-a-label-${k}`).textContent = a;
    $(`u-b-label-${k}`).textContent = b;
  }

  function read() {
    const { errors, body } = page.readFields(MAP_BASE_FIELDS);
    const inputs = rows
      .filter((k) => /** @type {HTMLSelectElement} */ ($(`u-field-${k}`)).value)
      .map((k) => inputBody(/** @type {HTMLSelectElement} */ ($(`u-field-${k}`)).value, /** @type {HTMLSelectElement} */ ($(`u-dist-${k}`)).value, /** @type {HTMLInputElement} */ ($(`u-a-${k}`)).value.trim(), /** @type {HTMLInputElement} */ ($(`u-b-${k}`)).value.trim()));
    if (!inputs.length) errors.push(["form", t("js.uncertainty.no_input")]);
    // A fluid's state is uncertain only for a fluid of the table: a custom fluid has its properties, not a model.
    for (const input of inputs) {
      if (page.isCustom() && STATE_FIELDS.includes(input.field)) {
        errors.push(["form", t("js.uncertainty.needs_table_fluid", { field: page.cat.field(input.field)?.label ?? input.field })]);
      }
    }
    for (const input of inputs) delete body[input.field];
    const study = { base: body, inputs, samples: Number(/** @type {HTMLInputElement} */ ($("u-samples")).value), seed: Number(/** @type {HTMLInputElement} */ ($("u-seed")).value) };
    study.sensitivity_metric = /** @type {HTMLSelectElement} */ ($("u-metric")).value;
    return { errors, body: study };
  }

  function render(answer) {
    const times = Float64Array.from(answer.t_s);
    const band = (k) => Float64Array.from(answer.bands[k]);
    plot.setSeries([
      { x: times, y: band("p5"), color: colors.muted, dash: [4, 3], width: 1.2, label: "5 %" },
      { x: times, y: band("p95"), color: colors.muted, dash: [4, 3], width: 1.2, label: "95 %" },
      { x: times, y: band("p25"), color: colors.axis, width: 1.4, label: "25 %" },
      { x: times, y: band("p75"), color: colors.axis, width: 1.4, label: "75 %" },
      { x: times, y: band("p50"), color: colors.cursor, width: 2, label: t("js.uncertainty.median") },
    ]);
    plot.present();
    const sobol = answer.sobol;
    const list = $("u-sobol");
    const entries = sobol.first_order ? Object.keys(sobol.first_order) : [];
    list.replaceChildren(
      ...(entries.length
        ? entries.map((name) => {
            const item = el("li", "sobol-row");
            const s1 = sobol.first_order[name];
            const st = sobol.total[name];
            item.append(el("span", "sobol-name", name));
            for (const [kind, value, key] of [["first-order", s1, "js.uncertainty.first_order"], ["total", st, "js.uncertainty.total"]]) {
              const bar = el("span", `sobol-bar sobol-${kind}`);
              bar.style.setProperty("--share", String(Math.max(0, Math.min(1, value.index))));
              item.append(bar, el("span", "sobol-value", t(key, { index: formatNumber(value.index, 3), confidence: formatNumber(value.confidence, 2) })));
            }
            return item;
          })
        : [el("li", "", answer.warnings.join("; ") || t("js.uncertainty.no_indices"))]),
    );
    const stats = answer.metrics[sobol.metric];
    const counts = { samples: answer.samples, seed: answer.seed, cases: sobol.cases };
    $("u-summary").textContent = stats
      ? t("js.uncertainty.summary", {
          ...counts,
          metric: sobol.metric,
          mean: formatNumber(stats.mean, 4),
          std: formatNumber(stats.std, 2),
          p5: formatNumber(stats.p5, 4),
          p95: formatNumber(stats.p95, 4),
        })
      : t("js.uncertainty.summary_plain", counts);
    return t("js.uncertainty.done", counts);
  }

  return new Study(page, { section: $("uncertainty"), button: $("run-uncertainty"), status: $("u-status"), body: $("u-body"), url: "/uncertainty", what: t("js.uncertainty.what"), read, render });
}
