"""Shared fixtures: apps built from explicit settings, and an httpx client talking to one in process."""

from __future__ import annotations

import collections
import shutil
from collections.abc import Callable, Iterator
from typing import Any

import httpx
import image
import pages
import pytest
from anyio.from_thread import start_blocking_portal
from fastapi import FastAPI

from app.main import create_app
from app.web.settings import Settings

# The suite sends hundreds of requests from one address; the rate limit has its own tests.
TEST_SETTINGS = {"rate_limit_per_minute": 0, "warm_up": False}
# Tests that need a tool beside Python or take seconds each; everything else is marked `quick` (the development subset).
HEAVY_MARKERS = frozenset({"browser", "fuzz", "nginx", "container", "dask", "slow"})
# The order in which pytest-xdist hands modules to its workers, by what their tests take, dearest first, so that the
# workers finish together; the quick modules after these, and the container's last (its image builds meanwhile).
SCHEDULE = ("fuzz", "browser", "dask", "slow", "nginx")
SCHEDULED_LAST = "container"


def _rank(marks: set[str]) -> int:
    if SCHEDULED_LAST in marks:
        return len(SCHEDULE) + 1
    return min((SCHEDULE.index(mark) for mark in marks if mark in SCHEDULE), default=len(SCHEDULE))


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark the quick tests, and say which tests share a worker under pytest-xdist (``--dist loadgroup``) and in what order.

    Each module stays on one worker, so that its module-scoped fixtures (a Dask cluster, a proxy, a fuzzed schema,
    Chromium) start once; modules are handed out dearest first (by their markers, then by their number of tests), each
    keeping its own order of tests. ``--no-loadscope-reorder`` (in ``pyproject.toml``) keeps pytest-xdist to this order.
    """
    ranks: dict[str, int] = {}
    sizes: collections.Counter[str] = collections.Counter(item.nodeid.split("::", 1)[0] for item in items)
    for item in items:
        marks = {mark.name for mark in item.iter_markers()}
        if not marks & HEAVY_MARKERS:
            item.add_marker(pytest.mark.quick)
        group = item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(group))
        ranks[group] = min(ranks.get(group, len(SCHEDULE) + 1), _rank(marks))
    items.sort(key=lambda item: (ranks[module := item.nodeid.split("::", 1)[0]], -sizes[module]))


def pytest_collection_finish(session: pytest.Session) -> None:
    """Start building the container image as soon as the tests that run it are collected (``tests/image.py``)."""
    if session.config.option.collectonly:
        return
    if shutil.which("podman") and any(item.get_closest_marker("container") for item in session.items):
        image.start()


def build_app(**overrides: Any) -> FastAPI:
    """A service built from the test settings with ``overrides`` on top."""
    return create_app(Settings.load(**(TEST_SETTINGS | overrides)))


class InProcessClient:
    """A synchronous face on ``httpx.AsyncClient`` over ``httpx.ASGITransport``."""

    def __init__(self, portal: Any, client: httpx.AsyncClient) -> None:
        self._portal = portal
        self._client = client

    def request(self, method: str, url: str, **kwargs: Any) -> httpx.Response:
        return self._portal.call(lambda: self._client.request(method, url, **kwargs))

    def get(self, url: str, **kwargs: Any) -> httpx.Response:
        return self.request("GET", url, **kwargs)

    def post(self, url: str, **kwargs: Any) -> httpx.Response:
        return self.request("POST", url, **kwargs)


def client_for(app: Any) -> Iterator[InProcessClient]:
    """An in-process client of ``app`` (any ASGI app) for the duration of a fixture."""
    with start_blocking_portal() as portal:
        async_client = httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://viscospring.test")
        yield InProcessClient(portal, async_client)
        portal.call(async_client.aclose)


@pytest.fixture(scope="session")
def service() -> FastAPI:
    """The service as the tests use it: rate limit off, no warm-up (kernels compile on first use)."""
    return build_app()


@pytest.fixture(scope="session")
def client(service: FastAPI) -> Iterator[InProcessClient]:
    yield from client_for(service)


@pytest.fixture(scope="session")
def make_app() -> Callable[..., FastAPI]:
    """Build another service with some settings changed."""
    return build_app


# ---------------------------------------------------------------- the browser tests' (see pages.py)


@pytest.fixture(scope="session")
def server() -> Iterator[str]:
    """The service under uvicorn on a free local port, shared by every browser test; its base URL."""
    yield from pages.serve()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """One headless Chromium for a module's tests (each test opens its own context).

    Not one for the whole run: Playwright's synchronous API keeps an event loop running in this thread while it is
    started, and a later module of the same worker may run its own (``asyncio.run``). A launch takes about a second.
    """
    yield from pages.launch()


@pytest.fixture
def open_page(browser: Any, server: str) -> Iterator[Callable[..., pages.Watched]]:
    """Open a page under the strict CSP; at the end, assert no console error, page error or CSP violation."""
    yield from pages.page_opener(browser, server)
