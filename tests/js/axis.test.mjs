import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { decadeLabel, decadeRange, decades, labelStride, logTicks, niceTicks, paddedRange, positiveExtent, tickLabel } from "../../app/static/axis.js";

const close = (a, b) => assert.ok(Math.abs(a - b) <= 1e-12 * Math.max(1, Math.abs(b)), `${a} != ${b}`);

describe("niceTicks", () => {
  test("round steps of 1, 2, 2.5 or 5 times a power of ten", () => {
    assert.deepEqual(niceTicks(0, 10, 4), { ticks: [0, 2.5, 5, 7.5, 10], step: 2.5 });
    assert.deepEqual(niceTicks(0, 1, 5).step, 0.2);
    assert.equal(niceTicks(0, 100, 2).step, 50);
    assert.equal(niceTicks(0, 7, 7).step, 1);
  });
  test("ticks cover the range and stay inside it", () => {
    const { ticks, step } = niceTicks(-0.105, 0.105, 5);
    assert.equal(step, 0.05);
    assert.ok(ticks[0] >= -0.105 && ticks.at(-1) <= 0.105);
    assert.ok(ticks.includes(0), "zero is exactly 0");
    for (let k = 1; k < ticks.length; k++) close(ticks[k] - ticks[k - 1], step);
  });
  test("an empty range has one tick", () => {
    assert.deepEqual(niceTicks(3, 3, 5), { ticks: [3], step: 1 });
    assert.deepEqual(niceTicks(3, 1, 5), { ticks: [3], step: 1 });
  });
});

describe("decades and ranges", () => {
  test("decades: a power of ten is its own bound", () => {
    assert.deepEqual(decades(1e-3, 1e2), [-3, 2]);
    assert.deepEqual(decades(2e-3, 5e1), [-3, 2]);
  });
  test("positiveExtent ignores zeros, negatives, NaN and infinities", () => {
    assert.deepEqual(positiveExtent([0, -1, 3, NaN, 0.5, Infinity, 7]), [0.5, 7]);
    assert.equal(positiveExtent([0, -2, NaN]), null);
  });
  test("decadeRange covers the values, at least one decade wide", () => {
    assert.deepEqual(decadeRange([3e-9, 2e-4, 0.5]), [-9, 0]);
    assert.deepEqual(decadeRange([1e-3]), [-3, -2]);
    assert.deepEqual(decadeRange([2, 3]), [0, 1]);
    assert.deepEqual(decadeRange([]), [0, 1]);
    assert.deepEqual(decadeRange([null, 0, -1]), [0, 1]);
  });
  test("paddedRange pads a linear axis by 5 % and a flat line by 10 %", () => {
    const [a, b] = paddedRange(0, 10, false);
    close(a, -0.5);
    close(b, 10.5);
    assert.deepEqual(paddedRange(2, 2, false), [1.8, 2.2]);
    assert.deepEqual(paddedRange(0, 0, false), [-1, 1]);
  });
  test("paddedRange takes whole decades on a log axis, widened when inside one", () => {
    const cases = [
      [[3e-9, 2e-4], [1e-9, 1e-3]],
      [[1e-3, 1e-3], [1e-4, 1e-2]],
      [[2e-3, 5e-3], [1e-3, 1e-2]],
    ];
    for (const [[lo, hi], expected] of cases) paddedRange(lo, hi, true).forEach((v, k) => close(v, expected[k]));
  });
  test("paddedRange without data", () => {
    assert.deepEqual(paddedRange(Infinity, -Infinity, false), [-1, 1]);
    assert.deepEqual(paddedRange(NaN, 1, true), [1e-12, 1]);
  });
});

test("labelStride: every how many decades a label fits", () => {
  assert.equal(labelStride(10, 500, 26), 1);
  assert.equal(labelStride(10, 100, 26), 3);
  assert.equal(labelStride(4, 0, 20), 80);
});

test("logTicks: powers of ten, thinned to about count", () => {
  assert.deepEqual(logTicks(1e-12, 1, 20).ticks.length, 13);
  const { ticks, step, log } = logTicks(1e-12, 1, 4);
  assert.equal(step, 3);
  assert.equal(log, true);
  assert.deepEqual(ticks.map((t) => Math.round(Math.log10(t))), [-12, -9, -6, -3, 0]);
});

test("tick labels: decades as 10^e, linear ticks as round numbers", () => {
  assert.equal(decadeLabel(-3), "10⁻³");
  assert.equal(tickLabel(1e-6, 1, true), "10⁻⁶");
  assert.equal(tickLabel(7.5, 2.5), "7.5");
});
