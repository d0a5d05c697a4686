"""Integrators: tableau checks, the paper's formulas, observed order, tolerances, energy, stability."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.linalg import expm

from app import solver
from app.integrators import compiled, embedded, fixed_step
from app.simulation import methods
from app.web import schemas

W0 = math.sqrt(20.0)  # k/m = 10 / 0.5


def damped_oscillator(t, x, v, p):  # noqa: ARG001
    """x'' = -p0 x - p1 v."""
    return -p[0] * x - p[1] * v


oscillator = solver.Dynamics("test_oscillator", damped_oscillator)


def exact(params: np.ndarray, x0: float, v0: float, t: float) -> np.ndarray:
    jac = np.array([[0.0, 1.0], [-params[0], -params[1]]])
    return expm(jac * t) @ np.array([x0, v0])


def run_fixed(
    name: str,
    h: float,
    duration: float = 2.0,
    params: tuple[float, float] = (20.0, 0.2),
    x0: float = 0.1,
    v0: float = 0.0,
    max_points: int = 1000,
) -> solver.Trajectory:
    plan = solver.plan_steps(duration, h, max_points, 1e-9)
    method = solver.METHODS[name]
    assert isinstance(method, solver.ButcherTableau)
    return solver.integrate_fixed(method, oscillator, np.array(params), x0, v0, plan, 1e6)


# --- tableaus that check themselves -----------------------------------------------
@pytest.mark.parametrize("tableau", [solver.EULER, solver.SEMI_IMPLICIT_EULER, solver.RK4])
def test_tableau_is_consistent(tableau: solver.ButcherTableau) -> None:
    a, b, b_pos, c, _ = tableau.arrays
    np.testing.assert_allclose(a.sum(axis=1), c)
    assert b.sum() == pytest.approx(1.0)
    assert b_pos.sum() == pytest.approx(1.0)
    assert np.all(np.triu(a) == 0)


def test_tableau_rejects_bad_coefficients() -> None:
    with pytest.raises(ValueError, match="row 1 of a must sum"):
        solver.ButcherTableau(
            "bad",
            1,
            (Fraction(0), Fraction(1)),
            ((Fraction(0), Fraction(0)), (Fraction(1, 2), Fraction(0))),
            (Fraction(1, 2), Fraction(1, 2)),
        )
    with pytest.raises(ValueError, match="strictly lower triangular"):
        solver.ButcherTableau("bad", 1, (Fraction(1),), ((Fraction(1),),), (Fraction(1),))
    wrong_b = (Fraction(1, 6), Fraction(1, 3), Fraction(1, 3), Fraction(1, 5))
    with pytest.raises(ValueError, match="order-1 condition"):
        solver.ButcherTableau("bad", 4, solver.RK4.c, solver.RK4.a, wrong_b)
    midpoint_b = (Fraction(0), Fraction(1), Fraction(0), Fraction(0))
    with pytest.raises(ValueError, match="order-3 condition"):
        solver.ButcherTableau("bad", 4, solver.RK4.c, solver.RK4.a, midpoint_b)


def test_semi_implicit_euler_skips_its_unused_stage() -> None:
    assert solver.SEMI_IMPLICIT_EULER.evaluated == (True, False)
    assert solver.SEMI_IMPLICIT_EULER.evaluations_per_step == 1
    assert solver.RK4.evaluations_per_step == 4


def test_api_method_names_come_from_the_registry() -> None:
    enum = schemas.SimulationRequest.model_json_schema()["properties"]["methods"]["items"]["enum"]
    assert enum == [*solver.METHODS, methods.EXACT, methods.REFERENCE] == list(methods.method_names())
    assert [entry.name for entry in methods.method_catalog()] == list(methods.method_names())


# --- the paper's formulas, step by step ------------------------------------------------
def hand_loop(name: str, h: float, steps: int, k_over_m: float, c_over_m: float, x: float, v: float) -> tuple[float, float]:
    def a(x: float, v: float) -> float:
        return -k_over_m * x - c_over_m * v

    for _ in range(steps):
        if name == "euler":  # the paper's section 2.1: v[n+1] = v[n] + tau a[n], x[n+1] = x[n] + tau v[n]
            x, v = x + h * v, v + h * a(x, v)
        elif name == "semi_implicit_euler":
            v = v + h * a(x, v)
            x = x + h * v
        else:  # the paper's section 2.2
            k1 = a(x, v)
            k2 = a(x + h / 2 * v, v + h / 2 * k1)
            k3 = a(x + h / 2 * v + h**2 / 4 * k1, v + h / 2 * k2)
            k4 = a(x + h * v + h**2 / 2 * k2, v + h * k3)
            x, v = x + h * v + h**2 / 6 * (k1 + k2 + k3), v + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x, v


@pytest.mark.parametrize("name", ["euler", "semi_implicit_euler", "rk4"])
def test_fixed_step_methods_follow_the_written_formulas(name: str) -> None:
    h, steps = 0.01, 137
    trajectory = run_fixed(name, h, duration=h * steps)
    x, v = hand_loop(name, h, steps, 20.0, 0.2, 0.1, 0.0)
    assert trajectory.steps == steps
    assert trajectory.final_x == pytest.approx(x, rel=1e-13, abs=1e-16)
    assert trajectory.final_v == pytest.approx(v, rel=1e-13, abs=1e-16)


# --- the time grid -----------------------------------------------------------------------
def test_whole_number_of_steps_uses_the_step_exactly() -> None:
    plan = solver.plan_steps(10.0, 0.01, 1000, 1e-9)
    assert (plan.n_full, plan.h_last, plan.n_steps) == (1000, 0.0, 1000)
    assert plan.sample_times[0] == 0.0
    assert plan.sample_times[-1] == 10.0
    np.testing.assert_allclose(np.diff(plan.sample_times), 0.01, rtol=1e-9)


def test_a_partial_last_step_ends_exactly_at_the_duration() -> None:
    plan = solver.plan_steps(1.0, 0.3, 1000, 1e-9)
    assert plan.n_full == 3
    assert plan.h_last == pytest.approx(0.1)
    assert plan.sample_times[-1] == 1.0
    trajectory = run_fixed("rk4", 0.3, duration=1.0)
    assert trajectory.steps == 4


@pytest.mark.parametrize(("n_steps", "max_points"), [(1000, 1000), (1001, 1000), (999, 10), (10_000, 7), (5, 1)])
def test_output_grid_is_bounded_and_keeps_both_ends(n_steps: int, max_points: int) -> None:
    plan = solver.plan_steps(n_steps * 0.5, 0.5, max_points, 1e-9)
    t = plan.sample_times
    assert len(t) <= max_points + 1
    assert t[0] == 0.0
    assert t[-1] == n_steps * 0.5
    assert np.all(np.diff(t) > 0)


def test_samples_lie_on_the_full_resolution_path() -> None:
    fine = run_fixed("rk4", 0.001, duration=2.0, max_points=2000)
    coarse = run_fixed("rk4", 0.001, duration=2.0, max_points=100)
    plan = solver.plan_steps(2.0, 0.001, 100, 1e-9)
    np.testing.assert_array_equal(coarse.x, fine.x[:: plan.stride])
    assert coarse.final_x == fine.final_x


# --- observed order of convergence ----------------------------------------------------------
@pytest.mark.parametrize(("name", "order"), [("euler", 1.0), ("semi_implicit_euler", 1.0), ("rk4", 4.0)])
def test_observed_order_of_convergence(name: str, order: float) -> None:
    duration = 2.0
    steps = [duration / n for n in (200, 400, 800, 1600, 3200)]
    truth = exact(np.array([20.0, 0.2]), 0.1, 0.0, duration)
    errors = [abs(run_fixed(name, h, duration).final_x - truth[0]) for h in steps]  # type: ignore[operator]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(order, abs=0.2)


# --- adaptive methods --------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["rk45", "dop853", "radau", "bdf", "lsoda"])
@pytest.mark.parametrize("rtol", [1e-4, 1e-7, 1e-10])
def test_adaptive_methods_meet_their_tolerance(name: str, rtol: float) -> None:
    method = solver.METHODS[name]
    assert isinstance(method, solver.AdaptiveMethod)
    params = np.array([20.0, 0.2])
    t = np.linspace(0.0, 10.0, 201)
    trajectory = method.integrate(oscillator, params, 0.1, 0.0, 10.0, t, rtol, rtol * 1e-3, 100_000)
    truth = np.array([exact(params, 0.1, 0.0, ti) for ti in t]).T
    # global error of an error-controlled method: a modest multiple of the tolerance times the amplitude;
    # BDF's local errors add up over the fourteen periods more than the one-step methods' do
    factor = 500 if name == "bdf" else 50
    assert np.max(np.abs(trajectory.x - truth[0])) < factor * rtol * 0.1
    assert trajectory.final_x == pytest.approx(truth[0, -1], abs=factor * rtol * 0.1)
    assert trajectory.steps > 0
    assert trajectory.rhs_evaluations >= trajectory.steps


@pytest.mark.parametrize("name", ["radau", "bdf", "lsoda"])
def test_implicit_methods_handle_a_stiff_overdamped_system(name: str) -> None:
    # a 1 mm sphere in honey: decay rates 1.9e4 /s and 5.3 /s
    params = np.array([1.0 / 1e-5, 6 * math.pi * 10.0 * 1e-3 / 1e-5])
    t = np.linspace(0.0, 1.0, 101)
    method = solver.METHODS[name]
    assert isinstance(method, solver.AdaptiveMethod)
    trajectory = method.integrate(oscillator, params, 0.01, 0.0, 1.0, t, 1e-6, 1e-12, 100_000)
    truth = np.array([exact(params, 0.01, 0.0, ti) for ti in t]).T
    np.testing.assert_allclose(trajectory.x, truth[0], rtol=1e-4, atol=1e-9)
    assert trajectory.rhs_evaluations < 3000  # an explicit method needs ~1e4 steps here


def test_adaptive_work_is_bounded() -> None:
    params = np.array([1.0 / 1e-5, 6 * math.pi * 10.0 * 1e-3 / 1e-5])
    with pytest.raises(solver.EvaluationLimitError):
        solver.RK45.integrate(oscillator, params, 0.01, 0.0, 10.0, np.array([0.0, 10.0]), 1e-6, 1e-12, 5_000)


# --- energy ------------------------------------------------------------------------------------
def energy(x: np.ndarray, v: np.ndarray) -> np.ndarray:
    return 0.5 * 20.0 * x**2 + 0.5 * v**2  # per unit mass


@pytest.mark.parametrize("damping", [0.05, 1.0, 12.0])
def test_energy_never_increases_with_drag_rk4(damping: float) -> None:
    trajectory = run_fixed("rk4", 0.005, duration=20.0, params=(20.0, damping), max_points=10_000)
    e = energy(trajectory.x, trajectory.v)
    assert np.all(np.diff(e) <= 1e-12 * e[0])


@pytest.mark.parametrize("damping", [0.05, 1.0, 12.0])
def test_energy_never_increases_with_drag_rk45(damping: float) -> None:
    params = np.array([20.0, damping])
    trajectory = solver.RK45.integrate(oscillator, params, 0.1, 0.0, 20.0, np.linspace(0, 20, 2001), 1e-8, 1e-11, 100_000)
    e = energy(trajectory.x, trajectory.v)
    assert np.all(np.diff(e) <= 1e-7 * e[0])


def test_semi_implicit_euler_keeps_energy_bounded_without_damping() -> None:
    h = 0.01
    trajectory = run_fixed("semi_implicit_euler", h, duration=1000.0, params=(20.0, 0.0), max_points=10_000)
    e = energy(trajectory.x, trajectory.v)
    drift = np.abs(e / e[0] - 1.0)
    assert drift.max() < W0 * h  # bounded oscillation of order w0 h, no secular growth
    late = drift[len(drift) // 2 :].max()
    early = drift[: len(drift) // 2].max()
    assert late < 1.1 * early
    euler = run_fixed("euler", h, duration=100.0, params=(20.0, 0.0))
    assert euler.final_x is not None
    assert energy(np.array(euler.final_x), np.array(euler.final_v)) > 2.0 * e[0]  # forward Euler gains energy


# --- linear stability, exactly ----------------------------------------------------------------
@pytest.mark.parametrize("zeta", [0.01, 0.2, 0.9])
def test_euler_is_stable_exactly_below_two_zeta_over_w0(zeta: float) -> None:
    s, d = 20.0, 2 * zeta * W0
    largest = solver.largest_stable_step(solver.EULER, 1.0, s, d)
    assert largest == pytest.approx(2 * zeta / W0, rel=1e-12)


def test_stability_limits_without_damping() -> None:
    assert solver.largest_stable_step(solver.EULER, 0.01, 20.0, 0.0) is None
    assert solver.largest_stable_step(solver.SEMI_IMPLICIT_EULER, 1.0, 20.0, 0.0) == pytest.approx(2 / W0, rel=1e-12)
    assert solver.largest_stable_step(solver.RK4, 1.0, 20.0, 0.0) == pytest.approx(2 * math.sqrt(2) / W0, rel=1e-12)
    assert solver.largest_stable_step(solver.RK4, 0.1, 20.0, 0.0) == 0.1


def test_divergence_is_reported_with_its_step() -> None:
    trajectory = run_fixed("euler", 0.5, duration=200.0, params=(20.0, 0.0))
    assert trajectory.diverged_at_step is not None
    assert trajectory.final_x is None
    assert trajectory.steps == trajectory.diverged_at_step
    assert np.isnan(trajectory.x[-1])


@pytest.mark.parametrize(
    ("template", "signature"),
    [
        (fixed_step.fixed_step_loop, fixed_step.LOOP_SIGNATURE),
        (fixed_step.fixed_step_batch, fixed_step.BATCH_SIGNATURE),
        (embedded.embedded_rk_loop, embedded.LOOP_SIGNATURE),
    ],
    ids=["fixed_step", "fixed_step_batch", "embedded_rk"],
)
def test_compiled_kernels_are_cached_and_release_the_gil(template, signature) -> None:
    kernel = compiled.specialise(template, signature, oscillator)
    assert kernel.targetoptions.get("nogil") is True
    assert kernel._cache.__class__.__name__ != "NullCache"


# --- systems with memory: auxiliary states beside [x, v] ------------------------------------------------------
def _memory_acceleration(t, x, v, z, p):  # noqa: ARG001
    return -p[0] * x - p[1] * v - p[2] * (z[0] + z[1])


def _memory_auxiliary(t, x, v, a, z, p, dz):  # noqa: ARG001
    dz[0] = a - p[3] * z[0]
    dz[1] = a - p[4] * z[1]


MEMORY_PARAMS = np.array([4.0, 0.1, 0.3, 2.0, 15.0])
MEMORY_Z0 = np.array([0.05, 0.05])


@pytest.fixture(scope="module")
def memory_system() -> tuple[object, object]:
    """A toy system with two filtered-acceleration modes, and its DOP853 solution at rtol 1e-13 as the truth."""
    from scipy.integrate import solve_ivp

    from app.integrators.compiled import Dynamics

    dynamics = Dynamics("toy_memory", _memory_acceleration, _memory_auxiliary)
    p = MEMORY_PARAMS

    def f(t: float, y: np.ndarray) -> list[float]:
        a = _memory_acceleration(t, y[0], y[1], y[2:], p)
        return [y[1], a, a - p[3] * y[2], a - p[4] * y[3]]

    truth = solve_ivp(f, (0, 5), [0.1, 0.05, *MEMORY_Z0], method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True)
    return dynamics, truth


@pytest.mark.parametrize(("name", "order"), [("euler", 1), ("semi_implicit_euler", 1), ("rk4", 4)])
def test_fixed_step_methods_keep_their_order_with_auxiliary_states(memory_system: tuple, name: str, order: int) -> None:
    dynamics, truth = memory_system
    errors = []
    for h in (0.01, 0.005, 0.0025):
        plan = solver.plan_steps(5.0, h, 500, 1e-9)
        run = solver.integrate_fixed(solver.METHODS[name], dynamics, MEMORY_PARAMS, 0.1, 0.05, plan, 1e6, z0=MEMORY_Z0)
        errors.append(np.max(np.abs(run.x - truth.sol(plan.sample_times)[0])))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(observed, order, atol=0.1)


@pytest.mark.parametrize("name", ["rk45", "dop853", "radau", "bdf", "lsoda"])
def test_adaptive_methods_carry_auxiliary_states(memory_system: tuple, name: str) -> None:
    dynamics, truth = memory_system
    t = np.linspace(0.0, 5.0, 101)
    run = solver.METHODS[name].integrate(dynamics, MEMORY_PARAMS, 0.1, 0.05, 5.0, t, 1e-8, 1e-11, 10**6, z0=MEMORY_Z0)
    assert np.max(np.abs(run.x - truth.sol(t)[0])) < 1e-7
    assert run.final_x == pytest.approx(truth.sol(5.0)[0], abs=1e-7)


def test_a_system_with_memory_needs_its_initial_auxiliary_states(memory_system: tuple) -> None:
    dynamics, _ = memory_system
    with pytest.raises(TypeError, match="z0"):
        solver.integrate_fixed(solver.RK4, dynamics, MEMORY_PARAMS, 0.1, 0.0, solver.plan_steps(1.0, 0.1, 10, 1e-9), 1e6)
