"""Each drag law gets its own compiled kernels, and keeps them across restarts with a warm on-disk cache."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # each test starts Python processes that compile kernels

ROOT = Path(__file__).resolve().parents[1]

# One explicit Euler step from (x0, v0) gives the acceleration the compiled loop computed: a = (v1 - v0) / h.
SCRIPT = """
import json
from app import solver
from app.integrators.compiled import specialise
from app.integrators.fixed_step import LOOP_SIGNATURE, MEMORY_LOOP_SIGNATURE, fixed_step_loop, fixed_step_memory_loop
from app.model.drag import DRAG_LAWS
from app.model.drag.unsteady_stokes import basset_coefficient_kg_per_sqrt_s
from app.model.history import HistoryModes
from app.model.sphere import SphereOnSpring
from app.simulation.memory import integration_inputs

h, x0, v0 = 1e-3, 0.1, 0.3
plan = solver.plan_steps(h, h, 1, 1e-9)
out = {}
for name, law in DRAG_LAWS.items():
    s = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, x0, v0, drag_law=law)
    params, z0, v_start = integration_inputs(s, 1.0 / h, h)
    run = solver.integrate_fixed(solver.EULER, s.dynamics, params, x0, v_start, plan, 1e6, None, z0)
    force, inertia = float(s.drag_force_n(v_start)), s.effective_mass_kg
    if law.has_memory:  # at 0+ every mode holds the start velocity: the history force is beta (w_0 + sum w_j) v, its core an inertia
        modes, beta = HistoryModes(1.0 / h, h), basset_coefficient_kg_per_sqrt_s(s)
        force += beta * (modes.constant_per_sqrt_s + modes.weights.sum()) * v_start
        inertia += beta * modes.near_field_s
    model = (-10.0 * x0 - force + s.net_weight_n) / inertia
    loop = (fixed_step_memory_loop, MEMORY_LOOP_SIGNATURE) if law.has_memory else (fixed_step_loop, LOOP_SIGNATURE)
    kernel = specialise(*loop, s.dynamics)
    out[name] = {"kernel": (run.final_v - v_start) / h, "model": model, "cache_hits": sum(kernel.stats.cache_hits.values())}
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def two_starts(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict]:
    """The script run twice in fresh processes sharing one empty numba cache directory."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path_factory.mktemp("numba-cache"))}
    runs = []
    for _ in range(2):
        result = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, result.stderr[-2000:]
        runs.append(json.loads(result.stdout.strip().splitlines()[-1]))
    return runs[0], runs[1]


def test_every_law_computes_its_own_force_cold_and_warm(two_starts: tuple[dict, dict]) -> None:
    for run in two_starts:
        for name, entry in run.items():
            assert entry["kernel"] == pytest.approx(entry["model"], rel=1e-11, abs=1e-12), name
    accelerations = [entry["model"] for entry in two_starts[1].values()]
    assert len({round(a, 9) for a in accelerations}) >= 3  # the laws do differ here, so a shared kernel would show


def test_the_second_start_loads_every_kernel_from_the_cache(two_starts: tuple[dict, dict]) -> None:
    cold, warm = two_starts
    assert all(entry["cache_hits"] == 0 for entry in cold.values())
    assert all(entry["cache_hits"] >= 1 for entry in warm.values())


DAMAGED_START = """
import logging, sys
logging.basicConfig(stream=sys.stderr, level=logging.WARNING, format="%(message)s")
from app import solver
from app.model.drag import DRAG_LAWS
from app.model.sphere import SphereOnSpring
s = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1, drag_law=DRAG_LAWS["quadratic"])
plan = solver.plan_steps(1.0, 0.01, 10, 1e-9)
print(solver.integrate_fixed(solver.RK4, s.dynamics, s.acceleration_parameters, 0.1, 0.0, plan, 1e6).final_x)
"""


def test_a_damaged_cache_is_rebuilt_elsewhere_not_a_traceback(tmp_path: Path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    first = subprocess.run([sys.executable, "-c", DAMAGED_START], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr[-2000:]
    damaged = list(tmp_path.rglob("*.nbi")) + list(tmp_path.rglob("*.nbc"))
    assert damaged
    for path in damaged:
        path.write_bytes(path.read_bytes()[:20])  # truncated, as a full disk or a killed copy leaves it
    second = subprocess.run([sys.executable, "-c", DAMAGED_START], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert second.returncode == 0, second.stderr[-2000:]
    assert second.stdout == first.stdout
    assert "Traceback" not in second.stderr
    assert "is damaged" in second.stderr


def test_a_changed_module_constant_gets_new_kernels() -> None:
    """Numba freezes a global number into the kernel; the digest that names the kernel must see it change."""
    from app.integrators.compiled import Dynamics

    source = "def acceleration(t, x, v, p):\n    return -LIMIT * x\n"
    digests = []
    for limit in (1.0, 2.0, 2.0):
        scope: dict = {"LIMIT": limit}
        exec(source, scope)  # the same code, read in a module whose constant differs
        digests.append(Dynamics("probe", scope["acceleration"]).digest)
    assert digests[0] != digests[1]
    assert digests[1] == digests[2]
