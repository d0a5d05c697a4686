"""Serving benchmarks: the compiled stepper against C, the worst valid request of each endpoint, the cost of a refusal,
the import, and HTTP rates and round trips against ``/healthz`` measured in the same run.

Each is a ratio against a baseline measured in the same process or run, as every row of ``python -m bench``.
"""

from __future__ import annotations

import asyncio
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any
from urllib.parse import urlencode

import httpx

from app import solver
from app.model.fluids import load_fluid_table
from app.model.sphere import SphereOnSpring
from app.simulation.budget import WorkLimits
from app.simulation.errors import RefusedError
from app.web.runs import Job, compare_fluids_job, convergence_job, simulation_job
from app.web.schemas import CompareFluidsRequest, ConvergenceRequest, SimulationQuery

ROOT = Path(__file__).resolve().parents[1]
C_RK4 = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
/* the same RK4 on x'' = -s x - d v + g as the compiled stepper runs, in plain C (gcc -O2) */
static double accel(double t, double x, double v, const double *p) { (void)t; return -p[0] * x - p[2] * v + p[1]; }
int main(int argc, char **argv) {
    long n = atol(argv[1]); double h = atof(argv[2]); double p[3] = {atof(argv[3]), 0.0, atof(argv[4])};
    double x = 0.1, v = 0.0; struct timespec a, b; clock_gettime(CLOCK_MONOTONIC, &a);
    for (long i = 0; i < n; i++) {
        double t = i * h;
        double k1x = v, k1v = accel(t, x, v, p);
        double k2x = v + 0.5 * h * k1v, k2v = accel(t + 0.5 * h, x + 0.5 * h * k1x, v + 0.5 * h * k1v, p);
        double k3x = v + 0.5 * h * k2v, k3v = accel(t + 0.5 * h, x + 0.5 * h * k2x, v + 0.5 * h * k2v, p);
        double k4x = v + h * k3v, k4v = accel(t + h, x + h * k3x, v + h * k3v, p);
        x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x); v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%.6f %.17g\n", ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / n, x);
    return 0;
}
"""
C_STEPS = 10**7
C_STEP_S = 1e-5


def _spread(values: list[float], scale: float, unit: str) -> str:
    return f"{statistics.median(values) * scale:.3g} {unit} ({min(values) * scale:.3g}-{max(values) * scale:.3g})"


def bench_c_loop(quick: bool) -> dict[str, Any]:
    """rk4 per step: the compiled stepper against the same loop in C at gcc -O2."""
    system = SphereOnSpring(0.5, 0.05, 10.0, 0.05 / (6 * math.pi * 0.05), 1000.0, 0.1)
    params = system.acceleration_parameters
    gcc = shutil.which("gcc")
    if gcc is None:
        return {"table": [("rk4 against C (gcc -O2)", "gcc not found", "", "", "<= 1.5x")]}
    with tempfile.TemporaryDirectory() as work:
        source, binary = Path(work) / "rk4.c", Path(work) / "rk4"
        source.write_text(C_RK4)
        subprocess.run([gcc, "-O2", "-o", str(binary), str(source)], check=True)
        repeats = 3 if quick else 7
        c_ns, ours_ns = [], []
        plan = solver.plan_steps(C_STEPS * C_STEP_S, C_STEP_S, 1, 1e-9)
        solver.integrate_fixed(solver.RK4, system.dynamics, params, 0.1, 0.0, plan, 1e6)
        for _ in range(repeats):  # interleaved, so both see the same machine
            output = subprocess.run(
                [str(binary), str(C_STEPS), str(C_STEP_S), str(params[0]), str(params[2])], capture_output=True, text=True
            )
            c_ns.append(float(output.stdout.split()[0]))
            started = time.perf_counter()
            solver.integrate_fixed(solver.RK4, system.dynamics, params, 0.1, 0.0, plan, 1e6)
            ours_ns.append((time.perf_counter() - started) / C_STEPS * 1e9)
    ratio = statistics.median(ours_ns) / statistics.median(c_ns)
    return {
        "ours_ns_per_step": ours_ns,
        "c_ns_per_step": c_ns,
        "ratio": ratio,
        "table": [
            (
                "rk4 against a C loop (gcc -O2), 1e7 steps",
                _spread(ours_ns, 1, "ns/step"),
                _spread(c_ns, 1, "ns/step"),
                f"{ratio:.2f}x",
                "<= 1.5x",
            )
        ],
    }


def _largest_valid(make: Any, low: float, high: float) -> float:
    """The largest value (bisected in log scale) for which ``make(value)`` is not refused."""
    for _ in range(40):
        middle = math.sqrt(low * high)
        try:
            make(middle)
            low = middle
        except RefusedError:
            high = middle
    return low


WORST_SIMULATIONS = {
    "fixed steps": {"methods": "euler,semi_implicit_euler,rk4", "max_points": 10, "time_step_s": 1e-5},
    "nonlinear + reference": {"methods": "rk4,reference", "drag": "schiller_naumann", "max_points": 10, "time_step_s": 1e-4},
    "tight adaptive": {"methods": "rk45,dop853", "rtol": 1e-12, "atol": 1e-15, "max_points": 10},
    "implicit": {"methods": "radau,bdf,lsoda", "rtol": 1e-8, "atol": 1e-11, "max_points": 10},
    "large output": {
        "methods": "euler,semi_implicit_euler,rk4,rk45,exact",
        "max_points": 10000,
        "energy_terms": "true",
        "time_step_s": 1e-4,
    },
}


WORST_STUDIES = {  # label: (path, request model, fields, job): the studies at their dearest law
    "/convergence, quadratic drag": ("/convergence", ConvergenceRequest, {"fluid": "water", "drag": "quadratic"}, convergence_job),
    "/compare-fluids, Schiller-Naumann": ("/compare-fluids", CompareFluidsRequest, {"drag": "schiller_naumann"}, compare_fluids_job),
}


def worst_valid() -> dict[str, tuple[Job, str, str, bytes]]:
    """The worst valid request of each endpoint (``duration_s`` bisected to just under the budget by the estimate).

    Each as its priced job and as HTTP: method, path with query, body.
    """
    table, limits = load_fluid_table(), WorkLimits()
    cases: dict[str, tuple[Job, str, str, bytes]] = {}
    for label, base in WORST_SIMULATIONS.items():

        def make(duration: float, base: dict[str, Any] = base) -> Job:
            return simulation_job(SimulationQuery.model_validate(base | {"duration_s": duration}), table, "query", "", limits)

        duration = _largest_valid(make, 1e-3, 1e4)
        query = urlencode({k: str(v) for k, v in base.items()} | {"duration_s": repr(duration)})
        cases[f"/simulate, {label}"] = (make(duration), "GET", f"/simulate?{query}", b"")
    for label, (path, model, fields, job_of) in WORST_STUDIES.items():

        def study(duration: float, model: Any = model, fields: dict[str, Any] = fields, job_of: Any = job_of) -> Job:
            return job_of(model.model_validate(fields | {"duration_s": duration}), table, limits)

        duration = _largest_valid(study, 1e-3, 1e4)
        cases[label] = (study(duration), "POST", path, json.dumps(fields | {"duration_s": duration}).encode())
    return cases


def bench_worst(quick: bool) -> dict[str, Any]:
    """The worst valid request of each endpoint: its process CPU time against the budget and its estimate."""
    from app.web.warmup import warm_kernels

    warm_kernels()
    limits, rows, data = WorkLimits(), [], {}
    for label, (job, *_) in worst_valid().items():
        cpu = []
        for _ in range(1 if quick else 3):
            started = time.process_time()
            job.work(solver.cancel_flag())
            cpu.append(time.process_time() - started)
        data[label] = {"estimate_s": job.cost.seconds, "cpu_s": cpu}
        ratio = statistics.median(cpu) / limits.cpu_seconds
        rows.append(
            (
                f"worst valid {label}",
                _spread(cpu, 1, "s CPU"),
                f"estimate {job.cost.seconds:.2g} s",
                f"{ratio:.2f}x budget",
                "<= 1.2x budget",
            )
        )
    return data | {"table": rows}


def bench_refusals(quick: bool) -> dict[str, Any]:
    """In-app time of a refusal: 422 over the budget (estimate only) and 503 before the body is read (queue full)."""
    from app.main import create_app
    from app.web.settings import Settings

    app = create_app(Settings.load(rate_limit_per_minute=0, warm_up=False, client_share=1.0, client_burst_s=3600.0))
    admission = app.state.compute.admission
    repeats = 200 if quick else 1000
    over = asgi_time(app, "GET", "/simulate", b"methods=rk4&duration_s=10000&time_step_s=1e-7", repeats)
    for lane in (admission.main, admission.express):  # both lanes full: refused before the body is read
        lane.waiting, lane.waiting_cpu_s = 1, 1e9
    busy = asgi_time(app, "POST", "/simulate", b"", repeats, body=b'{"mass_kg": 0.5}')
    for lane in (admission.main, admission.express):
        lane.waiting, lane.waiting_cpu_s = 0, 0.0
    health = asgi_time(app, "GET", "/healthz", b"", repeats)
    return {
        "over_budget_s": over,
        "queue_full_s": busy,
        "healthz_s": health,
        "table": [
            ("422 over the CPU budget, in app", _spread(over, 1e3, "ms"), _spread(health, 1e3, "ms /healthz"), "", "< 10 ms, nothing run"),
            ("503 queue full, before the body, in app", _spread(busy, 1e3, "ms"), _spread(health, 1e3, "ms /healthz"), "", "< 0.05 ms"),
        ],
    }


def asgi_time(app: Any, method: str, path: str, query: bytes, repeats: int, body: bytes = b"") -> list[float]:
    """Wall time [s] of the app answering one request through the ASGI interface (no network, no client)."""

    def receive_once() -> Any:
        sent = False

        async def receive() -> dict[str, Any]:
            nonlocal sent
            if sent:
                await asyncio.sleep(3600)
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}

        return receive

    async def send(_: dict[str, Any]) -> None:
        return None

    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": method,
        "scheme": "http",
        "path": path,
        "raw_path": path.encode(),
        "query_string": query,
        "root_path": "",
        "headers": [(b"host", b"bench"), (b"content-type", b"application/json")],
        "client": ("127.0.0.1", 1),
        "server": ("127.0.0.1", 80),
    }

    async def run() -> list[float]:
        for _ in range(20):
            await app(dict(scope), receive_once(), send)
        times = []
        for _ in range(repeats):
            started = time.perf_counter()
            await app(dict(scope), receive_once(), send)
            times.append(time.perf_counter() - started)
        return times

    return asyncio.run(run())


IMPORT_DEPENDENCIES = (
    "import fastapi, numba, numpy, scipy.integrate, scipy.optimize, pydantic, pydantic_settings, orjson, jinja2, prometheus_client"
)


def bench_import(quick: bool) -> dict[str, Any]:
    """Importing the service against importing its dependencies, each in a fresh process."""
    repeats = 3 if quick else 7

    def seconds(code: str) -> list[float]:
        times = []
        for _ in range(repeats):
            output = subprocess.run(
                [sys.executable, "-c", f"import time; t = time.perf_counter(); {code}; print(time.perf_counter() - t)"],
                cwd=ROOT,
                capture_output=True,
                text=True,
                check=True,
            )
            times.append(float(output.stdout.strip().splitlines()[-1]))
        return times

    deps = seconds(IMPORT_DEPENDENCIES)
    ours = seconds(f"{IMPORT_DEPENDENCIES}; import app.main")
    extra = statistics.median(ours) - statistics.median(deps)
    return {
        "dependencies_s": deps,
        "with_app_s": ours,
        "table": [
            (
                "import app.main (no data read, nothing compiled)",
                _spread(ours, 1, "s"),
                _spread(deps, 1, "s deps only"),
                f"+{extra:.2f} s",
                "<= +0.5 s",
            )
        ],
    }


async def _rate(base: str, paths: list[str], connections: int, seconds: float, headers: dict[str, str] | None = None) -> tuple[float, int]:
    """Requests a second served (status 200) by ``connections`` keep-alive clients cycling through ``paths``."""
    done = 0
    other = 0
    deadline = time.perf_counter() + seconds
    limits = httpx.Limits(max_connections=connections, max_keepalive_connections=connections)
    async with httpx.AsyncClient(base_url=base, limits=limits, timeout=30.0, headers=headers) as client:

        async def worker(offset: int) -> None:
            nonlocal done, other
            i = offset
            while time.perf_counter() < deadline:
                response = await client.get(paths[i % len(paths)])
                i += connections
                if response.status_code == 200:
                    done += 1
                else:
                    other += 1

        started = time.perf_counter()
        await asyncio.gather(*(worker(k) for k in range(connections)))
        return done / (time.perf_counter() - started), other


async def _round_trips(base: str, path: str, repeats: int, headers: dict[str, str] | None = None) -> list[float]:
    async with httpx.AsyncClient(base_url=base, timeout=30.0, headers=headers) as client:
        await client.get(path)
        times = []
        for _ in range(repeats):
            started = time.perf_counter()
            response = await client.get(path)
            times.append(time.perf_counter() - started)
            assert response.status_code == 200, response.text[:200]
        return times


WRK_DISTINCT = """
counter = 0
request = function()
  counter = counter + 1
  return wrk.format("GET", string.format("/simulate?initial_position_m=%.9f", 0.05 + 1e-7 * counter))
end
"""  # wrk's Lua hook: every request a new initial position, so that no answer comes from the cache


def _wrk_rate(base: str, path: str, seconds: float, script: str | None = None) -> tuple[float, int]:
    """Requests a second from wrk (one thread, 16 connections) and how many were not 2xx."""
    with tempfile.NamedTemporaryFile("w", suffix=".lua") as lua:
        extra = []
        if script:
            lua.write(script)
            lua.flush()
            extra = ["-s", lua.name]
        out = subprocess.run(
            ["wrk", "-t1", "-c16", f"-d{seconds:g}s", *extra, base + path], capture_output=True, text=True, timeout=seconds + 60, check=True
        ).stdout
    rate = float(next(line.split()[1] for line in out.splitlines() if line.startswith("Requests/sec")))
    other = next((int(line.split()[-1]) for line in out.splitlines() if "Non-2xx" in line), 0)
    return rate, other


def _rates(base: str, seconds: float) -> tuple[str, float, float, float]:
    """/healthz, default /simulate repeated and /simulate never repeated, requests a second over 16 connections.

    With wrk where it is installed (a C client: the rates are the server's); otherwise the Python client,
    whose own cost caps every rate, /healthz's most, so the ratios read high.
    """
    distinct = [f"/simulate?initial_position_m={0.05 + 1e-7 * i}" for i in range(100_000)]  # never the same answer twice
    if shutil.which("wrk"):
        health, _ = _wrk_rate(base, "/healthz", seconds)
        cached, _ = _wrk_rate(base, "/simulate", seconds)
        computed, _ = _wrk_rate(base, "/simulate", seconds, WRK_DISTINCT)
        return "wrk", health, cached, computed
    health, _ = asyncio.run(_rate(base, ["/healthz"], 16, seconds))
    cached, _ = asyncio.run(_rate(base, ["/simulate"], 16, seconds))
    computed, _ = asyncio.run(_rate(base, distinct, 16, seconds))
    return "httpx", health, cached, computed


def bench_http_ratios(quick: bool) -> dict[str, Any]:
    """One uvicorn worker: default /simulate's rate against /healthz's (16 connections), and 10,001 points against a round trip."""
    from bench.__main__ import free_port, wait_until_healthy

    port = free_port()
    env = {**os.environ, "VISCOSPRING_RATE_LIMIT_PER_MINUTE": "0", "VISCOSPRING_CLIENT_SHARE": "1", "VISCOSPRING_CLIENT_BURST_S": "3600"}
    server = subprocess.Popen(
        [sys.executable, "-m", "app", "--port", str(port)], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    base = f"http://127.0.0.1:{port}"
    seconds = 3.0 if quick else 8.0
    repeats = 20 if quick else 60
    large = "/simulate?max_points=10000&duration_s=100&time_step_s=0.01"
    arrow = {"accept": "application/vnd.apache.arrow.stream"}
    try:
        wait_until_healthy(port, server)
        client, health, cached, computed = _rates(base, seconds)
        trip = asyncio.run(_round_trips(base, "/healthz", repeats))
        json_large = asyncio.run(_round_trips(base, large + "&initial_position_m=0.09", repeats))
        arrow_large = asyncio.run(_round_trips(base, large + "&initial_position_m=0.08", repeats, arrow))
        fresh = [asyncio.run(_round_trips(base, f"{large}&initial_position_m={0.07 + 1e-6 * i}", 1))[0] for i in range(repeats // 4)]
    finally:
        server.terminate()
        server.communicate(timeout=30)
    rtt = statistics.median(trip)
    return {
        "rate_client": client,
        "healthz_per_s": health,
        "simulate_cached_per_s": cached,
        "simulate_computed_per_s": computed,
        "healthz_round_trip_s": trip,
        "large_json_s": json_large,
        "large_arrow_s": arrow_large,
        "large_json_computed_s": fresh,
        "table": [
            (
                f"HTTP default /simulate, repeated (cache), 16 connections, {client}",
                f"{cached:.0f} req/s",
                f"{health:.0f} req/s /healthz",
                f"{cached / health:.0%}",
                ">= 40 %",
            ),
            (
                f"HTTP default /simulate, all distinct (computed), {client}",
                f"{computed:.0f} req/s",
                f"{health:.0f} req/s /healthz",
                f"{computed / health:.0%}",
                "",
            ),
            (
                "10,001 points, JSON (cached)",
                _spread(json_large, 1e3, "ms"),
                _spread(trip, 1e3, "ms /healthz"),
                f"{statistics.median(json_large) / rtt:.1f}x",
                "<= 6x",
            ),
            (
                "10,001 points, Arrow (cached)",
                _spread(arrow_large, 1e3, "ms"),
                _spread(trip, 1e3, "ms /healthz"),
                f"{statistics.median(arrow_large) / rtt:.1f}x",
                "<= 3x",
            ),
            (
                "10,001 points, JSON (computed)",
                _spread(fresh, 1e3, "ms"),
                _spread(trip, 1e3, "ms /healthz"),
                f"{statistics.median(fresh) / rtt:.1f}x",
                "",
            ),
        ],
    }
