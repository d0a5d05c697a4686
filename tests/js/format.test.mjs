import assert from "node:assert/strict";
import { describe, test } from "node:test";

import { formatClock, formatCount, formatNumber, formatPower, formatQuantity, formatTick, superscript } from "../../app/static/format.js";

describe("formatNumber", () => {
  test("plain figures from 1e-4 up to 10^digits, trailing zeros dropped", () => {
    assert.equal(formatNumber(0.0731), "0.0731");
    assert.equal(formatNumber(0.5), "0.5");
    assert.equal(formatNumber(10), "10");
    assert.equal(formatNumber(123456), "123456");
    assert.equal(formatNumber(0.00012345, 3), "0.000123");
  });
  test("powers of ten outside that range, with a true minus sign", () => {
    assert.equal(formatNumber(-3.16421e-9), "−3.16421 × 10⁻⁹");
    assert.equal(formatNumber(1234567), "1.23457 × 10⁶");
    assert.equal(formatNumber(44555.2, 3), "4.46 × 10⁴");
    assert.equal(formatNumber(-0.25), "−0.25");
  });
  test("zero, null, undefined and non-finite values", () => {
    assert.equal(formatNumber(0), "0");
    assert.equal(formatNumber(null), "—");
    assert.equal(formatNumber(undefined), "—");
    assert.equal(formatNumber(NaN), "—");
    assert.equal(formatNumber(Infinity), "—");
  });
  test("digits are significant digits", () => {
    assert.equal(formatNumber(Math.PI, 3), "3.14");
    assert.equal(formatNumber(2 / 3, 4), "0.6667");
  });
});

test("superscript writes every digit and the minus sign raised", () => {
  assert.equal(superscript(-12), "⁻¹²");
  assert.equal(superscript(3), "³");
  assert.equal(superscript(0), "⁰");
});

test("formatPower: an exact power of ten as 10^e, anything else as a number", () => {
  assert.equal(formatPower(1e-3), "10⁻³");
  assert.equal(formatPower(1e-10), "10⁻¹⁰");
  assert.equal(formatPower(1e-12), "10⁻¹²");
  assert.equal(formatPower(1e-7), "10⁻⁷");
  assert.equal(formatPower(100), "10²");
  assert.equal(formatPower(1), "10⁰");
  assert.equal(formatPower(2e-3), "0.002");
  assert.equal(formatPower(0), "0");
  assert.equal(formatPower(null), "—");
});

test("formatQuantity adds the unit to a value, not to a missing one", () => {
  assert.equal(formatQuantity(0.0731, "m"), "0.0731 m");
  assert.equal(formatQuantity(null, "m"), "—");
  assert.equal(formatQuantity(2, ""), "2");
  assert.equal(formatQuantity(1.23456, "s", 3), "1.23 s");
});

test("formatCount groups thousands with spaces", () => {
  assert.equal(formatCount(10000), "10 000");
  assert.equal(formatCount(1234567), "1 234 567");
  assert.equal(formatCount(999), "999");
  assert.equal(formatCount(12.6), "13");
  assert.equal(formatCount(null), "—");
});

describe("formatTick", () => {
  test("as many decimals as the step needs", () => {
    assert.equal(formatTick(2.5, 2.5), "2.5");
    assert.equal(formatTick(5, 2.5), "5.0");
    assert.equal(formatTick(0.1, 0.05), "0.10");
    assert.equal(formatTick(-0.2, 0.1), "−0.2");
    assert.equal(formatTick(10, 5), "10");
  });
  test("zero is 0 whatever the rounding of the step", () => {
    assert.equal(formatTick(1e-17, 0.1), "0");
  });
  test("large and small magnitudes in powers of ten", () => {
    assert.equal(formatTick(200000, 100000), "2×10⁵");
    assert.equal(formatTick(0.0005, 0.0001), "5×10⁻⁴");
  });
});

test("formatClock: a resolution suited to the run's length", () => {
  assert.equal(formatClock(1.23456, 10), "1.23");
  assert.equal(formatClock(12.345, 100), "12.3");
  assert.equal(formatClock(1234.5, 5000), "1235");
  assert.equal(formatClock(0.0123456, 0.05), "0.0123");
});
