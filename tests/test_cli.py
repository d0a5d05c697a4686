"""``python -m app``: starts on the given host and port, and refuses a bad setting with one line."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import httpx
import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 60.0  # a cold start compiles the numba kernels once
# Warm-up (every kernel and route exercised before /readyz) is not what these tests are about; tests/test_kernels.py
# and the container test start with it. Off, a server answers within its import time.
NO_WARM_UP = {"VISCOSPRING_WARM_UP": "false"}
REQUEST_TIMEOUT_S = 60.0  # a hang guard, not a speed limit


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_healthy(url: str, process: subprocess.Popen) -> httpx.Response:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        assert process.poll() is None, process.communicate()[1]
        try:
            response = httpx.get(url, timeout=2.0)
            if response.status_code == 200:
                return response
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    pytest.fail(f"no answer from {url}")


@pytest.mark.parametrize("how", ["flags", "environment"])
def test_python_m_app_serves_on_the_chosen_port(how: str) -> None:
    port = free_port()
    env = {**os.environ, **NO_WARM_UP}
    args = [sys.executable, "-m", "app"]
    if how == "flags":
        args += ["--host", "127.0.0.1", "--port", str(port)]
    else:
        env |= {"VISCOSPRING_HOST": "127.0.0.1", "VISCOSPRING_PORT": str(port)}
    process = subprocess.Popen(args, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        response = wait_healthy(f"http://127.0.0.1:{port}/healthz", process)
        assert response.status_code == 200
        assert response.json()["status"] == "ok"
        assert "server" not in response.headers
        page = httpx.get(f"http://127.0.0.1:{port}/", timeout=REQUEST_TIMEOUT_S)
        assert page.status_code == 200
        assert "viscospring" in page.text
    finally:
        process.terminate()
        process.communicate(timeout=10)


@pytest.mark.parametrize(("env", "words"), [({"VISCOSPRING_PORT": "eighty"}, "whole number"), ({"VISCOSPRING_PORT": "70000"}, "between 1")])
def test_a_bad_setting_stops_the_start_with_one_line(env: dict[str, str], words: str) -> None:
    result = subprocess.run([sys.executable, "-m", "app"], cwd=ROOT, env={**os.environ, **env}, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("viscospring: VISCOSPRING_PORT")
    assert words in lines[0]


@pytest.mark.parametrize(
    ("content", "words"),
    [(None, "fluid table not found"), ("{broken", "is not valid JSON"), ('{"fluids": []}', "invalid at fluids")],
)
def test_a_broken_fluid_table_stops_the_start_with_one_line(tmp_path: Path, content: str | None, words: str) -> None:
    table = tmp_path / "fluids.json"
    if content is not None:
        table.write_text(content)
    env = {**os.environ, "VISCOSPRING_FLUIDS_FILE": str(table)}
    result = subprocess.run(
        [sys.executable, "-m", "app", "--port", str(free_port())], cwd=ROOT, env=env, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("viscospring: ")
    assert words in lines[0]


def _start(port: int, *extra: str, env: dict[str, str] | None = None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "app", "--port", str(port), *extra],
        cwd=ROOT,
        env={**os.environ, "VISCOSPRING_RATE_LIMIT_PER_MINUTE": "0", **NO_WARM_UP, **(env or {})},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


QUEUED_RUNS = 40
ADMIT_TIMEOUT_S = 60.0  # every run must be in the queue (or running) before the signal, however slow the machine


def _gauge(metrics: str, name: str) -> float:
    line = next(line for line in metrics.splitlines() if line.startswith(f"{name} "))
    return float(line.split()[1])


def _wait_admitted(base: str, count: int, answered: Callable[[], int]) -> None:
    """Until ``count`` computing requests have been answered or are waiting or running (the service's own gauges)."""
    deadline = time.monotonic() + ADMIT_TIMEOUT_S
    while time.monotonic() < deadline:
        metrics = httpx.get(f"{base}/metrics", timeout=10.0).text
        if answered() + _gauge(metrics, "viscospring_queue_waiting") + _gauge(metrics, "viscospring_running") >= count:
            return
        time.sleep(0.05)
    pytest.fail(f"{count} runs were not admitted within {ADMIT_TIMEOUT_S:g} s")


def test_sigterm_answers_the_queue_with_503_and_lets_the_running_finish() -> None:
    """Forty queued runs, then SIGTERM: each gets 200 (it ran) or 503 with Retry-After (it waited), never a 500."""
    import signal
    import threading

    port = free_port()
    process = _start(
        port, env={"VISCOSPRING_MAX_WAITING_CPU_S": "3600", "VISCOSPRING_CLIENT_SHARE": "1", "VISCOSPRING_CLIENT_BURST_S": "3600"}
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_healthy(f"{base}/readyz", process)
        slow = f"{base}/simulate?methods=radau,bdf&rtol=1e-7&atol=1e-10&duration_s=10&max_points=10"
        results: list[httpx.Response | Exception] = []

        def call() -> None:
            try:
                results.append(httpx.get(slow, timeout=30.0))
            except httpx.HTTPError as exc:
                results.append(exc)

        threads = [threading.Thread(target=call) for _ in range(QUEUED_RUNS)]
        for thread in threads:
            thread.start()
        _wait_admitted(base, QUEUED_RUNS, lambda: len(results))
        process.send_signal(signal.SIGTERM)
        for thread in threads:
            thread.join(timeout=30.0)
        process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    statuses = [r.status_code for r in results if isinstance(r, httpx.Response)]
    assert len(statuses) == QUEUED_RUNS, [r for r in results if not isinstance(r, httpx.Response)]
    assert set(statuses) <= {200, 503}, statuses
    assert statuses.count(200) >= 1
    assert statuses.count(503) >= 10
    assert all("retry-after" in r.headers for r in results if isinstance(r, httpx.Response) and r.status_code == 503)
    assert process.returncode in (0, -15)  # uvicorn re-raises the signal it caught once it has shut down


def test_two_workers_serve_and_each_reports_its_metrics() -> None:
    port = free_port()
    process = _start(port, "--workers", "2")
    base = f"http://127.0.0.1:{port}"
    try:
        wait_healthy(f"{base}/readyz", process)
        # generous: a worker's first run loads the kernels and the fluid models, on a machine perhaps shared
        assert httpx.get(f"{base}/simulate?max_points=10", timeout=REQUEST_TIMEOUT_S).status_code == 200
        assert "viscospring_requests_total" in httpx.get(f"{base}/metrics", timeout=REQUEST_TIMEOUT_S).text
    finally:
        process.terminate()
        process.communicate(timeout=30)


def test_the_log_names_each_request_by_its_id() -> None:
    port = free_port()
    process = _start(port)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_healthy(f"{base}/healthz", process)
        response = httpx.get(f"{base}/fluids/water", headers={"x-request-id": "trace-7"}, timeout=REQUEST_TIMEOUT_S)
        assert response.headers["x-request-id"] == "trace-7"
    finally:
        process.terminate()
        _, stderr = process.communicate(timeout=30)
    line = next(line for line in stderr.splitlines() if "/fluids/water" in line)
    assert "[trace-7]" in line
    assert " 200 " in line
