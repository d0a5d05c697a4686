// Number formatting shared by the boxes, the tables, the summary and the plot axes, with the decimal separator of the
// page's language (a comma in German); the data attributes the tests read keep JavaScript's own number format.

import { language } from "./i18n.js";

const SUPERSCRIPT = { "-": "⁻", "+": "", 0: "⁰", 1: "¹", 2: "²", 3: "³", 4: "⁴", 5: "⁵", 6: "⁶", 7: "⁷", 8: "⁸", 9: "⁹" };
const MINUS = "−";
const DECIMAL_COMMA = new Set(["de"]); // languages that write 0,5 for a half

/**
 * Figures with the decimal separator of the page's language: "0.5" reads "0,5" in German.
 * @param {string} text
 * @returns {string}
 */
export function localDecimal(text) {
  return DECIMAL_COMMA.has(language()) ? text.replaceAll(".", ",") : text;
}

/**
 * "⁻¹²" for -12.
 * @param {number | string} exponent
 * @returns {string}
 */
export function superscript(exponent) {
  return String(exponent)
    .split("")
    .map((c) => SUPERSCRIPT[c] ?? c)
    .join("");
}

/** @param {string} mantissa */
function stripZeros(mantissa) {
  return mantissa.includes(".") ? mantissa.replace(/0+$/, "").replace(/\.$/, "") : mantissa;
}

/**
 * A number with `digits` significant digits, as a person reads it: "0.0731", "−3.16421 × 10⁻⁹".
 * Powers of ten below 1e-4 and from 10^digits up; trailing zeros dropped; null and non-finite as "—".
 * @param {number | null | undefined} value
 * @param {number} [digits]
 * @returns {string}
 */
export function formatNumber(value, digits = 6) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "—";
  if (value === 0) return "0";
  const exp = value.toExponential(digits - 1);
  const [mantissa, exponent] = exp.split("e");
  const e = Number(exponent);
  if (e >= -4 && e < digits) return localDecimal(stripZeros(value.toPrecision(digits)).replace("-", MINUS));
  return localDecimal(`${stripZeros(mantissa)} × 10${superscript(e)}`.replace("-", MINUS));
}

/**
 * "10⁻³" for 0.001 (any exact power of ten); other values as formatNumber gives them with `digits` digits.
 * @param {number} value
 * @param {number} [digits]
 * @returns {string}
 */
export function formatPower(value, digits = 3) {
  if (!(value > 0) || !Number.isFinite(value)) return formatNumber(value, digits);
  const e = Math.round(Math.log10(value));
  if (Math.abs(value / 10 ** e - 1) > 1e-12) return formatNumber(value, digits);
  return `10${superscript(e)}`;
}

/**
 * A value and its unit: "0.0731 m"; "—" alone when there is no value.
 * @param {number | null | undefined} value
 * @param {string} [unit]
 * @param {number} [digits]
 * @returns {string}
 */
export function formatQuantity(value, unit, digits = 6) {
  const number = formatNumber(value, digits);
  return number === "—" || !unit ? number : `${number} ${unit}`;
}

/**
 * An integer count with thin grouping: "10 000".
 * @param {number | null | undefined} value
 * @returns {string}
 */
export function formatCount(value) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "—";
  return Math.round(value)
    .toString()
    .replace(/\B(?=(\d{3})+(?!\d))/g, " ");
}

/**
 * A tick label on a linear axis whose ticks are `step` apart.
 * @param {number} value
 * @param {number} step
 * @returns {string}
 */
export function formatTick(value, step) {
  if (Math.abs(value) < step * 1e-9) return "0";
  const magnitude = Math.max(Math.abs(value), Math.abs(step));
  if (magnitude >= 1e5 || magnitude < 1e-3) {
    const digits = Math.max(0, Math.min(6, Math.floor(Math.log10(magnitude)) - Math.floor(Math.log10(step))));
    const [mantissa, exponent] = value.toExponential(digits).split("e");
    return localDecimal(`${stripZeros(mantissa)}×10${superscript(Number(exponent))}`.replace("-", MINUS));
  }
  let decimals = 0;
  while (decimals < 9 && Math.abs(step * 10 ** decimals - Math.round(step * 10 ** decimals)) > 1e-6 * step * 10 ** decimals) decimals += 1;
  return localDecimal(value.toFixed(decimals).replace("-", MINUS));
}

/**
 * A clock reading with a resolution suited to the run's length.
 * @param {number} t
 * @param {number} duration
 * @returns {string}
 */
export function formatClock(t, duration) {
  const decimals = duration >= 1000 ? 0 : duration >= 100 ? 1 : duration >= 1 ? 2 : Math.min(6, 2 - Math.floor(Math.log10(duration)));
  return localDecimal(t.toFixed(decimals));
}
