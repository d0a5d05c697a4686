"""``python -m bench.figures [--write]``: the benchmark figures quoted in the documentation, against their sources.

A quoted figure in ``docs/*.md`` is a span that names the file and the key it comes from::

    <span data-source="bench/results/rk4.json" data-key="rk4.speedup" data-format=".0f">118</span>

* ``data-source``: a JSON file written by a benchmark, relative to the repository's root;
* ``data-key``: the path to the value, keys joined by dots (a key that itself holds a dot is matched whole);
* ``data-reduce`` (optional): for a list of numbers, ``median``, ``mean``, ``min``, ``max`` or ``pNN`` (the sorted
  value at index ``min(n - 1, floor(NN/100 * n))``, as ``bench.load`` takes percentiles);
* ``data-over`` (optional): a second key in the same file; the value is divided by it (reduced the same way);
* ``data-scale`` (optional): a factor applied last (``1e3`` for seconds quoted in milliseconds);
* ``data-format``: a Python format spec (``.3g``, ``.0f``, ``.0%``, ``d`` for integers, ``s`` for text).

The span's text must be exactly ``format(value, spec)``. Without ``--write`` this lists every figure whose text
differs from its source and exits 1 if any does; with ``--write`` it rewrites those texts from their sources (after
the benchmarks are run again). ``tests/test_site.py`` makes the same check with these rules.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FIGURE = re.compile(r'<span\b(?P<attributes>[^>]*\bdata-source="[^"]*"[^>]*)>(?P<text>[^<]*)</span>')
ATTRIBUTE = re.compile(r'([\w-]+)="([^"]*)"')


def lookup(data: Any, key: str) -> Any:
    """The value at a dotted key path; at each level the longest run of parts that names a key is taken."""
    parts = key.split(".")
    while parts:
        for end in range(len(parts), 0, -1):
            name = ".".join(parts[:end])
            if isinstance(data, dict) and name in data:
                data, parts = data[name], parts[end:]
                break
        else:
            raise KeyError(key)
    return data


def reduce(value: Any, how: str | None) -> Any:
    """A figure's value: as it is, or a list of numbers reduced by ``how``; a list or an object needs a ``how``."""
    if how is None:
        if isinstance(value, list | dict):
            raise ValueError("a list or an object needs a data-reduce")
        return value
    numbers = sorted(float(v) for v in value)
    if how == "median":
        return statistics.median(numbers)
    if how == "mean":
        return statistics.fmean(numbers)
    if how in ("min", "max"):
        return numbers[0] if how == "min" else numbers[-1]
    if re.fullmatch(r"p\d{1,2}", how):
        return numbers[min(len(numbers) - 1, int(int(how[1:]) / 100 * len(numbers)))]
    raise ValueError(f"unknown data-reduce {how!r}")


def figure_text(attributes: dict[str, str], root: Path = ROOT) -> str:
    """What a figure's span must say: its source's value, reduced, divided, scaled and formatted."""
    data = json.loads((root / attributes["data-source"]).read_text(encoding="utf-8"))
    how = attributes.get("data-reduce")
    value = reduce(lookup(data, attributes["data-key"]), how)
    if "data-over" in attributes:
        value = value / reduce(lookup(data, attributes["data-over"]), how)
    if "data-scale" in attributes:
        value = value * float(attributes["data-scale"])
    spec = attributes["data-format"]
    if spec.endswith("d") and isinstance(value, float) and value.is_integer():
        value = int(value)
    return format(value, spec)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bench.figures", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--write", action="store_true", help="rewrite every quoted figure from its source")
    args = parser.parse_args(argv)
    stale = 0
    for page in sorted(DOCS.glob("*.md")):
        text = page.read_text(encoding="utf-8")

        def replace(match: re.Match[str], page: Path = page) -> str:
            nonlocal stale
            attributes = dict(ATTRIBUTE.findall(match["attributes"]))
            try:
                wanted = figure_text(attributes)
            except (OSError, KeyError, ValueError) as exc:
                stale += 1
                print(f"{page.relative_to(ROOT)}: {attributes.get('data-source')} {attributes.get('data-key')}: {exc!r}")
                return match[0]
            if wanted != match["text"]:
                stale += 1
                print(f"{page.relative_to(ROOT)}: {attributes['data-source']} {attributes['data-key']}: {match['text']!r} -> {wanted!r}")
            return match[0].replace(f">{match['text']}</span>", f">{wanted}</span>")

        updated = FIGURE.sub(replace, text)
        if args.write and updated != text:
            page.write_text(updated, encoding="utf-8")
    if args.write:
        print(f"{stale} figures rewritten")
        return 0
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
