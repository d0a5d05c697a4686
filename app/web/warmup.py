"""Load (or compile) every kernel and exercise every route at start, so the first request is as fast as the hundredth.

Both lists derive from what the service has: the kernels from the drag-law and method registries,
the requests from the app's own OpenAPI document (each operation with its documented example).
"""

from __future__ import annotations

import asyncio
import time
from typing import Any

import numpy as np
import orjson
from starlette.types import ASGIApp, Message

from app import solver
from app.model.drag import DRAG_LAWS
from app.model.sphere import SphereOnSpring
from app.simulation.methods import EXACT, REFERENCE, method_names
from app.simulation.run import Numerics, simulate

WARMUP_DURATION_S = 0.05  # a few steps of every method: enough to load each kernel, too short to cost
WARMUP_TIME_STEP_S = 0.01
WARMUP_POINTS = 4
HTTP_METHODS = ("get", "post", "head")


def warm_kernels() -> float:
    """Run every method under every drag law (one law per set of compiled kernels) on a tiny problem; the seconds it took."""
    started = time.perf_counter()
    seen: set[str] = set()
    for law in DRAG_LAWS.values():
        if law.dynamics.key in seen:
            continue
        seen.add(law.dynamics.key)
        system = SphereOnSpring(0.5, 0.05, 10.0, 1.0, 1000.0, 0.1, drag_law=law)  # a glycerin-like fluid
        truth = EXACT if system.has_exact_solution else REFERENCE
        methods = (*(name for name in method_names() if name not in (EXACT, REFERENCE)), truth)
        simulate(system, Numerics(WARMUP_DURATION_S, WARMUP_TIME_STEP_S, methods, 1e-6, 1e-9, WARMUP_POINTS))
        if law.has_memory:  # no batch kernel carries auxiliary states
            continue
        params = np.array([system.acceleration_parameters] * 2)
        solver.integrate_fixed_batch(
            solver.RK4, system.dynamics, params, np.full(2, 0.1), np.zeros(2), WARMUP_DURATION_S, np.full(2, WARMUP_TIME_STEP_S), 1e6
        )
    return time.perf_counter() - started


def _resolve(schema: dict[str, Any], openapi: dict[str, Any]) -> dict[str, Any]:
    ref = schema.get("$ref", "")
    return openapi["components"]["schemas"][ref.rsplit("/", 1)[-1]] if ref else schema


def example_requests(openapi: dict[str, Any]) -> list[tuple[str, str, bytes]]:
    """``(method, path, body)`` for every operation of ``openapi``, filled from its documented examples."""
    requests = []
    for template, operations in openapi["paths"].items():
        for method, operation in operations.items():
            if method not in HTTP_METHODS:
                continue
            path = template
            for parameter in operation.get("parameters", []):
                if parameter["in"] == "path":
                    examples = parameter.get("examples") or parameter.get("schema", {}).get("examples") or ["x"]
                    path = path.replace("{" + parameter["name"] + "}", str(examples[0]))
            body = b""
            content = operation.get("requestBody", {}).get("content", {}).get("application/json")
            if content:
                examples = _resolve(content["schema"], openapi).get("examples") or [{}]
                body = orjson.dumps(examples[0])
            requests.append((method.upper(), path, body))
    return requests


def _scope(method: str, path: str) -> dict[str, Any]:
    return {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": method,
        "scheme": "http",
        "path": path,
        "raw_path": path.encode(),
        "query_string": b"",
        "root_path": "",
        "headers": [(b"host", b"warmup"), (b"content-type", b"application/json")],
        "client": ("127.0.0.1", 0),
        "server": ("127.0.0.1", 0),
    }


async def warm_routes(app: ASGIApp, openapi: dict[str, Any]) -> None:
    """Send each operation its example, and fetch the page, through the ASGI interface: the framework builds its lazy parts now."""
    for method, path, body in [*example_requests(openapi), ("GET", "/", b"")]:
        await app(_scope(method, path), _Receive(body), _discard)


class _Receive:
    """The request body once, then a client that stays (so the run is not cancelled as abandoned)."""

    def __init__(self, body: bytes) -> None:
        self.messages: list[Message] = [{"type": "http.request", "body": body, "more_body": False}]

    async def __call__(self) -> Message:
        if self.messages:
            return self.messages.pop()
        await asyncio.Event().wait()  # until the disconnect watcher is cancelled at the end of the run
        raise AssertionError("unreachable")


async def _discard(_: Message) -> None:
    """Drop the response."""
