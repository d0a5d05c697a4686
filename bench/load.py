"""``python -m bench.load [--seconds 20] [--scenario ...]``: bounded load tests against a local ``python -m app``.

Each scenario starts the service on a free loopback port with the settings it needs, runs its clients for
``--seconds``, stops by itself and prints what it measured:

* ``mix``: 50 keep-alive clients (each its own address, through the trusted-proxy setting) cycling through
  valid runs, look-ups, bad requests, oversized bodies, health checks and, once a cycle, the worst valid
  request of one endpoint (each endpoint's in turn); fails on any 5xx but the deliberate 503, on memory
  over 300 MB, or on memory that grows by more than 10 % in the second half of the run.
* ``crowd``: 16, 50 and 200 closed-loop clients of default ``/simulate`` (the answer cache off, so every
  request computes), first ignoring ``Retry-After`` (retrying at once), then honouring it: the served rate
  against the 16-client one, and the share refused.
* ``victim``: four clients sending the worst valid request of ``/simulate`` (each under its own address,
  through the trusted-proxy setting) while one victim sends default runs: the victim's p50/p99 against its
  own run alone.
* ``classroom``: 30 browsers behind one school address using the page (its assets, the fluid table, a run on
  each change, now and then a study), with the service's default limits: none may be rate-limited.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import subprocess
import sys
import time
from collections import Counter, defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench.__main__ import ROOT, free_port, rss_mb, wait_until_healthy

MIX = (  # (label, method, path, body): one cycle of a client
    ("simulate", "GET", "/simulate", b""),
    ("fluids", "GET", "/fluids", b""),
    ("simulate", "POST", "/simulate", b'{"fluid": "glycerin", "methods": ["euler", "rk4", "dop853", "exact"], "max_points": 500}'),
    ("bad", "GET", "/simulate?mass_kg=-1", b""),
    ("simulate", "GET", "/simulate?fluid=honey&drag=schiller_naumann&methods=rk4,reference", b""),
    ("bad", "POST", "/simulate", b'{"mass_kg": NaN}'),
    ("fluids", "GET", "/fluids/blood", b""),
    ("oversized", "POST", "/simulate", b'{"pad": "' + b"x" * 70_000 + b'"}'),
    ("health", "GET", "/healthz", b""),
)
# Memory settles in steps over the first minute of the mix (the working set of concurrent large answers and
# the allocator's per-thread arenas: 227 MB idle, 256-257 MB from then on in a 150 s run); in the second half
# of a run it may not grow by more than this, a step included (a leak grows with every request), ...
MAX_RSS_GROWTH = 0.10
MAX_RSS_MB = 300.0  # ... nor pass the memory target of python -m bench
SETTLE_FRACTION = 0.5  # the share of the run after which memory counts as settled
PAGE_ASSETS = ("/", "/static/app.css", "/static/main.js", "/static/form.js", "/static/results.js", "/static/player.js", "/fluids")
CROWD_SIZES = (16, 50, 200)
REFUSED = (429, 503)


@contextmanager
def service(env: dict[str, str]) -> Iterator[tuple[int, subprocess.Popen]]:
    """``python -m app`` on a free port with ``env`` on top of the environment; its port and process."""
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "app", "--port", str(port)],
        cwd=ROOT,
        env={**os.environ, **env},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        wait_until_healthy(port, server)
        yield port, server
    finally:
        server.terminate()
        server.communicate(timeout=30)


async def exchange(
    reader: asyncio.StreamReader, writer: asyncio.StreamWriter, method: str, path: str, body: bytes = b"", headers: str = ""
) -> tuple[int, dict[bytes, bytes]]:
    """One keep-alive HTTP/1.1 exchange: the status and the response headers."""
    head = f"{method} {path} HTTP/1.1\r\nHost: load\r\nContent-Type: application/json\r\nContent-Length: {len(body)}\r\n{headers}\r\n"
    writer.write(head.encode() + body)
    response = await reader.readuntil(b"\r\n\r\n")
    lines = response.split(b"\r\n")
    status = int(lines[0].split()[1])
    fields = {k.strip().lower(): v.strip() for k, _, v in (line.partition(b":") for line in lines[1:] if line)}
    await reader.readexactly(int(fields.get(b"content-length", b"0")))
    return status, fields


class Client:
    """A keep-alive connection that reconnects when the server closes it."""

    def __init__(self, port: int, headers: str = "") -> None:
        self.port = port
        self.headers = headers
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def get(self, path: str, method: str = "GET", body: bytes = b"") -> tuple[int, dict[bytes, bytes], float]:
        if self.writer is None or self.reader is None:
            self.reader, self.writer = await asyncio.open_connection("127.0.0.1", self.port)
        started = time.perf_counter()
        try:
            status, fields = await exchange(self.reader, self.writer, method, path, body, self.headers)
        except (asyncio.IncompleteReadError, ConnectionError):
            status, fields = 0, {b"connection": b"close"}
        if fields.get(b"connection", b"").lower() == b"close":
            self.writer.close()
            self.writer = None
        return status, fields, time.perf_counter() - started

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else float("nan")


# --- mix ---------------------------------------------------------------------------------------------------


def scenario_mix(seconds: float, clients: int = 50) -> dict[str, Any]:
    from bench.serving import worst_valid

    worst = [("worst", method, path, body) for _, method, path, body in worst_valid().values()]
    env = {"VISCOSPRING_RATE_LIMIT_PER_MINUTE": "0", "VISCOSPRING_TRUSTED_PROXIES": "127.0.0.1", "VISCOSPRING_RESPONSE_CACHE_MB": "0"}
    with service(env) as (port, server):  # the answer cache off: every run computes
        rss_before, _ = rss_mb(server.pid)
        results: dict[str, list[tuple[int, float]]] = defaultdict(list)

        async def one(offset: int, deadline: float) -> None:
            client = Client(port, f"X-Forwarded-For: 10.1.{offset // 250}.{offset % 250 + 1}\r\n")
            i = offset
            while time.perf_counter() < deadline:
                cycle, step = divmod(i, len(MIX) + 1)
                label, method, path, body = MIX[step] if step < len(MIX) else worst[cycle % len(worst)]
                i += 1
                status, _, latency = await client.get(path, method, body)
                results[label].append((status, latency))
            client.close()

        async def run() -> float:
            deadline = time.perf_counter() + seconds
            load = asyncio.gather(*(one(k, deadline) for k in range(clients)))
            await asyncio.sleep(seconds * SETTLE_FRACTION)
            settled = rss_mb(server.pid)[0]
            await load
            return settled

        rss_settled = asyncio.run(run())
        rss_after, rss_peak = rss_mb(server.pid)
    print(f"\nmix: {clients} clients for {seconds:g} s")
    print(f"{'kind':10} {'requests':>9} {'statuses':32} {'p50 ms':>8} {'p95 ms':>8} {'p99 ms':>8}")
    failures = []
    kinds = {}
    for label, samples in sorted(results.items()):
        statuses = Counter(status for status, _ in samples)
        latencies = [latency for _, latency in samples]
        kinds[label] = {"requests": len(samples), "statuses": dict(statuses), "p99_ms": percentile(latencies, 0.99) * 1e3}
        shown = ", ".join(f"{code}: {count}" for code, count in sorted(statuses.items()))
        p50, p95, p99 = (percentile(latencies, q) * 1e3 for q in (0.5, 0.95, 0.99))
        print(f"{label:10} {len(samples):9d} {shown:32} {p50:8.1f} {p95:8.1f} {p99:8.1f}")
        failures += [f"{label}: {count} x {code}" for code, count in statuses.items() if (code >= 500 and code != 503) or code == 0]
    growth = (rss_after - rss_settled) / rss_settled
    print(
        f"server RSS: {rss_before:.0f} MB before, {rss_settled:.0f} MB after {100 * SETTLE_FRACTION:.0f} % of the run, "
        f"{rss_after:.0f} MB at the end ({100 * growth:+.1f} % since), peak {rss_peak:.0f} MB"
    )
    if rss_peak > MAX_RSS_MB:
        failures.append(f"RSS peaked at {rss_peak:.0f} MB")
    if growth > MAX_RSS_GROWTH:
        failures.append(f"RSS grew {100 * growth:.1f} %")
    return {"kinds": kinds, "rss_before_mb": rss_before, "rss_settled_mb": rss_settled, "rss_after_mb": rss_after, "failures": failures}


# --- crowd -------------------------------------------------------------------------------------------------


async def _crowd(port: int, clients: int, seconds: float, honour: bool) -> tuple[float, int, int]:
    """Closed-loop clients of default runs (each request distinct, so each computes): served per second, refused, total."""
    served = refused = 0
    counter = iter(range(10**9))

    async def one(deadline: float) -> None:
        nonlocal served, refused
        client = Client(port)
        while time.perf_counter() < deadline:
            status, fields, _ = await client.get(f"/simulate?initial_position_m={0.05 + 1e-9 * next(counter)}")
            if status == 200:
                served += 1
            elif status in REFUSED:
                refused += 1
                if honour:
                    await asyncio.sleep(float(fields.get(b"retry-after", b"1")))
        client.close()

    started = time.perf_counter()
    await asyncio.gather(*(one(started + seconds) for _ in range(clients)))
    return served / (time.perf_counter() - started), refused, served + refused


def scenario_crowd(seconds: float) -> dict[str, Any]:
    env = {"VISCOSPRING_RATE_LIMIT_PER_MINUTE": "0", "VISCOSPRING_CLIENT_SHARE": "1", "VISCOSPRING_RESPONSE_CACHE_MB": "0"}
    rows = {}
    with service(env) as (port, _):
        for honour in (False, True):
            for clients in CROWD_SIZES:
                rate, refused, total = asyncio.run(_crowd(port, clients, seconds, honour))
                rows[f"{clients}{'-honouring' if honour else ''}"] = {"served_per_s": rate, "refused": refused, "requests": total}
    base = rows[str(CROWD_SIZES[0])]["served_per_s"]
    print("\ncrowd: closed-loop clients of default /simulate, every request computed (cache off)")
    print(f"{'clients':>22} {'served/s':>9} {'of 16':>7} {'refused':>8}")
    failures = []
    for label, row in rows.items():
        share = row["refused"] / max(row["requests"], 1)
        print(f"{label:>22} {row['served_per_s']:9.0f} {row['served_per_s'] / base:7.0%} {share:8.1%}")
        if row["served_per_s"] < 0.8 * base:
            failures.append(f"{label}: served {row['served_per_s']:.0f}/s, under 80 % of {base:.0f}/s")
        if share > (0.0 if "honouring" in label else 0.05):
            failures.append(f"{label}: {share:.1%} refused")
    return {"rows": rows, "failures": failures}


# --- victim ------------------------------------------------------------------------------------------------


async def _victim(port: int, seconds: float, abusers: int, worst: str) -> tuple[list[float], int]:
    latencies: list[float] = []
    refused = 0
    deadline = time.perf_counter() + seconds

    async def abuser(k: int) -> None:
        client = Client(port, f"X-Forwarded-For: 198.51.100.{k + 1}\r\n")
        i = 0
        while time.perf_counter() < deadline:
            status, fields, _ = await client.get(f"{worst}&initial_position_m={0.1 - 1e-9 * i}")  # distinct: never cached
            i += 1
            if status in REFUSED:
                await asyncio.sleep(float(fields.get(b"retry-after", b"1")))
        client.close()

    async def victim() -> None:
        nonlocal refused
        client = Client(port, "X-Forwarded-For: 192.0.2.200\r\n")
        i = 0
        while time.perf_counter() < deadline:
            status, _, latency = await client.get(f"/simulate?initial_position_m={0.05 + 1e-9 * i}")
            i += 1
            if status == 200:
                latencies.append(latency)
            else:
                refused += 1
            await asyncio.sleep(0.05)
        client.close()

    await asyncio.gather(victim(), *(abuser(k) for k in range(abusers)))
    return latencies, refused


def scenario_victim(seconds: float) -> dict[str, Any]:
    from bench.serving import worst_valid

    _, _, worst, _ = worst_valid()["/simulate, fixed steps"]
    env = {"VISCOSPRING_RATE_LIMIT_PER_MINUTE": "0", "VISCOSPRING_TRUSTED_PROXIES": "127.0.0.1", "VISCOSPRING_RESPONSE_CACHE_MB": "0"}
    with service(env) as (port, _):
        alone = asyncio.run(_victim(port, seconds / 2, 0, worst))
        attacked = asyncio.run(_victim(port, seconds, 4, worst))
    print("\nvictim: default runs every 50 ms, alone and beside 4 clients sending the worst valid run (three fixed-step methods at 1e-5 s)")
    failures = []
    for label, (latencies, refused) in (("alone", alone), ("with 4 abusers", attacked)):
        p50, p99 = percentile(latencies, 0.5) * 1e3, percentile(latencies, 0.99) * 1e3
        print(f"  {label:16} {len(latencies):5d} runs, {refused} refused   p50 {p50:7.1f} ms   p99 {p99:7.1f} ms")
        if refused:
            failures.append(f"victim {label}: {refused} runs refused")
    return {"alone_ms": [x * 1e3 for x in alone[0]], "attacked_ms": [x * 1e3 for x in attacked[0]], "failures": failures}


# --- classroom ---------------------------------------------------------------------------------------------


async def _student(port: int, k: int, deadline: float, statuses: Counter[int], seed: int) -> None:
    rng = random.Random(seed + k)
    client = Client(port)
    for path in PAGE_ASSETS:  # the page loads
        statuses[(await client.get(path))[0]] += 1
    statuses[(await client.get("/simulate?energy_terms=true"))[0]] += 1
    while time.perf_counter() < deadline:
        await asyncio.sleep(rng.uniform(0.2, 1.5))  # a slider dragged, a field typed, a preset tapped
        mass = rng.choice((0.1, 0.2, 0.5, 1.0, 2.0)) * rng.uniform(0.9, 1.1)
        statuses[
            (await client.get(f"/simulate?mass_kg={mass:.6f}&fluid={rng.choice(('water', 'glycerin', 'honey'))}&energy_terms=true"))[0]
        ] += 1
        if rng.random() < 0.05:
            statuses[(await client.get("/convergence", "POST", b'{"fluid": "glycerin"}'))[0]] += 1
        if rng.random() < 0.05:
            statuses[(await client.get("/compare-fluids", "POST", b"{}"))[0]] += 1
    client.close()


def scenario_classroom(seconds: float, students: int = 30) -> dict[str, Any]:
    statuses: Counter[int] = Counter()
    with service({}) as (port, _):  # the default limits, as a school's server would run

        async def run() -> None:
            deadline = time.perf_counter() + seconds
            await asyncio.gather(*(_student(port, k, deadline, statuses, 7) for k in range(students)))

        asyncio.run(run())
    limited = statuses.get(429, 0)
    print(f"\nclassroom: {students} browsers behind one address for {seconds:g} s: {dict(sorted(statuses.items()))}")
    return {"statuses": dict(statuses), "failures": [f"{limited} requests rate-limited"] if limited else []}


SCENARIOS = {"mix": scenario_mix, "crowd": scenario_crowd, "victim": scenario_victim, "classroom": scenario_classroom}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.load", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=20.0, help="how long each scenario (each step of crowd) runs")
    parser.add_argument("--scenario", nargs="*", default=list(SCENARIOS), choices=list(SCENARIOS))
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "load.json")
    args = parser.parse_args(argv)
    report = {name: SCENARIOS[name](args.seconds) for name in args.scenario}
    failures = [f"{name}: {failure}" for name, result in report.items() for failure in result["failures"]]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2, default=str))
    print("\nfailures: " + ("; ".join(failures) if failures else "none"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
