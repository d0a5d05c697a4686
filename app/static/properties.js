// The chosen fluid's state: its properties at the form's temperature and mass fraction (GET /fluids/{id}) with
// their stated uncertainty and source, and its viscosity against temperature over the model's range
// (GET /fluids/{id}/curve) with that state marked. The page computes nothing: both come from the API.

import { getJson, refusals } from "./api.js";
import { formatNumber } from "./format.js";
import { toQuery } from "./form.js";
import { t } from "./i18n.js";
import { Plot } from "./plot.js";

const SETTLE_MS = 250; // wait for typing to pause before asking again
const CURVES_KEPT = 32; // curves remembered per page (one per fluid and fraction shown)

/**
 * "±5 %" for a relative uncertainty of 0.05; "" for none.
 * @param {number | null | undefined} relative
 * @returns {string}
 */
export function uncertaintyText(relative) {
  return relative ? ` ± ${formatNumber(relative * 100, 2)} %` : "";
}

/**
 * One line describing a fluid's state as GET /fluids/{id} returns it.
 * @param {any} f a fluid's state (GET /fluids/{id})
 * @param {Record<string, any> | undefined} fields the catalogue's fields
 * @returns {string}
 */
export function stateText(f, fields) {
  const eta = fields?.viscosity_pa_s;
  const rho = fields?.density_kg_m3;
  const fraction =
    f.mass_fraction === null || f.mass_fraction === undefined ? "" : t("js.properties.fraction", { fraction: formatNumber(f.mass_fraction, 4) });
  return t("js.properties.state", {
    temperature: formatNumber(f.temperature_c, 5),
    fraction,
    viscosity: `${eta?.symbol ?? "η"} = ${formatNumber(f.viscosity_pa_s, 4)} ${eta?.unit ?? "Pa·s"}${uncertaintyText(f.viscosity_uncertainty)}`,
    density: `${rho?.symbol ?? "ρ"} = ${formatNumber(f.density_kg_m3, 5)} ${rho?.unit ?? "kg/m³"}${uncertaintyText(f.density_uncertainty)}`,
  });
}

export class FluidState {
  constructor(root, catalogue, colors) {
    this.root = root;
    this.cat = catalogue;
    this.line = root.querySelector(".fluid-at");
    this.source = root.querySelector(".fluid-model");
    const canvas = root.querySelector("canvas");
    this.chart = new Plot(canvas, { xLabel: t("js.properties.temperature_axis"), yLabel: t("js.properties.viscosity_axis"), yLog: true, timeCursor: false, colors });
    this.colors = colors;
    this.chart.onResize = () => this.chart.present();
    this.curves = new Map(); // "id|fraction" -> curve
    this.timer = 0;
    /** @type {AbortController | null} */
    this.controller = null;
    /** @type {((fluid: any) => void) | null} */
    this.onState = null; // (fluid) => void: the state as the API returned it
  }

  /** Show the state `read()` gives when asked ([id, temperature, fraction], strings, "" for the table's; null: none),
   * once the form has settled; `listed(id)` is the fluid's entry in GET /fluids.
   * @param {() => [string, string, string] | null} read
   * @param {(id: string) => any} listed
   */
  update(read, listed) {
    clearTimeout(this.timer);
    const asked = read();
    const table = asked && listed(asked[0]);
    // A new fluid is described at once from its table entry (GET /fluids gives what GET /fluids/{id} gives for the
    // table's state), so that nothing below the box moves when the state arrives.
    if (table && (this.root.hidden || this.root.dataset.fluid !== table.id)) {
      this.root.dataset.state = "loading";
      this.describe(table);
      this.chart.setSeries([]);
      this.chart.present();
    }
    this.timer = setTimeout(() => {
      const state = read();
      if (state) this.fetch(...state);
      else {
        this.controller?.abort();
        this.root.hidden = true;
      }
    }, SETTLE_MS);
  }

  /**
   * @param {string} id
   * @param {string} temperature
   * @param {string} fraction
   */
  async fetch(id, temperature, fraction) {
    this.controller?.abort();
    const controller = (this.controller = new AbortController());
    const query = [];
    if (temperature !== "") query.push(["temperature_c", temperature]);
    if (fraction !== "") query.push(["mass_fraction", fraction]);
    const base = `/fluids/${encodeURIComponent(id)}`;
    try {
      const answer = await getJson(`${base}?${toQuery(query)}`, controller.signal);
      if (!answer.ok) throw new Error(refusals(answer.data).map(([, message]) => message).join("; ") || answer.text);
      const state = answer.data;
      const key = `${id}|${state.mass_fraction ?? ""}`;
      let curve = this.curves.get(key);
      if (!curve) {
        /** @type {[string, string][]} */
        const own = state.mass_fraction === null ? [] : [["mass_fraction", String(state.mass_fraction)]];
        const drawn = await getJson(`${base}/curve?${toQuery(own)}`, controller.signal);
        if (!drawn.ok) throw new Error(drawn.text);
        curve = drawn.data;
        if (this.curves.size >= CURVES_KEPT) this.curves.clear();
        this.curves.set(key, curve);
      }
      if (controller.signal.aborted) return;
      this.show(state, curve);
    } catch (error) {
      if (controller.signal.aborted) return;
      this.root.hidden = false;
      this.root.dataset.state = "refused";
      this.line.textContent = t("js.properties.not_available", { error: /** @type {Error | undefined} */ (error)?.message ?? String(error) });
      this.source.textContent = "";
      if (temperature !== "" && fraction !== "") this.fetchRange(base, fraction, controller);
    }
  }

  /**
   * A mixture's temperature range at `fraction` (it moves with the freezing point), for the form's bounds.
   * @param {string} base
   * @param {string} fraction
   * @param {AbortController} controller
   */
  async fetchRange(base, fraction, controller) {
    try {
      const answer = await getJson(`${base}?${toQuery([["mass_fraction", fraction]])}`, controller.signal);
      if (answer.ok && !controller.signal.aborted && this.onState) this.onState(answer.data);
    } catch {
      // the refusal shown already says what is wrong
    }
  }

  show(state, curve) {
    this.root.dataset.state = "shown";
    this.describe(state);
    const c = this.colors;
    this.chart.setSeries([
      { x: Float64Array.from(curve.temperature_c), y: Float64Array.from(curve.viscosity_pa_s), color: c.ink, width: 1.8 },
      { x: Float64Array.of(state.temperature_c), y: Float64Array.of(state.viscosity_pa_s), color: c.cursor, width: 4, markers: true },
    ]);
    this.chart.present();
    this.chart.canvas.dataset.points = String(curve.temperature_c.length);
    this.chart.canvas.dataset.marked = `${state.temperature_c},${state.viscosity_pa_s}`;
    if (this.onState) this.onState(state);
  }

  /** The box's lines for a state (the curve's label too); a line is written only when it changes (they are live). */
  describe(state) {
    this.root.hidden = false;
    this.root.dataset.fluid = state.id;
    const write = (el, text) => {
      if (el.textContent !== text) el.textContent = text;
    };
    write(this.line, stateText(state, this.cat.fields));
    write(
      this.source,
      state.model_kind === "fixed_point"
        ? t("js.properties.fixed_point", { reason: state.fixed_point_reason })
        : t("js.properties.model", {
            source: state.model_source,
            low: formatNumber(state.temperature_range_c[0], 5),
            high: formatNumber(state.temperature_range_c[1], 5),
          }),
    );
    const [low, high] = state.temperature_range_c;
    const label = t("js.properties.aria", {
      fluid: state.name,
      low: formatNumber(low, 4),
      high: formatNumber(high, 4),
      temperature: formatNumber(state.temperature_c, 4),
    });
    this.chart.canvas.setAttribute("aria-label", label);
  }
}
