// A small catalogue of the shape GET /catalogue answers (see app/web/catalogue.py), for the unit tests.
// The names are the API's; the test of the real catalogue (catalogue.test.mjs) reads the service's own.

import { readFileSync } from "node:fs";

export const CATALOGUE = {
  version: "test",
  drag_laws: [
    { name: "linear_law", label: "Linear law", formula: "F = c v", description: "Linear.", reference: "R1", linear: true, exact: true, truth: "exact", reynolds_range: [0, 1], fields: [] },
    { name: "square_law", label: "Square law", formula: "F = b |v| v", description: "Square.", reference: "R2", linear: false, exact: false, truth: "reference", reynolds_range: [1000, 200000], fields: ["drag_coefficient_cd"] },
    { name: "blended_law", label: "Blended law", formula: "F = ...", description: "Blend.", reference: "R3", linear: false, exact: false, truth: "reference", reynolds_range: [0, 200000], fields: ["drag_coefficient_cd", "blend"] },
  ],
  methods: [
    { name: "euler", label: "Explicit Euler", kind: "fixed_step", kind_label: "fixed step", implicit: false, order: 1, colour: "#d62728", truth: false },
    { name: "rk45", label: "Dormand-Prince 5(4)", kind: "adaptive", kind_label: "adaptive", implicit: false, order: 5, colour: "#1f9e48", truth: false },
    { name: "exact", label: "Exact", kind: "closed_form", kind_label: "closed form", implicit: false, order: null, colour: "#1d2433", truth: true },
    { name: "reference", label: "Reference", kind: "reference", kind_label: "reference", implicit: false, order: null, colour: "#6b7280", truth: true },
  ],
  method_kinds: [
    { name: "fixed_step", label: "fixed step" },
    { name: "adaptive", label: "adaptive" },
    { name: "closed_form", label: "closed form" },
    { name: "reference", label: "reference" },
  ],
  truths: ["exact", "reference"],
  regimes: [
    { name: "undamped", label: "undamped", description: "", colour: "#6b7280" },
    { name: "underdamped", label: "underdamped", description: "", colour: "#3b5fc9" },
    { name: "critically_damped", label: "critically damped", description: "", colour: "#1e7b43" },
    { name: "overdamped", label: "overdamped", description: "", colour: "#b45309" },
  ],
  orientations: [
    { name: "horizontal", label: "Horizontal: gravity across the motion" },
    { name: "vertical", label: "Vertical: gravity and buoyancy, x downward" },
  ],
  gravity_presets: [{ name: "earth", label: "Earth", gravity_m_per_s2: 9.80665 }],
  fields: {
    mass_kg: { label: "Mass", symbol: "m", unit: "kg", type: "number", default: 0.5, minimum: 1e-6, maximum: 1000, choices: null, description: "" },
    drag: { label: "Drag law", symbol: "", unit: "", type: "string", default: "linear_law", minimum: null, maximum: null, choices: ["linear_law", "square_law", "blended_law"], description: "" },
    drag_coefficient_cd: { label: "Drag coefficient", symbol: "C_d", unit: "1", type: "number", default: 0.47, minimum: 0.01, maximum: 10, choices: null, description: "" },
    radius_m: { label: "Radius", symbol: "r", unit: "m", type: "number", default: 0.05, minimum: 1e-6, maximum: 1, choices: null, description: "" },
    spring_constant_n_per_m: { label: "Spring constant", symbol: "k", unit: "N/m", type: "number", default: 10, minimum: 1e-4, maximum: 1e6, choices: null, description: "" },
    initial_position_m: { label: "Initial position", symbol: "x₀", unit: "m", type: "number", default: 0.1, minimum: -10, maximum: 10, choices: null, description: "" },
    initial_velocity_m_per_s: { label: "Initial velocity", symbol: "v₀", unit: "m/s", type: "number", default: 0, minimum: -100, maximum: 100, choices: null, description: "" },
    gravity_m_per_s2: { label: "Gravity", symbol: "g", unit: "m/s²", type: "number", default: 9.80665, minimum: 0, maximum: 100, choices: null, description: "" },
    duration_s: { label: "Duration", symbol: "T", unit: "s", type: "number", default: 10, minimum: 0.001, maximum: 10000, choices: null, description: "" },
    viscosity_pa_s: { label: "Viscosity", symbol: "η", unit: "Pa·s", type: "number", default: null, minimum: 0, maximum: 1e6, choices: null, description: "" },
    density_kg_m3: { label: "Density", symbol: "ρ", unit: "kg/m³", type: "number", default: null, minimum: 0, maximum: 25000, choices: null, description: "" },
  },
  requests: {
    simulate: ["fluid", "mass_kg", "drag", "drag_coefficient_cd", "methods", "energy_terms"],
    convergence: ["fluid", "mass_kg", "drag", "duration_s", "methods", "time_steps_s", "tolerances"],
    compare_fluids: ["mass_kg", "drag", "duration_s", "fluids"],
    critical_damping: ["fluid", "viscosity_pa_s", "density_kg_m3", "mass_kg"],
  },
  studies: { reference_rtol: 1e-12, ladder_rungs: 10, ladder_samples: 64, default_tolerances: [1e-3, 1e-6, 1e-10] },
  presets: [
    { name: "water", kind: "fluid", label: "Water", fields: { fluid: "water" } },
    { name: "critical", kind: "computed", label: "Critically damped", endpoint: "/critical-damping" },
  ],
  custom_fluid: "custom",
};

/** The service's own catalogue when tests/test_js.py hands one over (VISCOSPRING_CATALOGUE, a JSON file), else null. */
export function serviceCatalogue() {
  const path = process.env.VISCOSPRING_CATALOGUE;
  return path ? JSON.parse(readFileSync(path, "utf8")) : null;
}
