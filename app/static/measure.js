// Measure a fluid: a record of the sphere's position (a Tracker export or a CSV, opened or pasted) sent with the
// form's sphere, spring, drag law and fluid to POST /fit; the record with the fitted model, the residuals, the
// estimates, the estimate by hand and the matching fluids. The page computes nothing: everything is the API's.

import { getJson } from "./api.js";
import { el } from "./dom.js";
import { formatNumber } from "./format.js";
import { fluidName, t } from "./i18n.js";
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

/** The form's fields a fit takes: the sphere, the spring, the law and the fluid (not the numerics of a run). */
export const FIT_FORM_FIELDS = [
  "mass_kg", "radius_m", "spring_constant_n_per_m", "spring_mass_kg", "drag", "drag_coefficient_cd", "added_mass",
  "orientation", "gravity_m_per_s2", "container", "wall_distance_m", "container_radius_m", "fluid", "temperature_c",
  "mass_fraction", "viscosity_pa_s", "density_kg_m3",
]; // prettier-ignore

/** The message of each unknown's name in the estimates' table. */
export const UNKNOWN_LABELS = {
  viscosity_pa_s: "js.measure.unknown.viscosity",
  spring_constant_n_per_m: "js.measure.unknown.spring_constant",
  mass_kg: "js.measure.unknown.mass",
  drag_coefficient_cd: "js.measure.unknown.drag_coefficient",
  initial_position_m: "js.measure.unknown.initial_position",
  initial_velocity_m_per_s: "js.measure.unknown.initial_velocity",
  equilibrium_offset_m: "js.measure.unknown.equilibrium_offset",
  time_offset_s: "js.measure.unknown.time_offset",
};

/**
 * An unknown's name as the estimates' table shows it ("Viscosity η"); the service's own for one it adds.
 * @param {string} name
 * @returns {string}
 */
export function unknownLabel(name) {
  return name in UNKNOWN_LABELS ? t(UNKNOWN_LABELS[name]) : name;
}

// The delimiters and sign conventions the service reads a record with, in the page's language (else as it names them).
const DELIMITERS = { tab: "js.measure.delimiter.tab", semicolon: "js.measure.delimiter.semicolon", comma: "js.measure.delimiter.comma", spaces: "js.measure.delimiter.spaces" };
const SIGNS = { "as in the file": "js.measure.sign.as_in_file", "inverted: the file's positions negated": "js.measure.sign.inverted" };

/**
 * "0.0823 ± 0.0006 Pa s" for an estimate.
 * @param {{value: number, standard_error: number | null, unit: string}} e
 * @returns {string}
 */
export function estimateText(e) {
  const error = e.standard_error === null ? t("js.measure.not_determined") : ` ± ${formatNumber(e.standard_error, 2)}`;
  return `${formatNumber(e.value, 4)}${error} ${e.unit}`;
}

/** The fit's body from the form's fields and the measure section's own inputs. */
export function fitBody(formBody, { text, unknowns, column, track, positionUnit, uncertainty, invert }) {
  const { fluid, viscosity_pa_s: viscosity, ...rest } = formBody;
  const body = { ...rest, unknowns, invert, measurement: { text } };
  const custom = fluid === undefined || fluid === "custom";
  if (custom) {
    body.density_kg_m3 = formBody.density_kg_m3;
    if (viscosity !== undefined) body.viscosity_pa_s = viscosity;
  } else {
    body.fluid = fluid;
    delete body.density_kg_m3;
  }
  if (column) body.measurement.column = column;
  if (track) body.measurement.track = track;
  if (positionUnit) body.measurement.position_unit = positionUnit;
  if (uncertainty !== "") body.position_uncertainty_m = Number(uncertainty);
  return body;
}

/**
 * @param {ParamsForm} page
 * @param {Palette} colors
 */
export function initMeasure(page, colors) {
  /** @type {HTMLTextAreaElement} */
  const text = $("fit-text");
  const boxes = [.../** @type {NodeListOf<HTMLInputElement>} */ (document.querySelectorAll('input[name="fit-unknown"]'))];
  const fitPlot = new Plot($("plot-fit"), { xLabel: "t [s]", yLabel: "x [m]", timeCursor: false, colors });
  const residualPlot = new Plot($("plot-residuals"), { xLabel: "t [s]", yLabel: t("js.measure.residual_axis"), timeCursor: false, colors });
  for (const plot of [fitPlot, residualPlot]) plot.onResize = () => plot.present();
  fitPlot.message = residualPlot.message = t("js.measure.empty");
  fitPlot.present();
  residualPlot.present();

  $("fit-file").addEventListener("change", async (event) => {
    const file = /** @type {HTMLInputElement} */ (event.target).files?.[0];
    if (!file) return;
    text.value = await file.text();
  });
  $("fit-sample").addEventListener("click", async () => {
    const meta = await getJson(new URL("sample-record.json", import.meta.url));
    const record = meta.ok ? await fetch(meta.data.text).then((r) => r.text()) : "";
    if (!meta.ok || !record) return;
    page.applyFields(meta.data.fields);
    text.value = record;
    $("fit-sample-note").textContent = meta.data.description;
  });

  function read() {
    const { errors, body } = page.readFields(FIT_FORM_FIELDS);
    const unknowns = boxes.filter((b) => b.checked).map((b) => b.value);
    if (!text.value.trim()) errors.push(["form", t("js.measure.no_record")]);
    if (!unknowns.length) errors.push(["form", t("js.measure.no_unknown")]);
    const own = {
      text: text.value,
      unknowns,
      column: /** @type {HTMLInputElement} */ ($("fit-column")).value.trim(),
      track: /** @type {HTMLInputElement} */ ($("fit-track")).value.trim(),
      positionUnit: /** @type {HTMLSelectElement} */ ($("fit-unit")).value,
      uncertainty: /** @type {HTMLInputElement} */ ($("fit-uncertainty")).value.trim(),
      invert: /** @type {HTMLInputElement} */ ($("fit-invert")).checked,
    };
    return { errors, body: fitBody(body, own) };
  }

  function render(answer) {
    const times = Float64Array.from(answer.t_s);
    fitPlot.setSeries([
      { x: times, y: Float64Array.from(answer.x_m), color: colors.muted, markers: true, width: 1.5, label: t("js.measure.series_record") },
      { x: times, y: Float64Array.from(answer.model_x_m), color: colors.cursor, width: 2, label: t("js.measure.series_model") },
    ]);
    residualPlot.setSeries([
      { x: times, y: Float64Array.from(answer.residuals_m), color: colors.ink, markers: true, width: 1.2, label: t("js.measure.series_residual") },
    ]);
    fitPlot.present();
    residualPlot.present();
    const tbody = /** @type {HTMLTableElement} */ ($("fit-estimates")).tBodies[0];
    tbody.replaceChildren(
      ...Object.entries(answer.estimates).map(([name, e]) => {
        const row = el("tr");
        row.append(el("th", "", unknownLabel(name)), el("td", "num", estimateText(e)));
        /** @type {HTMLTableCellElement} */ (row.firstChild).scope = "row";
        return row;
      }),
    );
    const q = answer.quick_estimate;
    $("fit-quick").textContent =
      q.damping_ratio !== null
        ? t("js.measure.by_hand", {
            peaks: q.peaks,
            period: formatNumber(q.period_s, 4),
            decrement: formatNumber(q.logarithmic_decrement, 3),
            zeta: formatNumber(q.damping_ratio, 3),
            eta: formatNumber(q.viscosity_pa_s, 3),
            note: q.note,
          })
        : t("js.measure.by_hand_note", {
            note: q.note,
            eta: q.viscosity_pa_s !== null ? t("js.measure.by_hand_eta", { eta: formatNumber(q.viscosity_pa_s, 3) }) : "",
          });
    const s = answer.statistics;
    const m = answer.measurement;
    const chi = s.reduced_chi_square === null ? "" : t("js.measure.chi", { chi: formatNumber(s.reduced_chi_square, 3) });
    $("fit-statistics").textContent = t("js.measure.statistics", {
      used: s.points_used,
      skipped: s.points_skipped,
      r2: formatNumber(s.r_squared, 5),
      rms: formatNumber(s.residual_rms_m, 3),
      chi,
      delimiter: m.delimiter in DELIMITERS ? t(DELIMITERS[m.delimiter]) : m.delimiter,
      column: m.position_column,
      unit: m.position_unit,
      sign: m.sign_convention in SIGNS ? t(SIGNS[m.sign_convention]) : m.sign_convention,
    });
    const matches = /** @type {HTMLUListElement} */ ($("fit-matches").querySelector("ul"));
    const found = answer.matching_fluids ?? [];
    matches.replaceChildren(
      ...(found.length
        ? found.map((f) =>
            el("li", "", t("js.measure.match", { fluid: fluidName(f), eta: formatNumber(f.viscosity_pa_s, 4), away: formatNumber(f.standard_errors_away, 2) })),
          )
        : [el("li", "", answer.matching_fluids === null ? t("js.measure.viscosity_not_fitted") : t("js.measure.no_match"))]),
    );
    const warnings = $("fit-warnings");
    warnings.hidden = !answer.warnings.length;
    /** @type {HTMLUListElement} */ (warnings.querySelector("ul")).replaceChildren(...answer.warnings.map((w) => el("li", "", w)));
    const eta = answer.estimates.viscosity_pa_s;
    return eta ? t("js.measure.fitted_eta", { estimate: estimateText(eta) }) : t("js.measure.fitted");
  }

  return new Study(page, {
    section: $("measure"),
    button: $("run-fit"),
    status: $("measure-status"),
    body: $("measure-body"),
    url: "/fit",
    what: t("js.measure.what"),
    read,
    render,
  });
}
