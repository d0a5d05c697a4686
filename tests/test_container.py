"""The container image is built and run, not only written: podman builds the Dockerfile and starts it as a user would.

Read-only root with a tmpfs at /tmp, a non-root user, the HEALTHCHECK passing, ``/simulate`` answered from
the host, and a clean stop on SIGTERM. No image registry is reachable where this is built, so
``deploy/container/build.sh`` makes a Debian base with debootstrap (once) and builds on it.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
from collections.abc import Iterator

import httpx
import image
import pytest
from image import TAG

NAME = "viscospring-test"
START_TIMEOUT_S = 120

pytestmark = pytest.mark.container


def _podman(*args: str, timeout: float = 120, check: bool = True) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["podman", "--runtime", "runc", *args], env=image.podman_env(), capture_output=True, text=True, timeout=timeout, check=check
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def container() -> Iterator[str]:
    """The image built from this checkout and started read-only on a free host port; its base URL."""
    if shutil.which("podman") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("podman is not installed; .ci/run installs Debian's podman, runc and debootstrap")
        pytest.skip("podman is not installed (apt-get install podman runc debootstrap)")
    status, log = image.wait()  # started in the background when the suite was collected (tests/image.py)
    assert status == 0, log
    _podman("rm", "--force", NAME, check=False)
    port = _free_port()
    _podman(
        "run", "--detach", "--name", NAME, "--network", "host", "--read-only", "--tmpfs", "/tmp",
        "--env", f"VISCOSPRING_PORT={port}", "--env", "VISCOSPRING_HOST=127.0.0.1", TAG,
    )  # fmt: skip
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"{base}/readyz", timeout=2.0).status_code == 200:
                break
        except httpx.TransportError:
            pass
        time.sleep(0.5)
    else:
        logs = _podman("logs", NAME, check=False)
        pytest.fail(f"the container did not become ready:\n{logs.stdout[-2000:]}{logs.stderr[-2000:]}")
    try:
        yield base
    finally:
        _podman("rm", "--force", NAME, check=False)


def test_it_serves_as_a_non_root_user_on_a_read_only_root(container: str) -> None:
    assert httpx.get(f"{container}/simulate?fluid=glycerin&max_points=10", timeout=30.0).status_code == 200
    assert _podman("exec", NAME, "id", "-u").stdout.strip() == "10001"
    assert _podman("exec", NAME, "touch", "/srv/viscospring/x", check=False).returncode != 0  # the root is read-only
    assert _podman("healthcheck", "run", NAME, check=False).returncode == 0


@pytest.mark.usefixtures("container")
def test_it_stops_cleanly_on_sigterm() -> None:
    started = time.monotonic()
    _podman("stop", "--time", "30", NAME, timeout=60)
    assert time.monotonic() - started < 30  # not killed at the stop timeout
    state = _podman("inspect", "--format", "{{.State.ExitCode}}", NAME).stdout.strip()
    assert state in ("0", "143"), state  # 143: the server re-raises the SIGTERM it handled, once it has shut down
    logs = _podman("logs", NAME)
    assert "Application shutdown complete" in logs.stdout + logs.stderr
