import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { indexCatalogue, readCatalogue, requestOfEndpoint } from "../../app/static/catalogue.js";
import { CATALOGUE, serviceCatalogue } from "./fixture.mjs";

describe("indexCatalogue", () => {
  const cat = indexCatalogue(CATALOGUE);

  test("labels by name, an unknown name as itself", () => {
    assert.equal(cat.dragLabel("square_law"), "Square law");
    assert.equal(cat.dragLabel("no_such_law"), "no_such_law");
    assert.equal(cat.methodLabel("rk45"), "Dormand-Prince 5(4)");
    assert.equal(cat.kindLabel("fixed_step"), "fixed step");
    assert.equal(cat.kindLabel("closed_form"), "closed form");
    assert.equal(cat.kindLabel("other"), "other");
    assert.equal(cat.regimeLabel("critically_damped"), "critically damped");
    assert.equal(cat.orientationLabel("vertical"), "Vertical: gravity and buoyancy, x downward");
  });

  test("colours of methods and regimes, a neutral grey for an unknown one", () => {
    assert.equal(cat.methodColour("euler"), "#d62728");
    assert.equal(cat.regimeColour("overdamped"), "#b45309");
    assert.match(cat.methodColour("nope"), /^#[0-9a-f]{6}$/);
  });

  test("regimes rank in the catalogue's order, unknown ones last", () => {
    assert.deepEqual(["overdamped", "x", "undamped", "underdamped"].sort((a, b) => cat.regimeRank(a) - cat.regimeRank(b)), [
      "undamped",
      "underdamped",
      "overdamped",
      "x",
    ]);
  });

  test("truths, and the truth of each drag law", () => {
    assert.deepEqual(cat.truths, ["exact", "reference"]);
    assert.equal(cat.isTruth("exact"), true);
    assert.equal(cat.isTruth("reference"), true);
    assert.equal(cat.isTruth("euler"), false);
    assert.equal(cat.truthOf("linear_law"), "exact");
    assert.equal(cat.truthOf("square_law"), "reference");
    assert.equal(cat.truthOf("nope"), null);
  });

  test("the fields a drag law takes, and all of them once", () => {
    assert.deepEqual(cat.fieldsOfLaw("linear_law"), []);
    assert.deepEqual(cat.fieldsOfLaw("square_law"), ["drag_coefficient_cd"]);
    assert.deepEqual(cat.fieldsOfLaw("nope"), []);
    assert.deepEqual(cat.lawFields, ["drag_coefficient_cd", "blend"]);
  });

  test("requests, presets, fields, studies", () => {
    assert.deepEqual(cat.request("compare_fluids"), ["mass_kg", "drag", "duration_s", "fluids"]);
    assert.deepEqual(cat.request("nope"), []);
    assert.equal(cat.preset("critical").endpoint, "/critical-damping");
    assert.equal(cat.preset("nope"), null);
    assert.equal(cat.field("mass_kg").unit, "kg");
    assert.equal(cat.field("nope"), null);
    assert.equal(cat.studies.ladder_samples, 64);
    assert.equal(cat.customFluid, "custom");
    assert.deepEqual(cat.methodNames, ["euler", "rk45", "exact", "reference"]);
  });

  test("truths are read from the methods when the list is missing", () => {
    const { truths, ...rest } = CATALOGUE;
    assert.deepEqual(indexCatalogue(rest).truths, ["exact", "reference"]);
  });
});

test("a computed preset's endpoint names its request", () => {
  assert.equal(requestOfEndpoint("/critical-damping"), "critical_damping");
  assert.equal(requestOfEndpoint("compare-fluids"), "compare_fluids");
  assert.equal(requestOfEndpoint(undefined), "");
});

test("readCatalogue parses the page's JSON data block", () => {
  const doc = { getElementById: (id) => (id === "catalogue" ? { textContent: JSON.stringify(CATALOGUE) } : null) };
  assert.equal(readCatalogue(doc).dragLabel("square_law"), "Square law");
  assert.throws(() => readCatalogue({ getElementById: () => null }), /catalogue/);
});

test("the service's catalogue indexes: every drag law has a truth the methods list, every method a colour", (t) => {
  const data = serviceCatalogue();
  if (!data) {
    t.skip("VISCOSPRING_CATALOGUE not set (tests/test_js.py sets it)");
    return;
  }
  const cat = indexCatalogue(data);
  for (const law of cat.dragLaws) {
    assert.ok(cat.truths.includes(cat.truthOf(law.name)), law.name);
    assert.equal(cat.isTruth(cat.truthOf(law.name)), true);
    for (const name of cat.fieldsOfLaw(law.name)) assert.ok(cat.field(name), `${law.name} takes ${name}`);
  }
  for (const m of cat.methods) {
    assert.match(cat.methodColour(m.name), /^#[0-9a-f]{6}$/i);
    assert.notEqual(cat.kindLabel(m.kind), undefined);
  }
  for (const r of cat.regimes) assert.match(cat.regimeColour(r.name), /^#[0-9a-f]{6}$/i);
  for (const preset of cat.presets.filter((p) => p.endpoint)) assert.ok(cat.request(requestOfEndpoint(preset.endpoint)).length, preset.name);
  for (const name of cat.request("simulate")) assert.ok(cat.field(name), name);
});
