"""Admission by cost: a client's CPU share, a queue bounded by waiting work, early refusals, shutdown, abandoned work."""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any

import httpx
import pytest

from app.web.admission import Admission, TokenBuckets, client_key

from conftest import build_app

SLOW = "/simulate?methods=radau,bdf&rtol=1e-7&atol=1e-10&duration_s=10&max_points=10"  # about 0.2 s of CPU, well under the budget


def _client(app: Any, address: str = "10.0.0.1") -> httpx.AsyncClient:
    return httpx.AsyncClient(
        transport=httpx.ASGITransport(app=app, client=(address, 4000), raise_app_exceptions=False), base_url="http://t"
    )


def test_a_client_that_uses_up_its_share_gets_429_and_others_do_not() -> None:
    app = build_app(client_share=0.01, client_burst_s=1.0)  # 2 % of 2 workers: 20 ms of CPU a second, 20 ms of burst

    async def go() -> tuple[list[httpx.Response], httpx.Response]:
        async with _client(app, "10.0.0.1") as greedy, _client(app, "10.0.0.2") as other:
            mine = [await greedy.get(f"/simulate?max_points={10 + i}") for i in range(30)]  # distinct: none from the cache
            return mine, await other.get("/simulate?max_points=10")

    mine, theirs = asyncio.run(go())
    codes = [r.status_code for r in mine]
    assert codes[0] == 200
    assert 429 in codes
    refused = next(r for r in mine if r.status_code == 429)
    assert int(refused.headers["retry-after"]) >= 1
    assert "share" in refused.json()["detail"]
    assert theirs.status_code == 200
    assert float(theirs.headers["x-estimated-cpu-seconds"]) > 0


def test_the_queue_is_bounded_by_waiting_work_and_says_when_to_come_back() -> None:
    app = build_app(max_running=1, max_waiting_cpu_s=0.0)

    async def go() -> list[httpx.Response]:
        async with _client(app) as client:
            return list(await asyncio.gather(*(client.get(SLOW) for _ in range(4)), client.get("/healthz")))

    responses = asyncio.run(go())
    codes = [r.status_code for r in responses]
    assert codes[-1] == 200  # liveness answers while the workers are busy
    assert codes[:-1].count(200) >= 2  # one running, one waiting (an empty queue always takes one)
    assert 503 in codes
    busy = next(r for r in responses if r.status_code == 503)
    assert int(busy.headers["retry-after"]) >= 1


def test_a_full_queue_refuses_before_reading_the_body() -> None:
    app = build_app(max_running=1, max_waiting_cpu_s=0.0)
    admission = app.state.compute.admission
    for lane in (admission.main, admission.express):  # as if both lanes held waiting work
        lane.waiting, lane.waiting_cpu_s = 1, 1.0
    not_json = b"{" * 60_000  # would be a 422 if it were parsed

    async def go() -> httpx.Response:
        async with _client(app) as client:
            return await client.post("/simulate", content=not_json, headers={"content-type": "application/json"})

    started = time.perf_counter()
    response = asyncio.run(go())
    assert response.status_code == 503, response.text[:200]
    assert "retry-after" in response.headers
    assert time.perf_counter() - started < 1.0


def test_closing_refuses_the_waiting_and_lets_the_running_finish() -> None:
    app = build_app(max_running=1, max_waiting_cpu_s=10.0)
    admission = app.state.compute.admission

    async def go() -> list[httpx.Response]:
        async with _client(app) as client:
            tasks = [asyncio.ensure_future(client.get(SLOW)) for _ in range(3)]
            while admission.running == 0 or admission.waiting < 2:
                await asyncio.sleep(0.005)
            admission.close()
            after = await client.get(SLOW)
            return [*(await asyncio.gather(*tasks)), after]

    responses = asyncio.run(go())
    codes = [r.status_code for r in responses]
    assert codes == [200, 503, 503, 503], codes
    assert all("retry-after" in r.headers for r in responses[1:])
    assert "shutting down" in responses[-1].json()["detail"]


def test_work_stops_when_the_client_goes_away() -> None:
    """The ASGI server says ``http.disconnect``; the compiled loop sees the flag and stops long before it would end."""
    app = build_app(cpu_budget_s=20.0)
    query = b"methods=rk4&duration_s=10000&time_step_s=5e-5&max_points=10"  # 2e8 rk4 steps: about 5 s of CPU
    sent: list[dict[str, Any]] = []
    body_sent = False

    async def receive() -> dict[str, Any]:
        nonlocal body_sent
        if not body_sent:
            body_sent = True
            return {"type": "http.request", "body": b"", "more_body": False}
        await asyncio.sleep(0.3)
        return {"type": "http.disconnect"}

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "GET",
        "scheme": "http",
        "path": "/simulate",
        "raw_path": b"/simulate",
        "query_string": query,
        "root_path": "",
        "headers": [(b"host", b"t")],
        "client": ("10.0.0.9", 1),
        "server": ("t", 80),
    }
    started = time.process_time()
    asyncio.run(app(scope, receive, send))
    cpu = time.process_time() - started
    assert cpu < 2.0, f"{cpu:.2f} s of CPU: the run did not stop"
    start = next(m for m in sent if m["type"] == "http.response.start")
    assert start["status"] == 503
    assert app.state.compute.admission.running == 0


def test_ipv6_clients_are_keyed_by_their_64_and_ipv4_by_address() -> None:
    key = client_key({"client": ("2001:db8:1:2:aaaa::1", 1)})
    assert key == client_key({"client": ("2001:db8:1:2:ffff::9", 1)}) == "2001:db8:1:2::/64"
    assert client_key({"client": ("2001:db8:1:3::1", 1)}) != key
    assert client_key({"client": ("192.0.2.7", 1)}) == "192.0.2.7"
    assert client_key({"client": ("::ffff:192.0.2.7", 1)}) == "192.0.2.7"


def test_forwarded_for_counts_only_from_a_trusted_proxy() -> None:
    def forged(app: Any) -> list[int]:
        async def go() -> list[int]:
            async with _client(app, "127.0.0.1") as client:
                codes = []
                for i in range(30):
                    response = await client.get("/fluids/water", headers={"x-forwarded-for": f"198.51.100.{i}"})
                    codes.append(response.status_code)
                return codes

        return asyncio.run(go())

    untrusting = build_app(rate_limit_per_minute=60)  # a burst of 10 requests
    assert forged(untrusting).count(429) >= 15  # the forged addresses are ignored: one client, one bucket
    trusting = build_app(rate_limit_per_minute=60, trusted_proxies=("127.0.0.1",))
    assert 429 not in forged(trusting)  # behind a trusted proxy each forwarded address has its own bucket


def test_token_buckets_refill_at_their_rate() -> None:
    buckets = TokenBuckets(rate=2.0, burst=1.0)
    assert buckets.take("a", 1.0, now=0.0) == 0.0
    assert buckets.take("a", 1.0, now=0.0) == pytest.approx(0.001)  # empty: wait for the first token
    assert buckets.take("a", 1.0, now=0.25) == 0.0  # half a token: enough to run, into debt
    assert buckets.take("a", 1.0, now=0.25) == pytest.approx(0.25 + 0.001)  # the debt of half a token takes 0.25 s


def test_retry_after_grows_with_the_waiting_work() -> None:
    admission = Admission(workers=2, max_waiting_cpu_s=2.0, client_share=0.5, client_burst_s=10.0)
    admission.main.waiting, admission.main.waiting_cpu_s = 10, 20.0
    waits = {admission.busy_error().retry_after_s for _ in range(50)}
    assert min(waits) >= 10  # 20 s of work on 2 workers
    assert len(waits) > 1  # jittered


def test_readiness_metrics_and_request_ids() -> None:
    app = build_app()

    async def go() -> dict[str, httpx.Response]:
        async with _client(app) as client:
            before = await client.get("/readyz")
            async with app.router.lifespan_context(app):
                ready = await client.get("/readyz")
                await client.get("/simulate?mass_kg=-1")
                mine = await client.get("/healthz", headers={"x-request-id": "lab-42"})
                hostile = await client.get("/healthz", headers={"x-request-id": "<script>" * 20})
                metrics = await client.get("/metrics")
            return {"before": before, "ready": ready, "mine": mine, "hostile": hostile, "metrics": metrics}

    r = asyncio.run(go())
    assert r["before"].status_code == 503
    assert r["ready"].status_code == 200
    assert json.loads(r["ready"].text)["ready"] is True
    assert r["mine"].headers["x-request-id"] == "lab-42"
    assert len(r["hostile"].headers["x-request-id"]) == 32
    text = r["metrics"].text
    assert 'viscospring_requests_total{route="/healthz",status="200"}' in text
    assert 'viscospring_refusals_total{reason="invalid"} 1.0' in text
    assert "viscospring_queue_waiting_cpu_seconds" in text


def test_a_repeated_run_is_answered_from_the_cache_with_the_same_bytes() -> None:
    app = build_app()

    async def go() -> list[httpx.Response]:
        async with _client(app) as client:
            first = await client.get("/simulate?fluid=glycerin&max_points=50")
            same = await client.post("/simulate", json={"fluid": "glycerin", "max_points": 50, "mass_kg": 0.5})
            other = await client.get("/simulate?fluid=glycerin&max_points=51")
            csv = await client.get("/simulate?fluid=glycerin&max_points=50", headers={"accept": "text/csv"})
            return [first, same, other, csv]

    first, same, other, csv = asyncio.run(go())
    assert first.headers["x-cache"] == "miss"
    assert same.headers["x-cache"] == "hit"  # the same fields by POST, defaults spelled out: one entry
    assert same.content == first.content
    assert same.headers["x-estimated-cpu-seconds"] == first.headers["x-estimated-cpu-seconds"]
    assert other.headers["x-cache"] == "miss"
    assert csv.headers["x-cache"] == "miss"
    assert csv.headers["content-type"].startswith("text/csv")


def test_the_cache_stays_within_its_size() -> None:
    from app.web.cache import CachedAnswer, ResponseCache

    cache = ResponseCache(max_bytes=100, max_entry_bytes=60)
    for i in range(10):
        cache.put(bytes([i]), CachedAnswer(b"x" * 40, "application/json", ()))
    cache.put(b"big", CachedAnswer(b"x" * 61, "application/json", ()))
    assert cache.size <= 100
    assert cache.get(b"big") is None
    assert cache.get(bytes([9])) is not None
    assert cache.get(bytes([0])) is None


def test_a_cheap_job_runs_in_the_event_loop_and_a_dear_one_in_a_worker_thread() -> None:
    import threading

    from app.web.admission import INLINE_MAX_COST_S

    admission = Admission(workers=1, max_waiting_cpu_s=10.0, client_share=1.0, client_burst_s=100.0)

    def where(_cancel: Any) -> int:
        return threading.get_ident()

    async def go() -> tuple[int, int, int]:
        cheap = await admission.run(where, INLINE_MAX_COST_S / 2, "a")
        dear = await admission.run(where, INLINE_MAX_COST_S * 10, "a")
        return threading.get_ident(), cheap, dear

    loop_thread, cheap, dear = asyncio.run(go())
    assert cheap == loop_thread
    assert dear != loop_thread
    assert admission.running == 0


def test_a_queue_full_of_dear_work_still_lets_cheap_work_through() -> None:
    """Dear runs fill the main lane; a cheap run takes the express lane, a dear one is refused (503) after pricing."""
    app = build_app(max_running=1, max_waiting_cpu_s=0.0)
    admission = app.state.compute.admission

    async def go() -> tuple[httpx.Response, httpx.Response, list[httpx.Response]]:
        async with _client(app, "10.0.0.5") as dear, _client(app, "10.0.0.6") as cheap:
            tasks = [asyncio.ensure_future(dear.get(f"{SLOW}&initial_position_m={0.1 + 0.01 * i}")) for i in range(2)]
            while admission.running == 0 or admission.main.waiting < 1:
                await asyncio.sleep(0.005)
            assert not admission.full()  # the guard lets requests through to be priced
            quick = await cheap.get("/simulate?max_points=10")
            refused = await dear.get(f"{SLOW}&initial_position_m=0.3")
            return quick, refused, list(await asyncio.gather(*tasks))

    quick, refused, first = asyncio.run(go())
    assert quick.status_code == 200, quick.text[:200]
    assert refused.status_code == 503
    assert [r.status_code for r in first] == [200, 200]


def test_every_warm_up_request_is_answered_in_full() -> None:
    """The warm-up's client stays connected after its body, so no example is cancelled as abandoned."""
    app = build_app(warm_up=True)

    async def go() -> str:
        async with app.router.lifespan_context(app), _client(app) as client:
            return (await client.get("/metrics")).text

    counts = [line for line in asyncio.run(go()).splitlines() if line.startswith("viscospring_requests_total")]
    warmed = [line for line in counts if "/readyz" not in line and "/metrics" not in line]
    assert any('route="/convergence"' in line for line in warmed)
    assert all('status="200"' in line for line in warmed), warmed


def test_the_warm_up_client_does_not_disconnect() -> None:
    from app.web.warmup import _Receive

    async def go() -> tuple[dict[str, Any], bool]:
        receive = _Receive(b"{}")
        first = await receive()
        try:
            await asyncio.wait_for(receive(), 0.05)
        except TimeoutError:
            return first, True
        return first, False

    first, waited = asyncio.run(go())
    assert first == {"type": "http.request", "body": b"{}", "more_body": False}
    assert waited
