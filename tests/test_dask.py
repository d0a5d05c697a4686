"""Sweeps at scale: the CLI in process, on a LocalCluster and on a real cluster (``dask scheduler`` and two
``dask worker`` processes on loopback) give the same numbers cell for cell; a worker killed mid-run is survived."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

from conftest import client_for

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LINEAR_SPEC = {
    "base": {"mass_kg": 0.5, "radius_m": 0.05, "spring_constant_n_per_m": 10.0, "fluid": "water"},
    "axes": [
        {"field": "radius_m", "from": 0.01, "to": 0.1, "count": 120},
        {"field": "viscosity_pa_s", "from": 0.001, "to": 10.0, "count": 100, "scale": "log"},
    ],
}
# Quadratic drag over a long run: each chunk is a real RK4 batch, long enough to kill a worker in the middle.
NONLINEAR_SPEC = {
    "base": {"fluid": "water", "drag": "quadratic", "duration_s": 200.0},
    "axes": [
        {"field": "drag_coefficient_cd", "from": 0.2, "to": 1.0, "count": 40},
        {"field": "mass_kg", "from": 0.1, "to": 2.0, "count": 30},
    ],
    "metrics": ["final_position_m", "max_reynolds_number", "damping_ratio"],
}

pytestmark = pytest.mark.dask
CLUSTER_STOP_S = 3.0  # a terminated scheduler or worker gets this long before it is killed


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _sweep(tmp_path: Path, spec: dict, name: str, *flags: str, timeout: float = 300.0) -> dict[str, np.ndarray]:
    return _sweep_kind(tmp_path, "sweep", spec, name, *flags, timeout=timeout)


def _sweep_kind(tmp_path: Path, kind: str, spec: dict, name: str, *flags: str, timeout: float = 300.0) -> dict[str, np.ndarray]:
    spec_path = tmp_path / f"{name}.json"
    spec_path.write_text(json.dumps(spec))
    out = tmp_path / f"{name}.parquet"
    result = subprocess.run(
        [sys.executable, "-m", "app", kind, str(spec_path), "--output", str(out), "--quiet", *flags],
        cwd=ROOT, capture_output=True, text=True, timeout=timeout,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    table = pq.read_table(out)
    return {name: table[name].to_numpy(zero_copy_only=False) for name in table.column_names} | {"_meta": table.schema.metadata}


def _same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert [k for k in a if k != "_meta"] == [k for k in b if k != "_meta"]
    for name, column in a.items():
        if name != "_meta":
            assert np.array_equal(column, b[name], equal_nan=column.dtype.kind == "f"), name


@pytest.fixture(scope="module")
def linear_here(tmp_path_factory: pytest.TempPathFactory) -> dict[str, np.ndarray]:
    """The linear sweep in process, once for the module: the numbers every cluster must give."""
    return _sweep(tmp_path_factory.mktemp("linear"), LINEAR_SPEC, "here", "--in-process", "--chunk", "1000")


@pytest.fixture(scope="module")
def nonlinear_here(tmp_path_factory: pytest.TempPathFactory) -> dict[str, np.ndarray]:
    """The nonlinear sweep in process, in the chunks the cluster gets."""
    return _sweep(tmp_path_factory.mktemp("nonlinear"), NONLINEAR_SPEC, "here", "--in-process", "--chunk", "40")


def test_a_local_cluster_gives_the_in_process_numbers(tmp_path: Path, linear_here: dict[str, np.ndarray]) -> None:
    here = linear_here
    there = _sweep(tmp_path, LINEAR_SPEC, "there", "--n-workers", "2", "--chunk", "777")
    _same(here, there)
    assert here["radius_m"].size == 12_000
    meta = here["_meta"]
    assert json.loads(meta[b"viscospring.units"])["settling_time_s"] == "s"
    assert json.loads(meta[b"viscospring.spec"])["axes"][0]["field"] == "radius_m"


def test_a_bad_spec_is_one_line(tmp_path: Path) -> None:
    spec = tmp_path / "bad.json"
    spec.write_text(json.dumps({"axes": [{"field": "mass_kg", "from": 0.0, "to": 1.0, "count": 3}]}))
    result = subprocess.run(
        [sys.executable, "-m", "app", "sweep", str(spec), "--output", str(tmp_path / "x.parquet")], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "mass_kg = 0" in result.stderr


@pytest.fixture(scope="module")
def cluster() -> Iterator[tuple[str, list[subprocess.Popen]]]:
    dask = shutil.which("dask", path=str(BIN)) or shutil.which("dask")
    assert dask, "dask's command line is installed with the package"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = os.environ | {"PYTHONPATH": str(ROOT)}  # the workers import this checkout's package, installed or not
    common = {"cwd": ROOT, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env}
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **common)
    workers = [
        subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard", "--host", "127.0.0.1"], **common)
        for _ in range(2)
    ]
    from distributed import Client

    deadline = time.monotonic() + 60.0
    while True:
        try:
            with Client(address, timeout=5) as client:
                if len(client.scheduler_info()["workers"]) >= 2:
                    break
        except OSError:
            pass
        assert time.monotonic() < deadline, "the cluster did not come up"
        time.sleep(0.5)
    yield address, workers
    for process in [*workers, scheduler]:
        process.terminate()
    for process in [*workers, scheduler]:
        try:
            process.wait(timeout=CLUSTER_STOP_S)
        except subprocess.TimeoutExpired:  # a worker still closing its connections: nothing of it is needed any more
            process.kill()
            process.wait(timeout=20)


def test_a_real_cluster_gives_the_in_process_numbers(
    tmp_path: Path, cluster: tuple[str, list[subprocess.Popen]], linear_here: dict[str, np.ndarray]
) -> None:
    address, _ = cluster
    here = linear_here
    there = _sweep(tmp_path, LINEAR_SPEC, "there", "--scheduler", address, "--chunk", "500")
    _same(here, there)


def test_a_worker_killed_mid_run_is_survived(
    tmp_path: Path, cluster: tuple[str, list[subprocess.Popen]], nonlinear_here: dict[str, np.ndarray]
) -> None:
    """Thirty chunks of RK4 batches; one worker is killed once the run is under way: Dask retries its tasks on the other."""
    address, workers = cluster
    here = nonlinear_here
    spec_path = tmp_path / "killed.json"
    spec_path.write_text(json.dumps(NONLINEAR_SPEC))
    out = tmp_path / "killed.parquet"
    run = subprocess.Popen(
        [sys.executable, "-m", "app", "sweep", str(spec_path), "--output", str(out), "--quiet", "--scheduler", address, "--chunk", "40"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    time.sleep(3.0)  # the client has connected and the first chunks are running
    assert run.poll() is None, "the run ended before a worker could be killed: give it more work"
    workers[0].send_signal(signal.SIGKILL)
    _, err = run.communicate(timeout=300)
    assert run.returncode == 0, err[-3000:]
    table = pq.read_table(out)
    _same(here, {name: table[name].to_numpy(zero_copy_only=False) for name in table.column_names} | {"_meta": None})


def test_the_service_sends_its_sweeps_to_the_cluster(
    tmp_path: Path, cluster: tuple[str, list[subprocess.Popen]], make_app: Callable[..., Any]
) -> None:
    """With VISCOSPRING_DASK_SCHEDULER set, a nonlinear sweep over the in-process limit runs on the cluster, with the
    CLI's numbers; without it the same request is refused before it starts."""
    from app.web.sweep import MAX_NONLINEAR_SWEEP_CASES

    address, _ = cluster
    spec = {**NONLINEAR_SPEC, "base": NONLINEAR_SPEC["base"] | {"duration_s": 5.0}}
    spec["axes"] = [
        {"field": "drag_coefficient_cd", "from": 0.2, "to": 1.0, "count": 150},
        {"field": "mass_kg", "from": 0.1, "to": 2.0, "count": 150},
    ]
    assert MAX_NONLINEAR_SWEEP_CASES < 150 * 150
    here = _sweep(tmp_path, spec, "here", "--in-process")
    with contextlib.contextmanager(client_for)(make_app()) as alone:
        assert alone.post("/sweep", json=spec).status_code == 422
    service = make_app(dask_scheduler=address)
    try:
        with contextlib.contextmanager(client_for)(service) as client:
            answer = client.post("/sweep", json=spec, timeout=300.0)
            assert answer.status_code == 200, answer.text[:500]
    finally:
        service.state.compute.cluster.close()
    body = answer.json()
    for name in spec["metrics"]:
        served = np.array(body["metrics"][name], dtype=float).ravel()
        assert np.array_equal(served, here[name].astype(float), equal_nan=True), name


UNCERTAINTY_SPEC = {
    "base": {"radius_m": 0.01, "spring_constant_n_per_m": 10.0, "fluid": "glycerol_water", "duration_s": 5.0},
    "inputs": [
        {"field": "radius_m", "distribution": "normal", "std": 0.0001},
        {"field": "temperature_c", "distribution": "normal", "mean": 20.0, "std": 0.5},
    ],
    "samples": 1000,
    "sobol_samples": 128,
}


def test_an_uncertainty_study_on_a_cluster_is_the_services(
    tmp_path: Path, cluster: tuple[str, list[subprocess.Popen]], client: Any
) -> None:
    """The CLI's Parquet rows are the Monte Carlo samples, its metadata the /uncertainty answer, on a real cluster."""
    address, _ = cluster
    here = _sweep_kind(tmp_path, "uncertainty", UNCERTAINTY_SPEC, "there", "--scheduler", address, "--chunk", "300")
    served = client.post("/uncertainty", json=UNCERTAINTY_SPEC).json()
    meta = json.loads(here["_meta"][b"viscospring.uncertainty"])
    assert meta["sobol"] == served["sobol"]
    assert meta["metrics"] == served["metrics"]
    assert meta["bands"] == served["bands"]
    assert here["radius_m"].size == UNCERTAINTY_SPEC["samples"]


def test_the_services_uncertainty_on_the_cluster_is_its_own(
    cluster: tuple[str, list[subprocess.Popen]], make_app: Callable[..., Any]
) -> None:
    """/uncertainty with a cluster: the samples' metrics computed there, the same answer as in process."""
    address, _ = cluster
    with contextlib.contextmanager(client_for)(make_app()) as alone:
        here = alone.post("/uncertainty", json=UNCERTAINTY_SPEC).json()
    service = make_app(dask_scheduler=address)
    try:
        with contextlib.contextmanager(client_for)(service) as client:
            there = client.post("/uncertainty", json=UNCERTAINTY_SPEC, timeout=300.0).json()
    finally:
        service.state.compute.cluster.close()
    assert there["metrics"] == here["metrics"]
    assert there["bands"] == here["bands"]
    assert there["sobol"] == here["sobol"]
