"""The Basset-Boussinesq-Oseen law: its exact motion against mpmath's Laplace inversion, its history modes, and the integrators."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from app.model.basset import BassetOscillator
from app.model.drag import DRAG_LAWS as LAWS
from app.model.history import HistoryModes
from app.model.sphere import SphereOnSpring
from app.simulation.errors import RefusedError
from app.simulation.run import Numerics, simulate
from app.simulation.studies import compare_fluids

FLUIDS = {"water": (1.0016e-3, 998.21), "glycerin": (1.412, 1261.0), "honey": (6.9, 1420.0)}
BBO = LAWS["unsteady_stokes"]


def bbo(fluid: tuple[float, float], mass: float = 0.5, radius: float = 0.05, k: float = 10.0, **kw) -> SphereOnSpring:
    return SphereOnSpring(mass, radius, k, fluid[0], fluid[1], kw.pop("x0", 0.1), kw.pop("v0", 0.0), drag_law=BBO, **kw)


def transform(osc: BassetOscillator, y0: float, v0: float):
    """``Y(s)`` of the impulsive-start equation, written from the equation itself (not from the oscillator's code)."""
    m, c, b, k = (mpmath.mpf(v) for v in (osc.inertia_kg, osc.damping_kg_per_s, osc.history_kg_per_sqrt_s, osc.stiffness_n_per_m))

    def y(s):
        # L[M y'' + c y' + (b/sqrt(pi)) int_{0-} y''/sqrt(t-s) + k y] with y(0) = y0, y'(0+) = v0 and the jump at 0-:
        # L[y''] from 0- = s^2 Y - s y0 (the jump v0 is inside); L[t^(-1/2)] = sqrt(pi/s)
        sq = mpmath.sqrt(s)
        return ((m * s + c + b * sq) * y0 + m * v0) / (m * s * s + b * s * sq + c * s + k)

    return y


CASES = [
    ("water", 0.5, 0.05, 10.0, 0.1, 0.0),
    ("glycerin", 0.5, 0.05, 10.0, 0.1, 0.0),
    ("honey", 0.5, 0.05, 10.0, 0.1, 0.0),
    ("glycerin", 0.01, 0.01, 0.1, 0.1, 0.0),  # Stokes would be overdamped here (zeta 3.7)
    ("glycerin", 0.5, 0.05, 10.0, 0.0, 0.3),  # released with a velocity: the impulsive start
    ("honey", 0.02, 0.02, 50.0, 0.05, -0.2),
]


@pytest.mark.parametrize(("fluid", "mass", "radius", "k", "x0", "v0"), CASES)
def test_exact_motion_matches_mpmath_talbot_and_dehoog(fluid: str, mass: float, radius: float, k: float, x0: float, v0: float) -> None:
    system = bbo(FLUIDS[fluid], mass, radius, k, x0=x0, v0=v0)
    osc = system.drag_state.model
    times = np.array([0.003, 0.05, 0.4, 1.7, 6.0, 10.0])
    y, _ = osc.motion(times, x0, v0)
    amplitude = system.amplitude_scale_m
    f = transform(osc, x0, v0)
    with mpmath.workdps(30):
        for t, ours in zip(times, y, strict=True):
            for method in ("talbot", "dehoog"):
                theirs = float(mpmath.invertlaplace(f, t, method=method))
                assert abs(ours - theirs) <= 1e-9 * amplitude, (fluid, t, method, ours, theirs)


def test_velocity_is_the_derivative_of_the_position() -> None:
    osc = bbo(FLUIDS["glycerin"], v0=0.2).drag_state.model
    t = np.linspace(0.5, 9.5, 19)
    h = 1e-5
    y_plus, _ = osc.motion(t + h, 0.1, 0.2)
    y_minus, _ = osc.motion(t - h, 0.1, 0.2)
    _, v = osc.motion(t, 0.1, 0.2)
    np.testing.assert_allclose(v, (y_plus - y_minus) / (2 * h), atol=1e-8)


def test_the_motion_starts_from_its_initial_state_and_ends_in_the_algebraic_tail() -> None:
    osc = bbo(FLUIDS["honey"], v0=0.05).drag_state.model
    y, v = osc.motion(np.array([1e-9, 1e-7]), 0.1, 0.05)
    assert y[0] == pytest.approx(0.1, abs=1e-9)
    assert v[0] == pytest.approx(0.05, rel=1e-3)
    # long after the pole pair has decayed, y ~ C t^(-3/2): doubling t divides y by 2^1.5
    late = osc.motion(np.array([400.0, 800.0]), 0.1, 0.0)[0]
    assert late[0] / late[1] == pytest.approx(2**1.5, rel=0.02)


def test_added_mass_is_the_potential_flows_and_the_regime_comes_from_the_pole_pair() -> None:
    # the single-frequency model gave 0.193 kg here, and 224 kg at 100 Pa s
    for eta in (1.412, 100.0):
        s = bbo((eta, 1261.0), 0.01, 0.01, 0.1)
        assert s.added_mass_kg == pytest.approx(0.5 * 1261.0 * 4 / 3 * math.pi * 0.01**3, rel=1e-12)
        pole = s.eigenvalues_per_s[0]
        z = np.sqrt(complex(pole))
        osc = s.drag_state.model
        residual = osc.inertia_kg * z**4 + osc.history_kg_per_sqrt_s * z**3 + osc.damping_kg_per_s * z**2 + osc.stiffness_n_per_m
        assert abs(residual) <= 1e-10 * osc.stiffness_n_per_m
        assert s.damping_ratio == pytest.approx(-pole.real / abs(pole), rel=1e-12)
        # Stokes drag would overdamp this sphere (zeta 3.7); the pair (zeta 0.98) decays before a cycle: overdamped
        assert s.damping_ratio > 0.9
        assert s.regime.value == "overdamped"
        assert s.damped_angular_frequency_rad_per_s is None
    out = simulate(bbo((1.412, 1261.0), 0.01, 0.01, 0.1), Numerics(10.0, 0.01, ("exact",), 1e-6, 1e-9, 101))
    assert any("creeps back" in w and "t^(-3/2)" in w for w in out["warnings"])
    oscillating = bbo(FLUIDS["glycerin"])  # the default sphere: pair zeta 0.45
    pole = oscillating.eigenvalues_per_s[0]
    assert oscillating.regime.value == "underdamped"
    assert oscillating.damped_angular_frequency_rad_per_s == pytest.approx(abs(pole.imag), rel=1e-12)


def test_the_default_sphere_in_water_oscillates_at_the_pairs_frequency() -> None:
    s = bbo(FLUIDS["water"])
    x = s.exact(np.linspace(0.0, 10.0, 20001))[0]
    crossings = np.flatnonzero(np.diff(np.sign(x)) != 0)
    period = 2 * (crossings[-1] - crossings[0]) / (len(crossings) - 1) * 10.0 / 20000
    assert period == pytest.approx(s.damped_period_s, rel=2e-3)


@pytest.mark.parametrize(("rate", "horizon"), [(1e2, 10.0), (1e3, 10.0), (1e5, 100.0), (10.0, 1.0)])
def test_the_kernels_modes_reproduce_one_over_sqrt_u(rate: float, horizon: float) -> None:
    modes = HistoryModes(rate, horizon)
    top = modes.top_rate_per_s  # the rate asked for, at least 1 / horizon
    assert top >= rate
    u = np.geomspace(10.0 / top, horizon, 4000)
    assert np.max(np.abs(modes.kernel(u) * np.sqrt(u) - 1.0)) < 7e-5
    # the core left out is the integral of what the modes miss near u = 0: about (2/sqrt(pi)) a_top^(-1/2), never negative
    assert modes.near_field_s == pytest.approx(2 / math.sqrt(math.pi) / math.sqrt(top), rel=0.5)


@pytest.mark.parametrize("fluid", list(FLUIDS))
def test_fixed_step_methods_follow_the_exact_motion(fluid: str) -> None:
    system = bbo(FLUIDS[fluid])
    first_order = []
    for h, rk4_bound in ((0.01, 1e-3), (0.001, 1e-4)):  # the 1e-2 and 1e-3, with room to spare (measured up to 5e-4 and 1.4e-5)
        out = simulate(system, Numerics(10.0, h, ("rk4", "semi_implicit_euler", "exact"), 1e-6, 1e-9, 2001))
        amplitude = np.max(np.abs(out["results"]["exact"]["x_m"]))
        assert out["results"]["rk4"]["max_abs_error_m"] <= rk4_bound * amplitude
        first_order.append(out["results"]["semi_implicit_euler"]["max_abs_error_m"])
    assert first_order[0] / first_order[1] > 5  # a tenth of the step, about a tenth of the error


def test_without_the_near_field_inertia_the_phase_drifts() -> None:
    """The core of the kernel the steps cannot resolve matters: leaving its inertia out shifts the phase in water."""
    from app import solver
    from app.simulation.memory import integration_inputs

    system = bbo(FLUIDS["water"])
    plan = solver.plan_steps(10.0, 0.01, 1001, 1e-9)
    params, z0, _ = integration_inputs(system, 100.0, 10.0)
    modes = HistoryModes(100.0, 10.0)
    beta = 6 * 0.05**2 * math.sqrt(math.pi * FLUIDS["water"][0] * FLUIDS["water"][1])
    scale = (system.effective_mass_kg + beta * modes.near_field_s) / system.effective_mass_kg
    bare = params.copy()
    bare[: 3 + modes.weights.size] *= scale  # the same system with the core's inertia removed
    truth = system.exact(plan.sample_times)[0]
    with_core = solver.integrate_fixed(solver.RK4, system.dynamics, params, 0.1, 0.0, plan, 1e6, None, z0).x
    without = solver.integrate_fixed(solver.RK4, system.dynamics, bare, 0.1, 0.0, plan, 1e6, None, z0).x
    assert np.max(np.abs(with_core - truth)) < 1e-3 * 0.1
    assert np.max(np.abs(without - truth)) > 10 * np.max(np.abs(with_core - truth))


@pytest.mark.parametrize("method", ["rk45", "dop853", "radau", "bdf", "lsoda"])
def test_adaptive_methods_follow_the_exact_motion(method: str) -> None:
    out = simulate(bbo(FLUIDS["glycerin"]), Numerics(10.0, 0.01, (method, "exact"), 1e-6, 1e-9, 1001))
    assert out["results"][method]["max_abs_error_m"] <= 1e-4 * 0.1


def test_an_explicit_pair_is_refused_where_the_history_modes_make_it_stiff() -> None:
    with pytest.raises(RefusedError) as refused:
        simulate(bbo(FLUIDS["water"]), Numerics(10.0, 0.01, ("rk45",), 1e-10, 1e-13, 1001))
    assert refused.value.field == "methods"
    assert "history force's fastest mode" in refused.value.message
    assert "radau" in refused.value.message


def test_without_viscosity_or_density_the_law_is_the_classical_oscillator() -> None:
    inviscid = bbo((0.0, 1000.0))
    assert inviscid.drag_state.model is None
    assert inviscid.damping_ratio == 0.0
    x, _ = inviscid.exact(np.array([1.0]))
    w0 = math.sqrt(10.0 / inviscid.effective_mass_kg)
    assert x[0] == pytest.approx(0.1 * math.cos(w0), rel=1e-12)
    out = simulate(bbo((1.0, 0.0)), Numerics(5.0, 0.01, ("rk4", "exact"), 1e-6, 1e-9, 501))
    assert out["results"]["rk4"]["max_abs_error_m"] < 1e-8


def test_vertical_spring_settles_at_the_buoyant_equilibrium() -> None:
    from app.model.sphere import Orientation

    s = bbo(FLUIDS["glycerin"], orientation=Orientation.VERTICAL)
    x_eq = s.equilibrium_position_m
    x_end = s.exact(np.array([200.0]))[0][0]
    assert abs(x_end - x_eq) < 1e-3 * abs(0.1 - x_eq)
    out = simulate(s, Numerics(10.0, 0.01, ("rk4", "exact"), 1e-6, 1e-9, 1001))
    assert out["results"]["rk4"]["max_abs_error_m"] <= 1e-3 * abs(0.1 - x_eq)


def test_compare_fluids_uses_each_fluids_exact_motion() -> None:
    template = bbo(FLUIDS["water"])
    rows, _ = compare_fluids(template, [(name, eta, rho) for name, (eta, rho) in FLUIDS.items()], 10.0)
    for row, (eta, rho) in zip(rows, FLUIDS.values(), strict=True):
        alone = bbo((eta, rho))
        assert row["final_position_m"] == pytest.approx(float(alone.exact(10.0)[0]), rel=1e-12)
        assert row["damping_ratio"] == pytest.approx(alone.damping_ratio, rel=1e-12)


def test_the_default_accuracy_study_fits_the_budget_by_trimming_the_stiff_rungs() -> None:
    from app.simulation.budget import WorkLimits
    from app.simulation.studies import DEFAULT_TOLERANCES, convergence, convergence_plan

    system = bbo(FLUIDS["glycerin"])
    methods = ["euler", "semi_implicit_euler", "rk4", "rk45", "dop853"]
    assert convergence_plan(system, 10.0, methods, None, None, WorkLimits()).seconds <= WorkLimits().cpu_seconds
    out = convergence(system, 10.0, methods, None, None)
    for name in ("rk45", "dop853"):
        ladder = [rung["rtol"] for rung in out["results"][name]["rungs"]]
        assert 3 <= len(ladder) < len(DEFAULT_TOLERANCES)
        assert ladder == list(DEFAULT_TOLERANCES[: len(ladder)])  # the loosest rungs are kept
    # the kernel's core is resolved to one step: every fixed-step method converges at about first order
    for name in ("euler", "semi_implicit_euler", "rk4"):
        assert 0.9 <= out["results"][name]["fitted_order"] <= 2.0
    with pytest.raises(RefusedError):  # a ladder given explicitly is run as given, or refused
        convergence(system, 10.0, ["rk45"], None, [1e-10])


@pytest.mark.parametrize("fluid", ["water", "honey"])
def test_a_sphere_released_moving_follows_the_impulsive_start_in_both_derivations(fluid: str) -> None:
    """The modes start at g_j(0) = v0 (the jump of v inside the history integral); the transform has M v0 in its
    numerator. Two derivations of one convention: the integrators and the exact motion must agree."""
    system = bbo(FLUIDS[fluid], x0=0.0, v0=0.3)
    for h, bound in ((0.01, 1e-2), (0.001, 1e-3)):  # the bounds (measured 5e-4 and 1e-5 in water, 6e-3 and 2e-4 in honey)
        out = simulate(system, Numerics(10.0, h, ("rk4", "exact"), 1e-6, 1e-9, 1001))
        amplitude = np.max(np.abs(out["results"]["exact"]["x_m"]))
        assert out["results"]["rk4"]["max_abs_error_m"] <= bound * amplitude
    assert out["results"]["rk4"]["v_m_per_s"][0] == 0.3  # the state at t = 0 is the request's
    # started at v0 itself, the modes' run misses the momentum the kernel's core takes at once: 3-10 % off in honey
    from app import solver
    from app.simulation.memory import integration_inputs

    params, z0, _ = integration_inputs(system, 1000.0, 10.0)
    plan = solver.plan_steps(10.0, 0.001, 1001, 1e-9)
    wrong = solver.integrate_fixed(solver.RK4, system.dynamics, params, 0.0, 0.3, plan, 1e6, None, np.full_like(z0, 0.3))
    assert np.max(np.abs(wrong.x - out["results"]["exact"]["x_m"])) > 30 * out["results"]["rk4"]["max_abs_error_m"]


def test_a_step_longer_than_the_run_keeps_the_history_inertia_positive() -> None:
    """time_step_s above duration_s: the plan's step is the run, and the modes still reach far below it."""
    out = simulate(bbo(FLUIDS["honey"]), Numerics(0.001, 10.0, ("rk4", "exact"), 1e-6, 1e-9, 11))
    exact, rk4 = out["results"]["exact"], out["results"]["rk4"]
    assert np.sign(rk4["final"]["v_m_per_s"]) == np.sign(exact["final"]["v_m_per_s"])
    assert rk4["final_abs_error_m"] < 0.05 * abs(0.1 - exact["final"]["x_m"])  # one step through the start: a few per cent


@pytest.mark.parametrize(
    ("m", "r", "k", "eta", "rho"),
    [
        (0.5, 0.05, 10.0, 1e6, 1000.0),  # bitumen-like: the slow mode lies on the cut
        (1.7e-4, 1.1e-5, 2e-4, 1.8, 0.011),  # Stokes zeta about 1 with a weak history force
        (1.18e-6, 4.77e-5, 0.0389, 3.26, 8.35),
    ],
)
def test_overdamped_and_near_critical_systems_match_mpmath(m: float, r: float, k: float, eta: float, rho: float) -> None:
    """Systems whose roots lie on or near the cut, or nearly coincide: the closed form keeps its accuracy."""
    system = bbo((eta, rho), m, r, k)
    osc = system.drag_state.model
    times = np.array([0.01, 0.3, 3.0])
    y, _ = osc.motion(times, 0.1, 0.0)
    f = transform(osc, 0.1, 0.0)
    with mpmath.workdps(30):
        for t, ours in zip(times, y, strict=True):
            assert abs(ours - float(mpmath.invertlaplace(f, t, method="dehoog"))) <= 1e-10 * 0.1


def test_every_method_reports_the_requested_start_velocity() -> None:
    out = simulate(bbo(FLUIDS["honey"], x0=0.0, v0=0.3), Numerics(2.0, 0.01, ("rk4", "radau", "exact"), 1e-6, 1e-9, 201))
    assert {name: result["v_m_per_s"][0] for name, result in out["results"].items()} == dict.fromkeys(out["results"], 0.3)
