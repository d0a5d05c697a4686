"""Every request's work is estimated before it starts: the estimate bounds what runs really cost, and refusals are cheap.

CPU is measured as process time around a run in this process, never as a wall-clock limit. The margins
are wide on purpose: the estimate is an upper bound (it must not fall far below the truth) that should
not be absurdly pessimistic either.

The cost model's figures were measured on a quiet machine. A process sharing its cores (a second job, another
test worker) runs slower per CPU second (caches, the sibling hyperthread), so each upper bound is scaled by the
slowdown measured in this process just before: two baseline runs, one of the compiled loops (RK4 on Stokes drag) and
one of SciPy's Python-level solvers (Radau), each its measured CPU time against the model's central estimate; the
larger of the two, never below 1. A quiet machine (both ratios under 1) keeps the bounds as they are; a model that
underprices a kind of run in proportion to its size still fails, since the baselines are small.
"""

from __future__ import annotations

import gc
import time
from typing import Any

import pytest

from app.model.fluids import load_fluid_table
from app.simulation.budget import WorkLimits
from app.simulation.cost import SAFETY
from app.simulation.errors import RefusedError
from app.solver import cancel_flag
from app.web.runs import compare_fluids_job, convergence_job, simulation_job
from app.web.schemas import CompareFluidsRequest, ConvergenceRequest, SimulationQuery
from app.web.warmup import warm_kernels

pytestmark = pytest.mark.slow

TABLE = load_fluid_table()
LIMITS = WorkLimits()
UNDER_ESTIMATE_FACTOR = 1.2  # a run may cost at most this much more than its estimate (the runtime headroom)...
UNDER_ESTIMATE_SLACK_S = 3e-3  # ... plus this, for the request path's own jitter
OVER_ESTIMATE_FACTOR = 200.0  # and the estimate may be at most this pessimistic (SciPy's implicit methods are the worst)
OVER_ESTIMATE_SLACK_S = 0.02
WORST_REPEATS = 2  # runs of about a second each: the lesser of two already leaves out a one-off disturbance
REFUSAL_CPU_S = 0.01  # a refused request is refused in under 10 ms, with nothing integrated
# Each about 0.05 s: long against the request path's own overhead, short against the suite. Two million RK4 steps, and
# Radau through five seconds of the default sphere in glycerin.
BASELINE_QUERIES = (
    {"methods": "rk4", "time_step_s": 1e-5, "duration_s": 20.0, "max_points": 10},
    {"fluid": "glycerin", "methods": "radau", "rtol": 1e-6, "duration_s": 5.0, "max_points": 10},
)


@pytest.fixture(scope="module", autouse=True)
def warm() -> None:
    """Kernels compiled (or loaded) as at the service's start, so that the CPU measured is the request's own."""
    warm_kernels()


def _cpu(fn: Any, repeats: int = 3) -> tuple[Any, float]:
    """The least process CPU time of ``repeats`` calls, the garbage collector held off.

    The least is the request's own cost: what a run measures beyond it comes from elsewhere in the test
    process (a collection of the whole suite's garbage, a server thread left by another module's fixture).
    """
    times = []
    result = None
    gc.collect()
    gc.disable()
    try:
        for _ in range(repeats):
            started = time.process_time()
            result = fn()
            times.append(time.process_time() - started)
    finally:
        gc.enable()
    return result, min(times)


def _slowdown() -> float:
    """How many times slower than the cost model's machine this process runs now (at least 1)."""
    ratios = [1.0]
    for query in BASELINE_QUERIES:
        job = simulation_job(SimulationQuery.model_validate(query), TABLE, "query", "", LIMITS)
        _, measured = _cpu(lambda job=job: job.work(cancel_flag()))
        ratios.append(measured / (job.cost.seconds / SAFETY))
    return max(ratios)


QUERIES = [
    {},
    {"fluid": "glycerin"},
    {"fluid": "honey", "methods": "euler,semi_implicit_euler,rk4,exact", "time_step_s": 1e-4, "duration_s": 20},
    {"fluid": "water", "drag": "quadratic", "methods": "rk4,rk45,dop853,reference", "time_step_s": 1e-3},
    {"fluid": "glycerin", "drag": "schiller_naumann", "methods": "rk4,reference", "time_step_s": 1e-4, "duration_s": 50},
    {"fluid": "water", "methods": "rk45,dop853", "rtol": 1e-12, "atol": 1e-15, "duration_s": 500},
    {"fluid": "glycerin", "methods": "radau,bdf,lsoda", "rtol": 1e-6, "duration_s": 10},
    {"fluid": "water", "methods": "radau", "rtol": 1e-8, "duration_s": 5},
    {"fluid": "olive_oil", "drag": "unsteady_stokes", "methods": "rk4,rk45,exact", "max_points": 10000, "duration_s": 20},
    {"mass_kg": 1e-5, "radius_m": 1e-3, "spring_constant_n_per_m": 1.0, "fluid": "honey", "methods": "rk45,radau", "duration_s": 100},
    {"fluid": "air", "methods": "euler,rk4,exact", "energy_terms": "true", "max_points": 10000, "duration_s": 200, "time_step_s": 1e-3},
    # a heavily overdamped run decays into subnormal numbers unless the loop flushes them: 8.5 s of CPU, estimated 0.35
    {
        "fluid": "custom",
        "viscosity_pa_s": 113.0,
        "density_kg_m3": 0.0,
        "mass_kg": 0.0366,
        "radius_m": 3.4e-5,
        "spring_constant_n_per_m": 0.769,
        "initial_velocity_m_per_s": 1.0,
        "methods": "rk4",
        "time_step_s": 1e-3,
        "duration_s": 1e4,
        "max_points": 10,
    },
]


@pytest.mark.parametrize("query", QUERIES, ids=[str(i) for i in range(len(QUERIES))])
def test_the_estimate_bounds_what_a_run_costs(query: dict[str, Any]) -> None:
    job = simulation_job(SimulationQuery.model_validate(query), TABLE, "query", "", LIMITS)
    slowdown = _slowdown()
    _, measured = _cpu(lambda: job.work(cancel_flag()))
    estimate = job.cost.seconds
    assert measured <= slowdown * (UNDER_ESTIMATE_FACTOR * estimate + UNDER_ESTIMATE_SLACK_S), (job.cost.parts, measured, slowdown)
    assert estimate <= OVER_ESTIMATE_FACTOR * measured + OVER_ESTIMATE_SLACK_S, (job.cost.parts, measured)


@pytest.mark.parametrize(
    "make",
    [
        lambda: convergence_job(ConvergenceRequest.model_validate({"fluid": "glycerin"}), TABLE, LIMITS),
        lambda: convergence_job(
            ConvergenceRequest.model_validate({"fluid": "water", "drag": "quadratic", "duration_s": 5.0}), TABLE, LIMITS
        ),
        lambda: compare_fluids_job(CompareFluidsRequest.model_validate({}), TABLE, LIMITS),
        lambda: compare_fluids_job(CompareFluidsRequest.model_validate({"drag": "schiller_naumann", "duration_s": 100.0}), TABLE, LIMITS),
    ],
    ids=["convergence-linear", "convergence-quadratic", "compare-linear", "compare-nonlinear"],
)
def test_the_studies_estimates_bound_their_cost(make: Any) -> None:
    job = make()
    slowdown = _slowdown()
    _, measured = _cpu(lambda: job.work(cancel_flag()))
    assert measured <= slowdown * (UNDER_ESTIMATE_FACTOR * job.cost.seconds + UNDER_ESTIMATE_SLACK_S), (job.cost.parts, measured, slowdown)
    assert job.cost.seconds <= OVER_ESTIMATE_FACTOR * measured + OVER_ESTIMATE_SLACK_S, (job.cost.parts, measured)


def _largest_valid(base: dict[str, Any], field: str, low: float, high: float) -> dict[str, Any]:
    """The request with ``field`` as large as the estimate allows (bisection in log scale)."""
    for _ in range(40):
        middle = (low * high) ** 0.5
        try:
            simulation_job(SimulationQuery.model_validate(base | {field: middle}), TABLE, "query", "", LIMITS)
            low = middle
        except RefusedError:
            high = middle
    return base | {field: low}


WORST_FAMILIES = [
    ({"methods": "euler,semi_implicit_euler,rk4", "max_points": 10, "time_step_s": 1e-5}, "duration_s", 1.0, 1e4),
    ({"methods": "rk4,reference", "drag": "schiller_naumann", "max_points": 10, "time_step_s": 1e-4}, "duration_s", 1.0, 1e4),
    ({"methods": "rk45,dop853", "rtol": 1e-12, "atol": 1e-15, "max_points": 10}, "duration_s", 1.0, 1e4),
    ({"methods": "radau,bdf,lsoda", "rtol": 1e-8, "atol": 1e-11, "max_points": 10}, "duration_s", 0.01, 1e4),
    ({"methods": "rk45", "mass_kg": 1e-6, "spring_constant_n_per_m": 1e6, "max_points": 10}, "duration_s", 0.01, 1e4),
]


@pytest.mark.parametrize(("base", "field", "low", "high"), WORST_FAMILIES, ids=[f[0]["methods"] for f in WORST_FAMILIES])
def test_the_worst_valid_request_of_a_kind_stays_within_the_budget(base: dict[str, Any], field: str, low: float, high: float) -> None:
    query = _largest_valid(base, field, low, high)
    job = simulation_job(SimulationQuery.model_validate(query), TABLE, "query", "", LIMITS)
    assert job.cost.seconds <= LIMITS.cpu_seconds
    slowdown = _slowdown()
    response, measured = _cpu(lambda: job.work(cancel_flag()), repeats=WORST_REPEATS)
    assert response.status_code == 200
    assert measured <= slowdown * (LIMITS.cpu_seconds * UNDER_ESTIMATE_FACTOR + 0.05), (query, job.cost.parts, measured, slowdown)
    assert len(response.body) < 5_000_000


@pytest.mark.parametrize(
    "query",
    [
        {"methods": "rk4", "duration_s": 1e4, "time_step_s": 1e-7},
        {"methods": "radau,bdf", "rtol": 1e-12, "atol": 1e-15, "duration_s": 1e4},
        {"methods": "rk4,reference", "drag": "quadratic", "duration_s": 1e4, "time_step_s": 1e-6},
        {"methods": "rk45", "mass_kg": 1e-6, "spring_constant_n_per_m": 1e6, "duration_s": 1e4},
    ],
    ids=["fixed", "implicit", "reference", "stiff"],
)
def test_a_request_over_the_budget_is_refused_at_once_naming_a_field(query: dict[str, Any]) -> None:
    def attempt() -> RefusedError:
        with pytest.raises(RefusedError) as refused:
            simulation_job(SimulationQuery.model_validate(query), TABLE, "query", "", LIMITS)
        return refused.value

    error, cpu = _cpu(attempt)
    assert cpu < REFUSAL_CPU_S
    assert error.kind == "work_limit"
    assert error.field in SimulationQuery.model_fields
    assert "limit is 1 s" in error.message
