"""What the browser tests share: the service on a free port, one Chromium, and pages under a strict CSP.

Every page is served with a strict Content-Security-Policy added to every response; a test's pages fail it
on a console error, an uncaught exception or a CSP violation. The fixtures are imported by the test modules
that drive a browser through the fixtures ``server``, ``browser`` and ``open_page`` of ``conftest.py``.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest

REPO = Path(__file__).resolve().parents[1]
CSP = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; connect-src 'self'"
LAUNCH_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
DESKTOP = {"width": 1280, "height": 900}
PHONE = {"width": 360, "height": 800}
START_TIMEOUT_S = 60.0
# How long an assertion on the page waits (Playwright's own default is 5 s): as long as an action may, since a run can
# be the first use of a kernel, which a fresh checkout compiles (numba's cache is empty) while the other worker is busy.
EXPECT_TIMEOUT_MS = 15_000
ACTION_TIMEOUT_MS = 15_000
RUN_TIMEOUT_MS = 60_000  # a run that compiles several kernels for the first time, on a loaded machine
# Records CSP violations before any page script runs.
CSP_PROBE = """
window.__cspViolations = [];
document.addEventListener("securitypolicyviolation", (e) => {
  window.__cspViolations.push(`${e.violatedDirective} ${e.blockedURI} ${e.sourceFile}:${e.lineNumber}`);
});
"""


def missing(reason: str) -> None:
    """Skip where no browser is available, but fail in CI, where a missing browser is a broken setup."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason} (CI=true: a browser test may not be skipped)")
    pytest.skip(reason)


def find_chromium() -> str | None:
    """CHROMIUM_PATH, else the system Chromium, else the first Chromium or Chrome on PATH."""
    explicit = os.environ.get("CHROMIUM_PATH")
    if explicit:
        return explicit if Path(explicit).exists() else None
    if Path("/usr/bin/chromium").exists():
        return "/usr/bin/chromium"
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


# ---------------------------------------------------------------- fixtures


# What a page's first load asks of the service, sent once before any test opens a page: the kernels load from
# numba's cache and CoolProp is imported here, not inside the first browser test's timeouts (warm-up is off).
PRIMING_PATHS = ("/", "/catalogue", "/fluids", "/fluids/water", "/simulate?max_points=10", "/simulate?fluid=water&max_points=10")
PRIMING_TIMEOUT_S = 120.0


def serve(env: dict[str, str] | None = None) -> Iterator[str]:
    """The service under uvicorn on a free local port, warm-up off and primed; its base URL (the ``server`` fixture)."""
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryFile() as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "uvicorn", "--factory", "app.main:create_app", "--host", "127.0.0.1", "--port", str(port)],
            cwd=REPO,
            env={**os.environ, "VISCOSPRING_RATE_LIMIT_PER_MINUTE": "0", "VISCOSPRING_WARM_UP": "false", **(env or {})},
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            deadline = time.monotonic() + START_TIMEOUT_S
            while True:
                if proc.poll() is not None:
                    log.seek(0)
                    pytest.fail(f"the service exited with {proc.returncode}:\n{log.read().decode(errors='replace')}")
                try:
                    if httpx.get(f"{base}/healthz", timeout=1.0).status_code == 200:
                        break
                except httpx.TransportError:
                    pass
                if time.monotonic() > deadline:
                    pytest.fail(f"the service did not answer /healthz within {START_TIMEOUT_S:g} s")
                time.sleep(0.1)
            for path in PRIMING_PATHS:
                assert httpx.get(f"{base}{path}", timeout=PRIMING_TIMEOUT_S).status_code == 200, path
            yield base
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)


def launch() -> Iterator[Any]:
    """One headless Chromium (the ``browser`` fixture)."""
    executable = find_chromium()
    if executable is None:
        missing("no Chromium found (set CHROMIUM_PATH or install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("Playwright for Python is not installed")
    from playwright.sync_api import expect

    expect.set_options(timeout=EXPECT_TIMEOUT_MS)
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=executable, args=LAUNCH_ARGS)
        yield chromium
        chromium.close()


# Ten frames (about 170 ms at 60 Hz) without a change: longer than a layout pass after a fetch lands.
STABLE_FRAMES = 10
POINT_JS = """
async ([selector, fx, fy, frames]) => {
  const el = document.querySelector(selector);
  const r0 = el.getBoundingClientRect();
  if (r0.top < 0 || r0.left < 0 || r0.bottom > innerHeight || r0.right > innerWidth) {
    el.scrollIntoView({ block: 'center', inline: 'nearest' });
  }
  let last = '';
  for (let same = 0; same < frames; ) {
    await new Promise((done) => requestAnimationFrame(done));
    const r = el.getBoundingClientRect();
    const key = [r.x, r.y, r.width, r.height].join();
    same = key === last ? same + 1 : 0;
    last = key;
  }
  const r = el.getBoundingClientRect();
  return [r.x + r.width * fx, r.y + r.height * fy];
}
"""


@dataclass
class Watched:
    """A page and everything that went wrong on it."""

    page: Any
    errors: list[str] = field(default_factory=list)

    def violations(self) -> list[str]:
        return list(self.page.evaluate("window.__cspViolations || []"))

    def point(self, selector: str, fx: float, fy: float) -> tuple[float, float]:
        """The viewport point at shares (fx, fy) of an element's box, once the box has stopped moving.

        An element not wholly in view is scrolled to the middle of the viewport; its box must then stay the same for
        STABLE_FRAMES animation frames, so that a late layout change (a fetched panel above it) cannot
        leave the pointer beside it.
        """
        x, y = self.page.evaluate(POINT_JS, [selector, fx, fy, STABLE_FRAMES])
        return float(x), float(y)

    def expected_error(self, text: str) -> None:
        """Take off the list a console error the test provoked on purpose (waiting for it to arrive)."""
        for _ in range(100):
            if any(text in e for e in self.errors):
                break
            self.page.wait_for_timeout(20)
        assert any(text in e for e in self.errors), f"expected a console error containing {text!r}"
        self.errors[:] = [e for e in self.errors if text not in e]

    def wait_run(self, run: int) -> None:
        """Wait until the page shows its `run`-th successful run."""
        from playwright.sync_api import expect

        expect(self.page.locator("#results")).to_have_attribute("data-run", str(run), timeout=RUN_TIMEOUT_MS)


def add_csp(route: Any) -> None:
    """Serve the page's own response with the strict CSP added.

    A request still in flight when its test closes the context has nobody waiting for it: Playwright
    then disposes the fetched response, and fulfilling it fails. That failure belongs to no test.
    """
    from playwright.sync_api import Error as PlaywrightError

    try:
        response = route.fetch()
        headers = dict(response.headers)
        headers["content-security-policy"] = CSP
        route.fulfill(response=response, headers=headers)
    except PlaywrightError as error:
        if "disposed" not in str(error) and not route.request.frame.page.is_closed():
            raise


def page_opener(browser: Any, server: str) -> Iterator[Callable[..., Watched]]:
    """Open a page under the strict CSP; at the end, assert no console error, page error or CSP violation."""
    contexts: list[Any] = []
    watched: list[Watched] = []

    def open_(
        path: str = "/", viewport: dict[str, int] | None = None, context: Any = None, color_scheme: str = "light", locale: str = "en-US"
    ) -> Watched:
        if context is None:
            context = browser.new_context(
                viewport=viewport or DESKTOP, accept_downloads=True, base_url=server, color_scheme=color_scheme, locale=locale
            )
            context.set_default_timeout(ACTION_TIMEOUT_MS)
            context.route("**/*", add_csp)
            context.add_init_script(CSP_PROBE)
            contexts.append(context)
        page = context.new_page()
        w = Watched(page)
        page.on("console", lambda msg: msg.type == "error" and w.errors.append(f"console: {msg.text}"))
        page.on("pageerror", lambda exc: w.errors.append(f"pageerror: {exc}"))
        response = page.goto(path)
        assert response is not None
        assert response.headers.get("content-security-policy") == CSP
        watched.append(w)
        return w

    yield open_
    try:
        for w in watched:
            if not w.page.is_closed():
                assert w.violations() == [], "CSP violations"
            assert w.errors == [], "errors in the browser"
    finally:
        for context in contexts:
            context.unroute_all(behavior="ignoreErrors")
            context.close()


def format_number(page: Any, value: float | None, digits: int = 6) -> str:
    """The page's own number formatting (its language's decimal mark included), applied to a value from the API."""
    return str(page.evaluate("async ([v, d]) => (await import('/static/format.js')).formatNumber(v, d)", [value, digits]))
