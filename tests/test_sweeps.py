"""Sweeps: the closed-form response metrics against brute-force sampling and against the model's own system, case by
case; chunks against the whole; the endpoint's shape, bounds and refusals."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from app.model.closed_form import free_motion, peak_speeds
from app.model.containers import CONTAINERS, Placement
from app.model.drag import DRAG_LAWS
from app.model.linear_response import response_metrics
from app.model.sphere import Orientation, SphereOnSpring
from app.simulation.sweeps import METRICS, Axis, SweepPlan, run

BASE = SphereOnSpring(
    mass_kg=0.5, radius_m=0.05, spring_constant_n_per_m=10.0, viscosity_pa_s=1e-3, fluid_density_kg_m3=1000.0, initial_position_m=0.1
)


def _random_oscillators(n: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    x0, v0 = rng.uniform(-1, 1, n), rng.uniform(-3, 3, n)
    v0[: n // 8] = 0.0  # released from rest
    x0[n // 8 : n // 4] = 0.0  # kicked from equilibrium
    w0 = np.exp(rng.uniform(math.log(0.5), math.log(20.0), n))
    zeta = np.exp(rng.uniform(math.log(0.01), math.log(5.0), n))
    zeta[n // 4 : n // 4 + 10] = 1.0  # critically damped
    return x0, v0, zeta * w0, w0


def test_the_closed_form_metrics_match_a_fine_sampling() -> None:
    """100 oscillators, every regime: final position, peak speed, overshoot and settling time against the closed form
    sampled every 0.125 ms (the sampled settling time is the last sample outside the band: within one sample)."""
    x0, v0, gamma, w0 = _random_oscillators(100, seed=1)
    duration, step = 50.0, 1.25e-4
    out = response_metrics(duration, x0, v0, gamma, w0, 0.02)
    t = np.arange(0.0, duration + step / 2, step)
    peaks = peak_speeds(duration, x0, v0, gamma, w0)
    for i in range(x0.size):
        x, v = free_motion(t, x0[i], v0[i], gamma[i], w0[i])
        turns = np.nonzero(np.diff(np.sign(v)))[0]
        amplitude = max(abs(x0[i]), abs(x[turns[0]]) if turns.size else 0.0)
        outside = np.nonzero(np.abs(x) > 0.02 * amplitude)[0]
        side = np.sign(x0[i]) if x0[i] != 0.0 else np.sign(v0[i])
        assert out[i, 0] == pytest.approx(x[-1], abs=1e-12)
        assert out[i, 1] == pytest.approx(peaks[i], rel=1e-9)
        assert out[i, 2] == pytest.approx(max(0.0, float(np.max(-side * x))), abs=1e-6 * amplitude)
        last = t[outside[-1]] if outside.size else 0.0
        if math.isinf(out[i, 3]):
            assert last > duration - 2 * math.pi / w0[i] - 1.0  # still outside near the end: not settled within the run
        else:
            assert out[i, 3] == pytest.approx(last, abs=2 * step)


SYSTEMS = [
    BASE,
    dataclasses.replace(BASE, orientation=Orientation.VERTICAL, added_mass=True, spring_mass_kg=0.05),
    dataclasses.replace(BASE, container=Placement(CONTAINERS["cylinder"], 0.2), initial_velocity_m_per_s=0.3),
]


@pytest.mark.parametrize("base", SYSTEMS, ids=["horizontal", "vertical with added and spring mass", "in a tank, kicked"])
def test_each_case_is_the_models_own_system(base: SphereOnSpring) -> None:
    """The sweep's affine coefficients per radius against a SphereOnSpring built for every case."""
    plan = SweepPlan(
        base, (Axis("radius_m", np.linspace(0.01, 0.1, 7)), Axis("viscosity_pa_s", np.logspace(-3, 2, 9))), tuple(METRICS), 10.0
    )
    result = run(plan, 10)
    i = 0
    for radius in plan.axes[0].values:
        for eta in plan.axes[1].values:
            system = dataclasses.replace(base, radius_m=float(radius), viscosity_pa_s=float(eta))
            assert result["damping_ratio"][i] == pytest.approx(system.damping_ratio, rel=1e-12)
            assert result["regime"][i] == system.regime.value
            assert result["natural_frequency_hz"][i] == pytest.approx(system.natural_angular_frequency_rad_per_s / (2 * math.pi), rel=1e-12)
            assert result["final_position_m"][i] == pytest.approx(float(system.exact(10.0)[0]), rel=1e-9, abs=1e-13)
            reynolds = system.reynolds_number(system.peak_speed_m_per_s(10.0))
            assert result["max_reynolds_number"][i] == pytest.approx(reynolds, rel=1e-8)
            period = system.damped_period_s
            assert (math.isnan(result["damped_period_s"][i]) and period is None) or result["damped_period_s"][i] == pytest.approx(period)
            i += 1


def test_chunks_give_the_whole_bit_for_bit() -> None:
    plan = SweepPlan(
        BASE, (Axis("mass_kg", np.linspace(0.1, 2, 13)), Axis("spring_constant_n_per_m", np.logspace(0, 2, 11))), tuple(METRICS), 5.0
    )
    whole = run(plan, plan.cases)
    pieces = run(plan, 7)
    for name in plan.metrics:
        assert np.array_equal(whole[name], pieces[name], equal_nan=whole[name].dtype.kind == "f"), name


def test_a_nonlinear_law_runs_in_the_compiled_batch() -> None:
    """Quadratic drag: each case's final position is what a single compiled RK4 run of that case gives."""
    from app import solver
    from app.simulation.studies import batch_steps

    quadratic = dataclasses.replace(BASE, drag_law=DRAG_LAWS["quadratic"])
    plan = SweepPlan(quadratic, (Axis("drag_coefficient_cd", np.linspace(0.2, 1.0, 5)),), ("final_position_m", "settling_time_s"), 5.0)
    result = run(plan, 2)
    for cd, x in zip(plan.axes[0].values, result["final_position_m"], strict=True):
        system = dataclasses.replace(quadratic, drag_coefficient_cd=float(cd))
        h = float(batch_steps([system], 5.0)[0][0])
        steps = solver.plan_steps(5.0, h, 1, 1e-9)
        alone = solver.integrate_fixed(solver.RK4, system.dynamics, system.acceleration_parameters, 0.1, 0.0, steps, 1e9)
        assert x == pytest.approx(alone.x[-1], rel=1e-12)


def test_the_batch_watches_settling_and_overshoot_as_the_closed_form_gives_them() -> None:
    """Stokes drag run through the compiled RK4 batch (not its closed form): its watched settling time and overshoot
    against the closed-form kernel's, within what its step resolves (the band crossing is interpolated linearly)."""
    from app import solver
    from app.simulation.studies import batch_steps

    systems = [
        dataclasses.replace(BASE, viscosity_pa_s=eta, initial_velocity_m_per_s=v0)
        for eta in (0.01, 0.3, 2.0, 20.0)
        for v0 in (0.0, 0.4, -0.4)
    ]
    h, _, _ = batch_steps(systems, 20.0)
    params = np.array([s.acceleration_parameters for s in systems])
    x0 = np.array([s.initial_position_m for s in systems])
    v0 = np.array([s.initial_velocity_m_per_s for s in systems])
    centre = np.array([s.equilibrium_position_m for s in systems])
    batch = solver.integrate_fixed_batch(solver.RK4, BASE.dynamics, params, x0, v0, 20.0, h, 1e9, None, centre, 0.02)
    gamma = np.array([s.effective_damping_kg_per_s / (2 * s.effective_mass_kg) for s in systems])
    w0 = np.array([s.natural_angular_frequency_rad_per_s for s in systems])
    exact = response_metrics(20.0, x0 - centre, v0, gamma, w0, 0.02)
    for i, system in enumerate(systems):
        if math.isinf(exact[i, 3]):
            assert math.isinf(batch.settling_time[i])
        else:
            assert batch.settling_time[i] == pytest.approx(exact[i, 3], abs=2 * h[i]), system
        assert batch.overshoot[i] == pytest.approx(exact[i, 2], rel=1e-3, abs=1e-9)


# --- POST /sweep ------------------------------------------------------------------------------------------

from typing import Any, get_args  # noqa: E402

from app.simulation.sweeps import AXIS_FIELDS  # noqa: E402
from app.web.sweep import MAX_SWEEP_ANSWER_VALUES, MetricName, SweepField  # noqa: E402

from conftest import InProcessClient  # noqa: E402

MAP = {
    "base": {"mass_kg": 0.5, "radius_m": 0.05, "spring_constant_n_per_m": 10.0, "fluid": "glycerin", "added_mass": True},
    "axes": [
        {"field": "radius_m", "from": 0.01, "to": 0.1, "count": 4},
        {"field": "viscosity_pa_s", "values": [0.001, 0.1, 10.0]},
    ],
}


def test_the_schemas_choices_are_the_engines() -> None:
    assert set(get_args(SweepField)) == set(AXIS_FIELDS)
    assert list(get_args(MetricName)) == list(METRICS)


def test_the_answer_is_shaped_like_the_axes_and_is_each_cases_own(client: InProcessClient) -> None:
    answer = client.post("/sweep", json=MAP).json()
    assert answer["shape"] == [4, 3]
    assert answer["axes"][0]["values"] == pytest.approx([0.01, 0.04, 0.07, 0.1])
    fluid = answer["parameters"]["fluid"]
    assert fluid["id"] == "custom"  # a viscosity axis on a table fluid: custom, with the table's density
    assert fluid["density_kg_m3"] == 1261.0
    for i, radius in enumerate(answer["axes"][0]["values"]):
        for j, eta in enumerate(answer["axes"][1]["values"]):
            system = dataclasses.replace(BASE, radius_m=radius, viscosity_pa_s=eta, fluid_density_kg_m3=1261.0, added_mass=True)
            assert answer["metrics"]["damping_ratio"][i][j] == pytest.approx(system.damping_ratio, rel=1e-12)
            assert answer["metrics"]["regime"][i][j] == system.regime.value
    assert answer["units"]["settling_time_s"] == "s"


def test_a_temperature_and_fraction_map_takes_the_fluids_model(client: InProcessClient) -> None:
    body = {
        "base": {"fluid": "glycerol_water"},
        "axes": [{"field": "temperature_c", "values": [10.0, 50.0]}, {"field": "mass_fraction", "values": [0.2, 0.9]}],
        "metrics": ["damping_ratio"],
    }
    zeta = client.post("/sweep", json=body).json()["metrics"]["damping_ratio"]
    for i, t in enumerate((10.0, 50.0)):
        for j, w in enumerate((0.2, 0.9)):
            fluid = client.get(f"/fluids/glycerol_water?temperature_c={t}&mass_fraction={w}").json()
            system = dataclasses.replace(BASE, viscosity_pa_s=fluid["viscosity_pa_s"], fluid_density_kg_m3=fluid["density_kg_m3"])
            assert zeta[i][j] == pytest.approx(system.damping_ratio, rel=1e-12)


CUSTOM = {"fluid": "custom", "viscosity_pa_s": 1.0, "density_kg_m3": 1000.0}
BIG_AXIS = {"from": 0.5, "to": 5.0, "count": 1000}


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"axes": [{"field": "mass_kg", "from": 0.0, "to": 1.0, "count": 3}]}, "axes.0", "mass_kg = 0"),
        ({"axes": [{"field": "temperature_c", "values": [20.0, 150.0]}]}, "axes.0", "temperature_c = 150"),
        ({"base": {"drag": "auto"}, "axes": [{"field": "mass_kg", "values": [1.0]}]}, "base.drag", "name the law"),
        ({"base": {"drag": "unsteady_stokes"}, "axes": [{"field": "mass_kg", "values": [1.0]}]}, "base.drag", "history force"),
        ({"base": CUSTOM, "axes": [{"field": "temperature_c", "values": [20.0]}]}, "axes.0", "table fluid only"),
        ({"axes": [BIG_AXIS | {"field": "mass_kg"}, BIG_AXIS | {"field": "spring_constant_n_per_m"}]}, "axes", "numbers in the answer"),
    ],
)
def test_a_sweep_that_cannot_run_is_a_422_naming_the_field(client: InProcessClient, change: dict[str, Any], field: str, words: str) -> None:
    body = {"base": {"fluid": "water"}} | change
    response = client.post("/sweep", json=body)
    assert response.status_code == 422, response.text
    detail = response.json()["detail"][0]
    assert detail["loc"][-1] == field
    assert words in detail["msg"]
    assert MAX_SWEEP_ANSWER_VALUES >= 200 * 200 * 8  # a 200 x 200 map of every metric fits one answer
