// Building DOM nodes: text goes in through textContent only, colours through the CSSOM (never a style attribute).

/**
 * A new element with an optional class and text.
 * @template {keyof HTMLElementTagNameMap} K
 * @param {K} tag
 * @param {string} [className]
 * @param {string} [text]
 * @returns {HTMLElementTagNameMap[K]}
 */
export function el(tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  return node;
}

/**
 * Give a node its colour: the style sheet draws swatches, glyphs and regime cells in var(--swatch).
 * @template {HTMLElement} E
 * @param {E} node
 * @param {string | null | undefined} colour
 * @returns {E}
 */
export function paint(node, colour) {
  if (colour) node.style.setProperty("--swatch", colour);
  return node;
}

/**
 * A decorative colour key (hidden from assistive technology): a line, dashed for a truth, or a glyph.
 * @param {string | null | undefined} colour
 * @param {string} [className]
 * @param {string} [text]
 */
export function swatch(colour, className = "", text) {
  const node = paint(el("span", `swatch${className ? ` ${className}` : ""}`, text), colour);
  node.setAttribute("aria-hidden", "true");
  return node;
}
