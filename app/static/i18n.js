// The page's language and its messages: the server writes the chosen language's message catalogue into the page as
// the JSON data block #messages ({language, messages}); `t(key, params)` reads a message and fills its {placeholders}.
// Without a document (the Node tests) the English catalogue of app/i18n/en.json is read instead.

const PLACEHOLDER = /\{([a-z_][a-z0-9_]*)\}/g;
/** The languages the page speaks, with their names in themselves (as the server's switch names them). */
export const LANGUAGES = ["en", "de"];
const DEFAULT_LANGUAGE = "en";

/** @type {{language: string, messages: Record<string, string>}} */
let state = { language: DEFAULT_LANGUAGE, messages: {} };

/**
 * @returns {any}
 */
function readBlock() {
  const node = globalThis.document?.getElementById?.("messages");
  return node ? JSON.parse(node.textContent) : null;
}

const block = readBlock();
if (block) state = { language: block.language ?? DEFAULT_LANGUAGE, messages: block.messages ?? {} };
else if (typeof globalThis.document === "undefined" && globalThis.process?.versions?.node) {
  // Node only: the page is checked against the DOM's types, not Node's, so the module is left untyped (any).
  const { readFileSync } = await import(/** @type {string} */ ("node:fs"));
  state.messages = JSON.parse(readFileSync(new URL("../i18n/en.json", import.meta.url), "utf8"));
}

/**
 * Use these messages (the tests' other language).
 * @param {string} language
 * @param {Record<string, string>} messages
 */
export function setMessages(language, messages) {
  state = { language, messages };
}

/**
 * The page's language: "en" or "de".
 * @returns {string}
 */
export function language() {
  return state.language;
}

/**
 * A message with its {placeholders} filled from `params`; an unknown key reads as itself, an unfilled placeholder stays.
 * @param {string} key
 * @param {Record<string, unknown>} [params]
 * @returns {string}
 */
export function t(key, params = {}) {
  const text = state.messages[key] ?? key;
  return text.replace(PLACEHOLDER, (whole, name) => (name in params ? String(params[name]) : whole));
}

/**
 * The language a browser with these preferred languages is given by the server (its Accept-Language), so that a share
 * link names `lang` only when the page is in another one.
 * @param {readonly string[]} [preferred]
 * @returns {string}
 */
export function browserLanguage(preferred = globalThis.navigator?.languages ?? []) {
  for (const tag of preferred) {
    const primary = String(tag).toLowerCase().split("-")[0];
    if (LANGUAGES.includes(primary)) return primary;
  }
  return DEFAULT_LANGUAGE;
}

/**
 * A share link's query with `lang` added when the page's language is not the one the browser would be given.
 * @param {string} query
 * @param {readonly string[]} [preferred]
 * @returns {string}
 */
export function withLanguage(query, preferred) {
  return language() === browserLanguage(preferred) ? query : `${query}${query ? "&" : ""}lang=${language()}`;
}

/**
 * A fluid's name in the page's language (its `fluid.<id>.name` message), else the service's own name.
 * @param {{id: string, name?: string} | null | undefined} fluid
 * @returns {string}
 */
export function fluidName(fluid) {
  if (!fluid) return "";
  const key = `fluid.${fluid.id}.name`;
  return key in state.messages ? state.messages[key] : (fluid.name ?? "");
}
