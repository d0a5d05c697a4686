"""The container image, built in the background from the moment the suite is collected.

Building it (a Debian base made by debootstrap, the dependencies, every kernel compiled once) takes minutes on a fresh
machine, most of it spent on downloads and disks. Started when the suite is collected, it overlaps the rest of the run
instead of holding a worker: the first process of a run that collects a container test starts it (an exclusive marker
file per run, shared by pytest-xdist's workers), and the container tests wait for its exit status.
"""

from __future__ import annotations

import os
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "deploy" / "container" / "build.sh"
TAG = "localhost/viscospring:test"
BUILD_TIMEOUT_S = 900  # a fresh machine: the base (about a minute) and the image (dependencies and the kernel cache)
POLL_S = 1.0


def podman_env() -> dict[str, str]:
    """The environment podman runs in here: no default ulimits (nested and rootless hosts refuse them)."""
    conf = Path(tempfile.gettempdir()) / "viscospring-containers.conf"
    conf.write_text("[containers]\ndefault_ulimits = []\n")
    return {**os.environ, "CONTAINERS_CONF": str(conf)}


def _run_dir() -> Path:
    """This test run's own directory: pytest-xdist gives its workers one run id; without it, the process is the run."""
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID") or f"pid{os.getpid()}"
    path = Path(tempfile.gettempdir()) / f"viscospring-image-{run}"
    path.mkdir(exist_ok=True)
    return path


def start() -> None:
    """Start building the image unless this run already has; the build's output and exit status go to the run's files."""
    run = _run_dir()
    try:
        os.close(os.open(run / "started", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return
    # The shell leaves the build running in the background and exits at once, so no process of the suite owns it; at
    # the lowest priority, the build takes the CPU the tests leave idle (waiting on browsers, servers and clusters).
    script = '(nice -n 19 "$0" "$1" > "$2/log" 2>&1; echo $? > "$2/status.part" && mv "$2/status.part" "$2/status") < /dev/null &'
    subprocess.run(["sh", "-c", script, str(BUILD), TAG, str(run)], env=podman_env(), cwd=ROOT, check=True, start_new_session=True)


def wait() -> tuple[int, str]:
    """The build's exit status and the end of its output, once it has finished (started here if nobody had)."""
    start()
    run = _run_dir()
    deadline = time.monotonic() + BUILD_TIMEOUT_S
    while not (run / "status").exists():
        if time.monotonic() > deadline:
            return -1, f"the image build took more than {BUILD_TIMEOUT_S} s:\n" + (run / "log").read_text()[-3000:]
        time.sleep(POLL_S)
    return int((run / "status").read_text()), (run / "log").read_text()[-6000:]
