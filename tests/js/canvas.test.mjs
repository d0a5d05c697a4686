import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { locate, sample } from "../../app/static/canvas.js";

const grid = Float64Array.from({ length: 11 }, (_, k) => k * 0.1);

describe("locate a time on the output grid", () => {
  test("the interval and the fraction in it", () => {
    const [i, f] = locate(grid, 0.25, [0, 0]);
    assert.equal(i, 2);
    assert.ok(Math.abs(f - 0.5) < 1e-9);
  });
  test("a grid point starts its interval", () => {
    assert.deepEqual(locate([0, 1, 2, 3], 2, [0, 0]), [2, 0]);
  });
  test("before the start and after the end", () => {
    assert.deepEqual(locate(grid, -1, [9, 9]), [0, 0]);
    assert.deepEqual(locate(grid, 0, [9, 9]), [0, 0]);
    assert.deepEqual(locate(grid, 5, [0, 0]), [9, 1]);
    assert.deepEqual(locate(grid, 1, [0, 0]), [9, 1]);
  });
  test("a grid of fewer than two points", () => {
    assert.deepEqual(locate([0], 0.5, [3, 3]), [0, 0]);
    assert.deepEqual(locate([], 0.5, [3, 3]), [0, 0]);
  });
  test("writes into out and returns it", () => {
    const out = [0, 0];
    assert.equal(locate(grid, 0.5, out), out);
  });
  test("the hint: the next interval, a jump ahead, a jump back and a wrong hint all give the same answer", () => {
    const times = [0.05, 0.15, 0.95, 0.33, 0.34, 0.01];
    const out = [0, 0];
    for (const t of times) {
      const expected = locate(grid, t, [0, 0], 0);
      assert.deepEqual(locate(grid, t, out, out[0]), expected);
      for (const hint of [0, 3, 9, 10, -1, 42]) assert.deepEqual(locate(grid, t, [0, 0], hint), expected);
    }
  });
  test("an uneven grid (adaptive output)", () => {
    const uneven = [0, 0.001, 0.01, 0.5, 2, 10];
    const [i, f] = locate(uneven, 1.25, [0, 0]);
    assert.equal(i, 3);
    assert.ok(Math.abs(f - 0.5) < 1e-12);
  });
});

test("sample interpolates linearly inside an interval", () => {
  const values = [0, 10, 20];
  assert.equal(sample(values, 0, 0), 0);
  assert.equal(sample(values, 0, 0.25), 2.5);
  assert.equal(sample(values, 1, 1), 20);
  assert.ok(Number.isNaN(sample([1, NaN], 0, 0.5)), "a missing sample is NaN");
});
