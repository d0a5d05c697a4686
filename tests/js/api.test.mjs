import assert from "node:assert/strict";
import { test } from "node:test";

import { parseJson, refusals, simulateUrl } from "../../app/static/api.js";

test("the run's URL asks for the energy terms besides the share query", () => {
  assert.equal(simulateUrl("mass_kg=0.5&methods=rk4,exact"), "/simulate?mass_kg=0.5&methods=rk4,exact&energy_terms=true");
  assert.equal(simulateUrl(""), "/simulate?energy_terms=true");
  assert.equal(simulateUrl("a=1", []), "/simulate?a=1");
});

test("parseJson: null for what is not JSON", () => {
  assert.deepEqual(parseJson('{"a": 1}'), { a: 1 });
  assert.equal(parseJson("<html>"), null);
  assert.equal(parseJson(""), null);
});

test("a 422 as refusals by field: the form's field when it shows it, else the form", () => {
  const body = {
    detail: [
      { loc: ["query", "time_step_s"], msg: "time_step_s: 1e10 fixed steps", type: "value_error" },
      { loc: ["body", "viscosity_pa_s"], msg: "viscosity_pa_s: above the largest allowed", type: "unavailable" },
      { loc: ["body", "methods", 0], msg: "methods: unknown method; allowed: the names listed at GET /catalogue (methods)", type: "enum" },
      { loc: ["body"], msg: "body: not an object", type: "model_type" },
    ],
  };
  const shown = new Set(["time_step_s", "methods"]);
  assert.deepEqual(refusals(body, (field) => shown.has(field)), [
    ["time_step_s", "time_step_s: 1e10 fixed steps"],
    ["form", "viscosity_pa_s: above the largest allowed"],
    ["methods", "methods: unknown method; allowed: the names listed at GET /catalogue (methods)"],
    ["form", "body: not an object"],
  ]);
});

test("a plain detail, or none, is the form's", () => {
  assert.deepEqual(refusals({ detail: "too many requests" }), [["form", "too many requests"]]);
  assert.deepEqual(refusals({}), [["form", "the request was refused"]]);
  assert.deepEqual(refusals(null), [["form", "the request was refused"]]);
});
