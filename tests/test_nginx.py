"""Debian's nginx in front of ``python -m app``, as docs/serving.md recommends for a public server.

1,000 slowloris connections (headers sent a byte at a time, never finished) from one address while a
normal client from another keeps asking for ``/healthz`` and ``/simulate``: the normal client is answered
throughout, and nginx cuts the slow connections off at its header timeout. The service behind believes
``X-Forwarded-For`` from nginx only.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

ROOT = Path(__file__).resolve().parents[1]
NGINX = shutil.which("nginx") or "/usr/sbin/nginx"
SLOW_CLIENTS = 1000
ATTACKER = "127.0.0.2"  # every 127/8 address is loopback: the slow clients come from another address than the normal one
HEADER_TIMEOUT_S = 3  # shortened for the test (the shipped config says 10 s)

pytestmark = pytest.mark.nginx


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(url: str, process: subprocess.Popen, timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        assert process.poll() is None, f"{process.args[0]} exited with {process.returncode}"
        try:
            if httpx.get(url, timeout=2.0).status_code == 200:
                return
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    pytest.fail(f"no answer from {url}")


@pytest.fixture(scope="module")
def proxied(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Path]]:
    """The service on a free port, nginx with the repository's config in front of it on another; nginx's URL, the service's log."""
    if not Path(NGINX).exists():
        if os.environ.get("CI") == "true":
            pytest.fail("nginx is not installed; .ci/run installs Debian's nginx")
        pytest.skip("nginx is not installed (apt-get install nginx)")
    app_port, proxy_port = _free_port(), _free_port()
    prefix = tmp_path_factory.mktemp("nginx")
    (prefix / "tmp").mkdir()
    shutil.copy(ROOT / "deploy" / "nginx" / "nginx.conf", prefix / "nginx.conf")
    site = (ROOT / "deploy" / "nginx" / "viscospring.conf").read_text()
    site = site.replace("server 127.0.0.1:8000;", f"server 127.0.0.1:{app_port};").replace("listen 80;", f"listen 127.0.0.1:{proxy_port};")
    site = site.replace("client_header_timeout 10s;", f"client_header_timeout {HEADER_TIMEOUT_S}s;")
    (prefix / "viscospring.conf").write_text(site)
    # warm-up off: readiness is not the subject here (the container test starts with it)
    env = {**os.environ, "VISCOSPRING_TRUSTED_PROXIES": "127.0.0.1", "VISCOSPRING_CLIENT_SHARE": "1", "VISCOSPRING_WARM_UP": "false"}
    log = prefix / "service.log"
    with log.open("w") as sink, (prefix / "nginx.log").open("w") as proxy_sink:
        service = subprocess.Popen([sys.executable, "-m", "app", "--port", str(app_port)], cwd=ROOT, env=env, stdout=sink, stderr=sink)
        command = [NGINX, "-c", str(prefix / "nginx.conf"), "-p", str(prefix), "-g", "daemon off;"]
        proxy = subprocess.Popen(command, stdout=proxy_sink, stderr=proxy_sink)
        try:
            _wait(f"http://127.0.0.1:{app_port}/readyz", service)
            _wait(f"http://127.0.0.1:{proxy_port}/healthz", proxy)
            yield f"http://127.0.0.1:{proxy_port}", log
        finally:
            for process in (proxy, service):
                process.terminate()
                process.wait(timeout=30)


def _slowloris(base: str, count: int, stop: threading.Event, closed: list[int]) -> None:
    """Open ``count`` connections from ATTACKER, send half a request on each, then one more byte a second."""
    host, port = base.removeprefix("http://").split(":")
    sockets = []
    for _ in range(count):
        s = socket.socket()
        s.bind((ATTACKER, 0))
        s.settimeout(5.0)
        s.connect((host, int(port)))
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: viscospring\r\nX-Slow: ")
        s.setblocking(False)
        sockets.append(s)
    while not stop.is_set():
        for s in sockets:
            with contextlib.suppress(OSError):
                s.send(b"a")
        stop.wait(1.0)
    for s in sockets:
        try:
            data = s.recv(4096)
            closed.append(1 if data == b"" or data.startswith(b"HTTP/1.1 408") else 0)
        except BlockingIOError:
            closed.append(0)
        except OSError:
            closed.append(1)
        s.close()


def test_a_normal_client_is_served_through_a_thousand_slow_ones(proxied: tuple[str, Path]) -> None:
    base, _ = proxied
    stop = threading.Event()
    closed: list[int] = []
    attacker = threading.Thread(target=_slowloris, args=(base, SLOW_CLIENTS, stop, closed))
    attacker.start()
    latencies: list[float] = []
    statuses: list[int] = []
    try:
        time.sleep(1.0)  # let every slow connection open
        with httpx.Client(base_url=base, timeout=10.0) as client:
            deadline = time.monotonic() + HEADER_TIMEOUT_S * 2 + 2
            i = 0
            while time.monotonic() < deadline:
                path = "/healthz" if i % 2 else f"/simulate?max_points={10 + i}"
                started = time.perf_counter()
                statuses.append(client.get(path).status_code)
                latencies.append(time.perf_counter() - started)
                i += 1
                time.sleep(0.1)
    finally:
        stop.set()
        attacker.join(timeout=60)
    assert statuses
    assert set(statuses) == {200}, statuses
    latencies.sort()
    assert latencies[int(0.99 * (len(latencies) - 1))] < 1.0, latencies[-5:]
    assert len(closed) == SLOW_CLIENTS
    assert sum(closed) >= 0.9 * SLOW_CLIENTS, f"nginx closed only {sum(closed)} of the slow connections"


def test_a_forged_forwarded_for_is_replaced_by_nginx(proxied: tuple[str, Path]) -> None:
    """Through nginx a client cannot choose its own address: the service sees (and rate-limits) the address nginx saw."""
    base, log = proxied
    marker = "forged-xff-check"
    first = httpx.get(f"{base}/fluids/water", headers={"x-forwarded-for": "203.0.113.9", "x-request-id": marker}, timeout=10.0)
    assert first.status_code == 200
    time.sleep(0.5)
    lines = [line for line in log.read_text().splitlines() if f"[{marker}]" in line]
    assert lines, "the service did not log the request under the id nginx passed on"
    assert "203.0.113.9" not in lines[0]
    assert "127.0.0.1" in lines[0]


def test_the_shipped_config_is_valid(tmp_path: Path) -> None:
    if not Path(NGINX).exists():
        pytest.skip("nginx is not installed")
    (tmp_path / "tmp").mkdir()
    for name in ("nginx.conf", "viscospring.conf"):
        shutil.copy(ROOT / "deploy" / "nginx" / name, tmp_path / name)
    result = subprocess.run([NGINX, "-t", "-c", str(tmp_path / "nginx.conf"), "-p", str(tmp_path)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_a_data_file_reaches_the_fit_and_nowhere_else(proxied: tuple[str, Path]) -> None:
    """nginx lets /fit take a file of a few hundred kilobytes (its own 8 MiB limit) and keeps 64 KiB elsewhere."""
    base, _ = proxied
    rows = "".join(f"{k * 0.01:.4f};{0.03 * math.exp(-0.1 * k * 0.01) * math.cos(10 * k * 0.01):.6f}\n" for k in range(20_000))
    body = {"mass_kg": 0.05, "radius_m": 0.01, "spring_constant_n_per_m": 5.0, "fluid": "glycerin", "measurement": {"text": "t;x\n" + rows}}
    with httpx.Client(base_url=base, timeout=60.0) as client:
        fitted = client.post("/fit", json=body)
        assert fitted.status_code == 200, fitted.text[:300]
        assert fitted.json()["measurement"]["points"] == 20_000
        elsewhere = client.post("/simulate", json=body)
        assert elsewhere.status_code == 413
