// The service's catalogue (GET /catalogue), embedded in the page as a JSON data block: every label,
// colour, default and bound the page shows comes from it, so the page names no drag law, method kind
// or regime of its own. `indexCatalogue` is pure; only `readCatalogue` touches the document.

/**
 * The catalogue written into the page's <script type="application/json" id="catalogue"> block.
 * @param {Pick<Document, "getElementById">} [doc]
 * @param {string} [id]
 * @returns {Catalogue}
 */
export function readCatalogue(doc = document, id = "catalogue") {
  const node = doc.getElementById(id);
  if (!node) throw new Error(`the page has no #${id} data block`);
  return indexCatalogue(JSON.parse(node.textContent));
}

const byName = (items) => new Map((items ?? []).map((item) => [item.name, item]));
const FALLBACK_COLOUR = "#5b6475";

/**
 * The request that a computed preset's endpoint takes: "/critical-damping" -> "critical_damping".
 * @param {string | null | undefined} endpoint
 * @returns {string}
 */
export function requestOfEndpoint(endpoint) {
  return String(endpoint ?? "")
    .replace(/^\/+/, "")
    .replaceAll("-", "_");
}

/**
 * The indexed catalogue, as `indexCatalogue` returns it.
 * @typedef {ReturnType<typeof indexCatalogue>} Catalogue
 */

/**
 * Lookups by name over the catalogue's lists; an unknown name reads as itself (a label) or a neutral grey (a colour).
 * @param {any} data the catalogue as GET /catalogue answers it
 */
export function indexCatalogue(data) {
  const laws = byName(data.drag_laws);
  const methods = byName(data.methods);
  const kinds = byName(data.method_kinds);
  const regimes = byName(data.regimes);
  const orientations = byName(data.orientations);
  const containers = byName(data.containers ?? []);
  const presets = byName(data.presets);
  const truths = data.truths ?? data.methods.filter((m) => m.truth).map((m) => m.name);
  const lawFields = [];
  for (const law of data.drag_laws) for (const name of law.fields ?? []) if (!lawFields.includes(name)) lawFields.push(name);

  return {
    data,
    version: data.version,
    fields: data.fields,
    requests: data.requests,
    studies: data.studies,
    truths,
    customFluid: data.custom_fluid,
    dragLaws: data.drag_laws,
    methods: data.methods,
    regimes: data.regimes,
    presets: data.presets,
    gravityPresets: data.gravity_presets,
    containers: data.containers ?? [],
    /** Every field that some drag law takes beyond the common ones (e.g. a drag coefficient). */
    lawFields,

    field: (name) => data.fields[name] ?? null,
    law: (name) => laws.get(name) ?? null,
    method: (name) => methods.get(name) ?? null,
    preset: (name) => presets.get(name) ?? null,
    methodNames: data.methods.map((m) => m.name),

    dragLabel: (name) => laws.get(name)?.label ?? name,
    methodLabel: (name) => methods.get(name)?.label ?? name,
    methodColour: (name) => methods.get(name)?.colour ?? FALLBACK_COLOUR,
    kindLabel: (kind) => kinds.get(kind)?.label ?? kind,
    orientationLabel: (name) => orientations.get(name)?.label ?? name,
    containerLabel: (name) => containers.get(name)?.label ?? name,
    regimeLabel: (name) => regimes.get(name)?.label ?? name,
    regimeColour: (name) => regimes.get(name)?.colour ?? FALLBACK_COLOUR,
    /** A regime's place in the catalogue's order (undamped to overdamped); unknown ones last. */
    regimeRank: (name) => (regimes.has(name) ? data.regimes.findIndex((r) => r.name === name) : data.regimes.length),
    /** Whether a method is a truth (the closed form or the reference) rather than an integrator. */
    isTruth: (name) => methods.get(name)?.truth ?? truths.includes(name),
    /** The truth a run under this drag law is measured against ("exact" or "reference"). */
    truthOf: (lawName) => laws.get(lawName)?.truth ?? null,
    /** The extra fields a drag law takes (shown in the form only for that law). */
    fieldsOfLaw: (lawName) => laws.get(lawName)?.fields ?? [],
    /** The field names an endpoint takes, by request name (simulate, convergence, compare_fluids, critical_damping). */
    request: (name) => data.requests[name] ?? [],
  };
}
