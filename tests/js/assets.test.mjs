// The page's own files name no drag law, method kind or regime of their own: those come from the catalogue.

import assert from "node:assert/strict";
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";
import { test } from "node:test";
import { fileURLToPath } from "node:url";

const ROOT = fileURLToPath(new URL("../../app/", import.meta.url));
const files = (dir) =>
  readdirSync(join(ROOT, dir), { withFileTypes: true }).flatMap((entry) =>
    entry.isDirectory() ? files(join(dir, entry.name)) : [[join(dir, entry.name), readFileSync(join(ROOT, dir, entry.name), "utf8")]],
  );
const assets = [...files("static"), ...files("templates")];

test("no drag law of the registry is named in the page's files", () => {
  const named = assets.filter(([, text]) => /schiller/i.test(text)).map(([path]) => path);
  assert.deepEqual(named, []);
});

test("no table of labels or colours of methods, kinds or regimes in the scripts and the style sheet", () => {
  const patterns = [/KIND_LABELS/, /REGIME_LABELS/, /DRAG_LABELS/, /NONLINEAR_DRAG/, /--m-[a-z]/, /--regime-[a-z]/, /\.m-[a-z_0-9]+\s*\{/, /6\s*\*\s*Math\.PI/];
  const found = assets.flatMap(([path, text]) => patterns.filter((p) => p.test(text)).map((p) => `${path}: ${p}`));
  assert.deepEqual(found, []);
});

test("the page's scripts are importable without a document (no DOM access at import)", async () => {
  for (const [path] of assets.filter(([p]) => p.endsWith(".js") && !p.endsWith("main.js"))) await import(join(ROOT, path));
});
