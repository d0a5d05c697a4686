"""The documentation site: it builds under ``--strict``, its quoted benchmark figures equal their sources, its links resolve.

A quoted figure is ``<span data-source="bench/results/X.json" data-key="a.b" data-format=".3g">text</span>`` with
optional ``data-reduce``, ``data-over`` and ``data-scale`` (docs/development.md, "Quoted figures"; ``python -m
bench.figures --write`` rewrites the texts after the benchmarks are run again, by the rules this file checks with).
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

import pytest

from bench import figures

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))
README_MAX_LINES = 250
BUILD_TIMEOUT_S = 120
KNOWN_ATTRIBUTES = {"data-source", "data-key", "data-format", "data-reduce", "data-over", "data-scale"}
# Markdown links and images, [text](target) and ![alt](target), outside code; and <img src> / <a href> in raw HTML.
LINK = re.compile(r"!?\[[^\]]*\]\((?P<target><[^>]*>|[^)\s]+)(?:\s+\"[^\"]*\")?\)")
HTML_LINK = re.compile(r"""<(?:a|img)\b[^>]*\b(?:href|src)=["'](?P<target>[^"']+)["']""")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.MULTILINE | re.DOTALL)
CODE_SPAN = re.compile(r"`[^`\n]*`")
# A script, stylesheet, font or image fetched from elsewhere (links to other sites are fine: they are not loaded).
ELSEWHERE = r"""["']?(?:https?:)?//"""
EXTERNAL_ASSET = re.compile(rf"<(?:script|img|iframe)\b[^>]*\bsrc={ELSEWHERE}|<link\b[^>]*\bhref={ELSEWHERE}|@import\s+url\({ELSEWHERE}")


def _mkdocs() -> None:
    if importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("material") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("mkdocs-material is not installed (CI=true: the documentation build may not be skipped)")
        pytest.skip("mkdocs-material is not installed")


def test_the_site_builds_strictly(tmp_path: Path) -> None:
    _mkdocs()
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},  # no notice about the theme's successor in the output
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=BUILD_TIMEOUT_S,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "site" / "index.html").is_file()
    for page in (tmp_path / "site").glob("*.html"):
        html = page.read_text(encoding="utf-8")
        assert not EXTERNAL_ASSET.search(html), f"{page.name} loads {EXTERNAL_ASSET.search(html)[0]}: the site must read offline"


# --- quoted figures ----------------------------------------------------------------------------------------


def _expected(attributes: dict[str, str]) -> str:
    """What the span must say, by ``bench.figures`` (the same rules ``--write`` applies)."""
    source = ROOT / attributes["data-source"]
    assert source.is_file(), f"{attributes['data-source']} does not exist: run the benchmark that writes it"
    value = figures.lookup(json.loads(source.read_text(encoding="utf-8")), attributes["data-key"])
    assert "data-reduce" in attributes or not isinstance(value, list | dict), "a list or an object needs a data-reduce"
    return figures.figure_text(attributes, ROOT)


def _figures() -> list[Any]:
    found = []
    for page in PAGES:
        for match in figures.FIGURE.finditer(page.read_text(encoding="utf-8")):
            attributes = dict(figures.ATTRIBUTE.findall(match["attributes"]))
            found.append(pytest.param(page.name, attributes, match["text"], id=f"{page.name}:{attributes.get('data-key')}"))
    return found


def test_benchmark_figures_are_quoted_on_the_speed_page() -> None:
    assert any(figure.values[0] == "speed.md" for figure in _figures())


@pytest.mark.parametrize(("page", "attributes", "text"), _figures())
def test_every_quoted_figure_equals_its_source(page: str, attributes: dict[str, str], text: str) -> None:
    assert set(attributes) <= KNOWN_ATTRIBUTES, f"{page}: unknown attributes {set(attributes) - KNOWN_ATTRIBUTES}"
    assert {"data-source", "data-key", "data-format"} <= set(attributes), f"{page}: {attributes}"
    assert attributes["data-source"].startswith("bench/results/"), f"{page}: figures come from the benchmarks' files"
    assert text == _expected(attributes), f"{page}: {attributes['data-source']} {attributes['data-key']}"


# --- the README and the links ------------------------------------------------------------------------------


def test_the_readme_is_short() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines; the rest belongs in docs/"


def _relative_links(path: Path) -> list[str]:
    text = CODE_SPAN.sub("", FENCE.sub("", path.read_text(encoding="utf-8")))
    targets = [m["target"].strip("<>") for m in LINK.finditer(text)] + [m["target"] for m in HTML_LINK.finditer(text)]
    return [t for t in targets if not urlsplit(t).scheme and not t.startswith(("#", "/", "mailto:"))]


@pytest.mark.parametrize("path", [ROOT / "README.md", *PAGES], ids=lambda path: path.name)
def test_every_relative_link_points_to_a_file(path: Path) -> None:
    for target in _relative_links(path):
        file = unquote(urlsplit(target).path)
        assert (path.parent / file).is_file(), f"{path.relative_to(ROOT)} links to {target}, which does not exist"


def test_the_readme_links_into_the_docs() -> None:
    assert any(target.startswith("docs/") and target.endswith(".md") for target in _relative_links(ROOT / "README.md"))
