// Talking to the service: the run's URL, JSON requests, and a 422's refusals by field.

import { t } from "./i18n.js";

/**
 * Query fields the page asks of /simulate beyond the form's own: the energy split of every method.
 * They go into the request only, never into the share link.
 */
export const SIMULATE_EXTRAS = [["energy_terms", "true"]];

/**
 * The /simulate URL of a run of the form's query (its share state), with the extras the page plots.
 * @param {string} query
 * @param {string[][]} [extras] [name, value] pairs
 * @returns {string}
 */
export function simulateUrl(query, extras = SIMULATE_EXTRAS) {
  const tail = extras.map(([k, v]) => `${k}=${encodeURIComponent(v)}`).join("&");
  return `/simulate?${[query, tail].filter(Boolean).join("&")}`;
}

/**
 * Parse a response text as JSON, or null when it is not JSON.
 * @param {string} text
 * @returns {any}
 */
export function parseJson(text) {
  try {
    return JSON.parse(text);
  } catch {
    return null;
  }
}

/**
 * An answer as the page reads it: data is the parsed JSON (null when the answer is not JSON), text the body as sent.
 * @typedef {{status: number, ok: boolean, data: any, text: string}} JsonAnswer
 */

/**
 * GET a URL as JSON: {status, ok, data, text}; data is null when the answer is not JSON.
 * @param {string | URL} url
 * @param {AbortSignal} [signal]
 * @returns {Promise<JsonAnswer>}
 */
export async function getJson(url, signal) {
  const response = await fetch(url, { headers: { Accept: "application/json" }, signal });
  const text = await response.text();
  return { status: response.status, ok: response.ok, data: parseJson(text), text };
}

/**
 * POST a JSON body: {status, ok, data, text}; data is null when the answer is not JSON.
 * @param {string} url
 * @param {unknown} body
 * @param {AbortSignal} [signal]
 * @returns {Promise<JsonAnswer>}
 */
export async function postJson(url, body, signal) {
  const response = await fetch(url, {
    method: "POST",
    headers: { "Content-Type": "application/json", Accept: "application/json" },
    body: JSON.stringify(body),
    signal,
  });
  const text = await response.text();
  return { status: response.status, ok: response.ok, data: parseJson(text), text };
}

/**
 * A 422 body ({"detail": [{"loc": ["query" | "body", field], "msg"}]}, or a plain detail) as [[field, message]]:
 * the field when `isField(field)` says the form shows it, else "form".
 * @param {any} body
 * @param {(field: string) => boolean} [isField]
 * @returns {[string, string][]}
 */
export function refusals(body, isField = () => false) {
  const detail = body?.detail;
  const items = Array.isArray(detail) ? detail : [{ loc: [], msg: String(detail ?? t("js.api.refused")) }];
  return items.map((item) => {
    const loc = item.loc ?? [];
    const field = loc[0] === "query" || loc[0] === "body" ? loc[1] : loc[0];
    return [typeof field === "string" && isField(field) ? field : "form", String(item.msg)];
  });
}
