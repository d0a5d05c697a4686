"""Hostile input, bounded work, security headers on every status, rate limit and the busy gate."""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any

import httpx
import pytest

from app.web.settings import Settings, SettingsError

from conftest import build_app

SECURITY_HEADERS = {
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "x-frame-options": "DENY",
}
STRICT_CSP = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; connect-src 'self'; base-uri 'none'"


def strict(text: str) -> Any:
    return json.loads(text, parse_constant=lambda token: pytest.fail(f"non-standard JSON token {token}"))


def assert_secure(response: httpx.Response) -> None:
    for name, value in SECURITY_HEADERS.items():
        assert response.headers.get(name) == value, name
    assert response.headers["content-security-policy"].startswith(STRICT_CSP)
    assert "frame-ancestors 'none'" in response.headers["content-security-policy"]
    assert "server" not in response.headers


def run(app: Any, requests: list[tuple[str, str, dict[str, Any]]], concurrently: bool = False) -> list[httpx.Response]:
    async def go() -> list[httpx.Response]:
        transport = httpx.ASGITransport(app=app, raise_app_exceptions=False)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as client:
            calls = [client.request(method, url, **kw) for method, url, kw in requests]
            if concurrently:
                return list(await asyncio.gather(*calls))
            return [await call for call in calls]

    return asyncio.run(go())


# --- hostile input: always a 4xx, valid JSON, naming the field --------------------------------------
HOSTILE_BODIES = [
    (b'{"mass_kg": NaN}', "mass_kg"),
    (b'{"mass_kg": Infinity}', "mass_kg"),
    (b'{"radius_m": -Infinity}', "radius_m"),
    (b'{"duration_s": 1e400}', "duration_s"),
    (b'{"max_points": 1' + b"0" * 5000 + b"}", None),
    (b'{"max_points": 100000000000000000000000}', "max_points"),
    (b"", None),
    (b"{", None),
    (b"[]", None),
    (b'"text"', None),
    (b'{"mass_kg": "heavy"}', "mass_kg"),
    (b'{"mass_kg": [1]}', "mass_kg"),
    (b'{"mass_kg": true}', "mass_kg"),
    (b'{"methods": "rk4"}', "methods"),
    (b'{"methods": ["rk4", "rk4"]}', "methods"),
    (b'{"methods": ["warp_drive"]}', "methods"),
    (b'{"methods": []}', "methods"),
    (b'{"unknown_field": 1}', "unknown_field"),
    (b'{"fluid": "water", "viscosity_pa_s": 1, "density_kg_m3": 1}', "viscosity_pa_s"),
    (b'{"fluid": {"id": "water"}}', "fluid"),
    (b'{"max_points": 1.5}', "max_points"),
    (b"\xff\xfe not utf-8", None),
]


@pytest.mark.parametrize(("body", "field"), HOSTILE_BODIES, ids=[repr(b[:30]) for b, _ in HOSTILE_BODIES])
def test_hostile_bodies_get_a_clear_4xx(client, body: bytes, field: str | None) -> None:
    """A body with a bad field names that field first in ``loc``; one that is not a JSON object is located at the body itself."""
    response = client.post("/simulate", content=body, headers={"content-type": "application/json"})
    assert response.status_code == 422, response.text[:300]
    assert response.headers["content-type"].startswith("application/json")
    detail = strict(response.text)["detail"]
    assert len(response.content) < 2_000
    if field is None:
        assert all(item["loc"][0] == "body" and all(isinstance(part, int) for part in item["loc"][1:]) for item in detail), detail
    else:
        assert detail[0]["loc"][:2] == ["body", field], detail
        assert detail[0]["msg"].startswith(field) or detail[0]["type"] == "extra_forbidden", detail


def test_hostile_queries(client) -> None:
    for query, field in [
        ("mass_kg=nan", "mass_kg"),
        ("mass_kg=1e400", "mass_kg"),
        ("max_points=99999999999999999999", "max_points"),
        ("methods=rk4&methods=rk4", "methods"),
        ("zzz=1", "zzz"),
        ("fluid=%00", "fluid"),
        ("mass_kg=", "mass_kg"),
    ]:
        response = client.get(f"/simulate?{query}")
        assert response.status_code == 422, (query, response.text[:200])
        assert field in json.dumps(strict(response.text)["detail"])


def test_bodies_over_64_kib_are_413_with_or_without_a_length(client) -> None:
    big = b'{"mass_kg": 0.5, "pad": "' + b"x" * 70_000 + b'"}'
    assert client.post("/simulate", content=big, headers={"content-type": "application/json"}).status_code == 413

    async def chunks():
        for _ in range(80):
            yield b"x" * 1024

    response = client.post("/simulate", content=chunks(), headers={"content-type": "application/json"})
    assert response.status_code == 413
    assert "transfer-encoding" in response.request.headers
    assert "64" in strict(response.text)["detail"] or "65536" in strict(response.text)["detail"]


# --- headers on every status ---------------------------------------------------------------------------
def test_security_headers_on_every_status() -> None:
    app = build_app(rate_limit_per_minute=60, max_running=1, max_waiting_cpu_s=0)

    @app.get("/boom", include_in_schema=False)
    def boom() -> None:
        raise RuntimeError("forced failure")

    responses = run(
        app,
        [
            ("GET", "/healthz", {}),
            ("GET", "/fluids/lava", {}),
            ("POST", "/simulate", {"content": b"x" * 70_000}),
            ("GET", "/simulate?mass_kg=-1", {}),
            ("GET", "/boom", {}),
        ],
    )
    assert [r.status_code for r in responses] == [200, 404, 413, 422, 500]
    for response in responses:
        assert_secure(response)
    docs = run(app, [("GET", "/docs", {})])[0]
    assert docs.status_code == 200
    assert "'unsafe-inline'" not in docs.headers["content-security-policy"].split("style-src")[0]
    limited = run(app, [("GET", "/fluids", {})] * 12)
    assert limited[-1].status_code == 429
    assert int(limited[-1].headers["retry-after"]) >= 1
    assert_secure(limited[-1])


def test_busy_service_answers_503_at_once_and_stays_responsive() -> None:
    app = build_app(max_running=1, max_waiting_cpu_s=0)
    slow = ("GET", "/simulate?methods=radau,bdf&rtol=1e-7&atol=1e-10&duration_s=10&max_points=10", {})
    responses = run(app, [slow, slow, slow, ("GET", "/healthz", {})], concurrently=True)
    codes = [r.status_code for r in responses]
    assert codes.count(503) >= 1
    assert codes[-1] == 200
    busy = next(r for r in responses if r.status_code == 503)
    assert int(busy.headers["retry-after"]) >= 1
    assert "try again" in strict(busy.text)["detail"]
    assert_secure(busy)


def test_cors_is_off_unless_configured() -> None:
    plain = build_app()
    response = run(plain, [("GET", "/fluids", {"headers": {"origin": "https://example.org"}})])[0]
    assert "access-control-allow-origin" not in response.headers
    allowed = build_app(cors_origins=("https://example.org",))
    response = run(allowed, [("GET", "/fluids", {"headers": {"origin": "https://example.org"}})])[0]
    assert response.headers["access-control-allow-origin"] == "https://example.org"


@pytest.mark.parametrize(
    ("env", "words"),
    [
        ({"VISCOSPRING_MAX_RUNNING": "0"}, "MAX_RUNNING must be between 1"),
        ({"VISCOSPRING_CORS_ORIGINS": "example.org"}, "CORS_ORIGINS"),
        ({"VISCOSPRING_RATE_LIMIT_PER_MINUTE": "lots"}, "whole number"),
    ],
)
def test_bad_settings_are_refused(monkeypatch, env: dict[str, str], words: str) -> None:
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    with pytest.raises(SettingsError, match=words):
        Settings.load()


@pytest.mark.filterwarnings("ignore:lsoda:UserWarning")  # LSODA says why it gives up; the response says it too
def test_an_adaptive_solver_failure_is_reported_not_a_500(client) -> None:
    body = {
        "mass_kg": 1e-6,
        "radius_m": 1.0,
        "spring_constant_n_per_m": 1e-4,
        "fluid": "custom",
        "viscosity_pa_s": 1e6,
        "density_kg_m3": 0.0,
        "orientation": "vertical",
        "duration_s": 1.0,
        "methods": ["lsoda", "radau"],
        "max_points": 10,
    }
    response = client.post("/simulate", json=body)
    assert response.status_code == 200, response.text[:300]
    result = strict(response.text)
    assert result["results"]["lsoda"]["diverged"], "LSODA no longer fails here: find another case where an integrator gives up"
    assert result["results"]["lsoda"]["final"]["x_m"] is None
    assert any(w.startswith("lsoda failed") for w in result["warnings"])
    assert result["results"]["radau"]["final"]["x_m"] is not None


# --- bounded error bodies and slow bodies --------------------------------------------------------------------
@pytest.mark.parametrize(
    ("method", "path", "kwargs"),
    [
        ("POST", "/compare-fluids", {"json": {"fluids": [f"not_a_fluid_{'x' * 40}_{i}" for i in range(1000)]}}),
        ("POST", "/compare-fluids", {"json": {"fluids": ["y" * 60_000]}}),
        ("GET", "/simulate?" + "&".join(f"unknown_{i}=1" for i in range(4000)), {}),
        ("GET", "/simulate?" + "k" * 65_000 + "=1", {}),
        ("POST", "/simulate", {"json": {f"field_{i}": i for i in range(3000)}}),
    ],
    ids=["1000-bad-fluids", "one-huge-fluid", "4000-unknown-keys", "one-huge-key", "3000-unknown-fields"],
)
def test_error_bodies_stay_small(client, method: str, path: str, kwargs: dict[str, Any]) -> None:
    response = client.request(method, path, **kwargs)
    assert response.status_code in (413, 422), response.text[:200]
    assert len(response.content) < 16_384
    text = response.text
    for echoed in ("x" * 60, "y" * 100, "k" * 100):  # the request's own values are never echoed
        assert echoed not in text
    detail = strict(text)["detail"]
    assert isinstance(detail, str) or len(detail) <= 21  # at most 20 items and a note that there were more


def test_a_body_that_does_not_arrive_in_time_gets_408() -> None:
    app = build_app(request_timeout_s=0.2)
    sent: list[dict[str, Any]] = []

    async def receive() -> dict[str, Any]:
        await asyncio.sleep(10)  # a client that sent its headers and then nothing
        return {"type": "http.disconnect"}

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "POST",
        "scheme": "http",
        "path": "/simulate",
        "raw_path": b"/simulate",
        "query_string": b"",
        "root_path": "",
        "headers": [(b"host", b"t"), (b"content-type", b"application/json"), (b"content-length", b"100")],
        "client": ("10.0.0.3", 1),
        "server": ("t", 80),
    }
    started = time.monotonic()
    asyncio.run(app(scope, receive, send))
    assert time.monotonic() - started < 2.0
    start = next(m for m in sent if m["type"] == "http.response.start")
    assert start["status"] == 408


def test_text_answers_are_compressed_and_the_page_is_revalidated(client) -> None:
    """The page, its assets and large JSON answers come gzipped to a client that asks; the page and the assets carry
    Cache-Control: no-cache, so a browser keeps them and asks again with their ETag (answered 304, no body)."""
    page = client.get("/", headers={"accept-encoding": "gzip"})
    assert page.headers["content-encoding"] == "gzip"
    assert page.headers["cache-control"] == "no-cache"
    assert "accept-encoding" in page.headers["vary"].lower()
    asset = client.get("/static/main.js", headers={"accept-encoding": "gzip"})
    assert asset.headers["cache-control"] == "no-cache"
    assert client.get("/static/main.js", headers={"if-none-match": asset.headers["etag"]}).status_code == 304
    run = client.get("/simulate", headers={"accept-encoding": "gzip"})
    assert run.headers["content-encoding"] == "gzip"
    assert "cache-control" not in run.headers  # an answer is not the page's to cache: the service's own cache keeps it
    assert "content-encoding" not in client.get("/healthz", headers={"accept-encoding": "gzip"}).headers  # too small to gain


# Found by the fuzzing: RK4 diverges at its first step in a very viscous custom fluid, so its arrays are NaN (null in
# the JSON) beside the other methods' finite ones. orjson 3.12.0 to 3.13.0 overran its output buffer on this answer
# ("realloc(): invalid next size") and aborted the whole process, so it runs in a process of its own here.
DIVERGED_RUN = {
    "initial_velocity_m_per_s": 1.412, "fluid": "custom", "viscosity_pa_s": 25000.0, "density_kg_m3": 20.0,
    "time_step_s": 0.01, "methods": ["rk4", "rk45", "exact"], "atol": 0.05, "max_points": 1024,
}  # fmt: skip
DIVERGED_SCRIPT = """
import json, sys
sys.path.insert(0, "tests")
from conftest import build_app, client_for
for client in client_for(build_app()):
    response = client.post("/simulate", json=json.loads(sys.argv[1]))
    print(json.dumps({"status": response.status_code, "body": json.loads(response.content)}))
"""


def test_an_answer_with_a_diverged_method_is_encoded_without_harm() -> None:
    import subprocess
    import sys
    from pathlib import Path

    done = subprocess.run(
        [sys.executable, "-c", DIVERGED_SCRIPT, json.dumps(DIVERGED_RUN)],
        cwd=Path(__file__).resolve().parents[1], capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    answer = json.loads(done.stdout.splitlines()[-1])
    assert answer["status"] == 200
    rk4 = answer["body"]["results"]["rk4"]
    assert rk4["x_m"][0] == pytest.approx(0.1)
    assert all(x is None for x in rk4["x_m"][1:])  # null from the divergence on
    assert all(x is not None for x in answer["body"]["results"]["exact"]["x_m"])
