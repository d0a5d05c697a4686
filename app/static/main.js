// The page: reads the embedded catalogue and wires the form, the run, the results, the plots, the
// animation, the studies and the share link together. Each concern lives in its own module.

import { getJson, simulateUrl } from "./api.js";
import { onThemeChange, theme } from "./canvas.js";
import { readCatalogue } from "./catalogue.js";
import { formatCount } from "./format.js";
import { Figures } from "./figures.js";
import { ParamsForm, copyLink, showShareLink } from "./form.js";
import { t, withLanguage } from "./i18n.js";
import { LiveBench } from "./live.js";
import { PinnedRun } from "./pinned.js";
import { BenchTools, arrowScale } from "./tools.js";
import { initMap } from "./map.js";
import { initMeasure } from "./measure.js";
import { Player } from "./player.js";
import { FluidState } from "./properties.js";
import { paintSwatches, renderFinals, renderLegends, renderSystem, renderTable, renderWarnings, fillEnergySelect, setStatus } from "./results.js";
import { readRun, runFileName, toArray } from "./run.js";
import { initUncertainty } from "./uncertainty.js";
import { Scene } from "./scene.js";
import { initStudies } from "./studies.js";

/** @import { Run } from "./run.js" */

/**
 * The page's element of this id, typed as the caller takes it (an input where a field is read): the template writes
 * every id the page asks for.
 * @template {HTMLElement} [T=HTMLElement]
 * @param {string} id
 * @returns {T}
 */
const $ = (id) => /** @type {T} */ (document.getElementById(id));
const catalogue = readCatalogue();
const colors = theme();
const results = $("results");
const form = new ParamsForm($("params"), catalogue, { status: setStatus });
/** The request's tank or side wall for the drawing: its kind and size [m], or null in open fluid. */
function boundaryOf(p, cat) {
  const container = cat.containers?.find((c) => c.name === p.container);
  if (!container?.size_field) return null;
  return { kind: container.name, size: p[container.size_field] };
}

const scene = new Scene($("scene"), colors);
const figures = new Figures(document, colors);
const player = new Player(scene, figures.all(), {
  play: $("play"),
  restart: $("restart"),
  step: $("step"),
  stepBack: $("step-back"),
  speed: $("speed"),
  speedValue: $("speed-value"),
  scrub: $("scrub"),
  clock: $("clock"),
  note: $("scene-note"),
});

const pinned = new PinnedRun(new Scene($("scene-pinned"), colors), {
  pin: $("pin"),
  panel: $("pinned-panel"),
  label: $("pinned-label"),
  box: $("pinned-box"),
}, (law) => catalogue.dragLabel(law));
player.extras.push(pinned);
const tools = new BenchTools(scene, player, {
  ruler: $("tool-ruler"),
  arrows: $("tool-arrows"),
  forces: $("tool-forces"),
  watch: $("watch"),
  lap: $("watch-lap"),
  watchReset: $("watch-reset"),
  reading: $("watch-reading"),
  laps: $("watch-laps"),
});

/** @type {Run | null} */
let current = null; // the run on screen
let runCount = 0;
/** @type {AbortController | null} */
let controller = null;
/** @type {string | null} */
let jsonUrl = null;

/** Phones: the results are far below the controls, so a run asked for by a button brings them into view. */
const NARROW = "(max-width: 760px)";

/**
 * Check the form, ask the service, and show the answer (or the refusal next to its fields). `live`: asked for
 * by a slider or the dragged sphere, so the animation goes on from where it was (from 0 once a drag is `released`).
 */
async function run({ live = false, released = false } = {}) {
  form.clearErrors();
  const { errors, query } = form.readForm();
  const previous = current ? t("js.run.previous") : "";
  if (errors.length) {
    form.showErrors(errors);
    setStatus(t("js.run.not_run", { previous }), "error");
    return;
  }
  controller?.abort();
  controller = new AbortController();
  const started = performance.now();
  setStatus(t("js.run.running"), "busy");
  results.setAttribute("aria-busy", "true");
  try {
    const answer = await getJson(simulateUrl(query), controller.signal);
    if (answer.status === 422 && answer.data) {
      form.showErrors(form.apiErrors(answer.data));
      setStatus(t("js.run.refused", { previous }), "error");
      return;
    }
    if (!answer.ok || !answer.data) {
      setStatus(t("js.run.http", { status: answer.status }), "error");
      return;
    }
    show(answer.data, query, answer.text, live && !released);
    if (!live && matchMedia(NARROW).matches) $("scene-title").scrollIntoView({ behavior: "smooth", block: "start" });
    const n = answer.data.parameters.methods.length;
    const ms = Math.round(performance.now() - started);
    setStatus(t(n > 1 ? "js.run.ran_many" : "js.run.ran_one", { n, samples: formatCount(answer.data.t_s.length), ms }), "ok");
    showShareLink(withLanguage(form.linkQuery(query)), { field: $("share-url"), permalink: $("permalink") });
  } catch (error) {
    if (/** @type {Error} */ (error).name === "AbortError") return;
    setStatus(t("js.run.failed", { error: /** @type {Error} */ (error).message }), "error");
  } finally {
    results.setAttribute("aria-busy", "false");
  }
}

function show(data, query, text, keepTime = false) {
  const p = data.parameters;
  current = readRun(data, catalogue);
  runCount += 1;

  renderFinals(current, catalogue);
  renderTable(current, pinned.run);
  renderSystem(data.system, p, catalogue);
  renderWarnings(data.warnings);
  renderLegends(current, figures.energyColours);
  fillEnergySelect(current);
  figures.show(current);
  showPinned();
  const vertical = p.orientation === "vertical";
  /** @type {Element} */ ($("scene").closest(".scene-box")).classList.toggle("is-vertical", vertical);
  scene.setData({
    t: current.t,
    radius: p.radius_m,
    fluid: p.fluid,
    ref: current.ref,
    equilibrium: current.equilibrium,
    vertical,
    gravity: p.gravity_m_per_s2,
    boundary: boundaryOf(p, catalogue),
    methods: current.methods.map((m) => ({ name: m.name, x: m.x, v: m.v, every: m.every, color: m.color, scale: !m.diverged })),
    arrowScale: arrowScale(current.truth?.v ?? current.methods[0].v),
    forces: forcesOf(current),
  });

  // The downloads: the CSV of the share link's query, the JSON of this very answer.
  /** @type {HTMLAnchorElement} */ ($("download-csv")).href = `/simulate?${query}&format=csv`;
  if (jsonUrl) URL.revokeObjectURL(jsonUrl);
  jsonUrl = URL.createObjectURL(new Blob([text], { type: "application/json" }));
  /** @type {HTMLAnchorElement} */ ($("download-json")).href = jsonUrl;
  const name = runFileName(p);
  /** @type {HTMLAnchorElement} */ ($("download-csv")).download = `${name}.csv`;
  /** @type {HTMLAnchorElement} */ ($("download-json")).download = `${name}.json`;

  results.dataset.state = "ready";
  results.dataset.run = String(runCount);
  results.dataset.query = query;
  results.dataset.fluid = p.fluid.id;
  player.setRun(current, keepTime);
  bench.fresh();
}

/** The forces on the scene's sphere (the followed method's, as the service sent them) and their arrows' scale. */
function forcesOf(run) {
  const ref = run.methods.find((m) => m.name === run.ref);
  if (!ref || !Array.isArray(ref.result.spring_force_n) || !Array.isArray(ref.result.drag_force_n)) return null;
  const spring = toArray(ref.result.spring_force_n);
  const drag = toArray(ref.result.drag_force_n);
  const energy = figures.energyColours;
  return { spring, drag, scale: arrowScale(spring, drag), colors: { spring: energy.potential, drag: energy.dissipated } };
}

/** The pinned run's curves beside the current run's on the x(t) plot (none when nothing is pinned). */
function showPinned() {
  if (!current) return;
  const x = figures.plots.x;
  x.setSeries([...x.series.filter((s) => !s.pinned), ...pinned.positionSeries(current)]);
}

// ---------------------------------------------------------------- wiring

const bench = new LiveBench({
  form,
  run,
  results,
  scene,
  player,
  presets: [.../** @type {NodeListOf<HTMLElement>} */ (document.querySelectorAll("[data-preset]"))],
  stale: $("stale-note"),
  links: {
    share: $("share-url"),
    copy: $("copy-link"),
    anchors: [$("permalink"), $("download-csv"), $("download-json")],
  },
});

paintSwatches(document, catalogue);
form.listen();
player.listen();
bench.listen();
tools.listen();
// A change of colour scheme: every drawing takes the new palette (the series and legends carry colours of their own).
onThemeChange(() => {
  if (current) {
    if (scene.run) scene.run.forces = forcesOf(current);
    figures.show(current);
    showPinned();
    renderLegends(current, figures.energyColours);
  }
  for (const layered of [scene, pinned.scene, ...figures.all()]) layered.invalidate();
  player.draw();
});
$("pin").addEventListener("click", () => {
  pinned.toggle(current);
  showPinned();
  if (current) renderTable(current, pinned.run);
  player.draw();
});
$("params").addEventListener("submit", (event) => {
  event.preventDefault();
  run();
});
$("reset").addEventListener("click", () => form.setDefaults());
for (const button of /** @type {NodeListOf<HTMLButtonElement>} */ (document.querySelectorAll("[data-preset]"))) {
  button.addEventListener("click", async () => {
    if (await form.usePreset(button.dataset.preset)) {
      bench.pressPreset(button.dataset.preset);
      bench.syncAll();
      run();
    }
  });
}
$("energy-method").addEventListener("change", () => {
  figures.showEnergy();
  player.draw();
});
$("copy-link").addEventListener("click", () => copyLink($("share-url"), $("copy-link")));
// A unit changed: the same run, so the link (which says the form's units) follows at once.
$("params").addEventListener("change", (event) => {
  if (!/** @type {Element} */ (event.target).matches("select[data-unit-for]") || !current || results.dataset.stale === "true") return;
  showShareLink(withLanguage(form.linkQuery(results.dataset.query)), { field: $("share-url"), permalink: $("permalink") });
});

initStudies(form, colors, catalogue);
initMeasure(form, colors);
initMap(form, colors, catalogue);
initUncertainty(form, colors);

const fluidState = new FluidState($("fluid-state"), catalogue, colors);
fluidState.onState = (state) => {
  form.showTemperatureRange(state);
  bench.syncAll();
};
const showFluidState = () => fluidState.update(() => form.fluidState(), (id) => form.fluidById.get(id));
form.onFluidShown(showFluidState);
for (const name of ["temperature_c", "mass_fraction"]) form.input(name)?.addEventListener("input", showFluidState);

async function start() {
  player.draw();
  try {
    const answer = await getJson("/fluids");
    if (!answer.ok || !Array.isArray(answer.data)) throw new Error(t("js.fluids.http", { status: answer.status }));
    form.setFluids(answer.data);
  } catch (error) {
    setStatus(t("js.fluids.failed", { error: /** @type {Error} */ (error).message }), "error");
  }
  if (!form.applyQuery(location.search)) form.setDefaults();
  if (form.hasErrors()) {
    setStatus(t("js.link.bad"), "error");
    return;
  }
  await run();
}

start();

// The language switch: the same page in the other language, keeping the address's query (the run on screen).
for (const link of /** @type {NodeListOf<HTMLAnchorElement>} */ (document.querySelectorAll(".languages a[data-lang]"))) {
  link.addEventListener("click", (event) => {
    event.preventDefault();
    const query = new URLSearchParams(location.search);
    query.set("lang", /** @type {string} */ (link.dataset.lang));
    location.assign(`${location.pathname}?${query.toString().replaceAll("%2C", ",")}`);
  });
}
