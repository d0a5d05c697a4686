"""Accuracy and comparison studies: work-precision ladders and one sphere in many fluids.

Both run their cases together: a convergence ladder is one request, and the fluid
comparison integrates every fluid in one vectorized (closed form) or compiled (batch) call.
Nothing here knows of HTTP.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np

from app import solver
from app.model.closed_form import free_motion, peak_speeds
from app.model.sphere import SphereOnSpring
from app.simulation.budget import WHOLE_STEPS_REL_TOL, AdaptiveBudget, WorkLimits, check_cost, check_stiffness, too_stiff_for
from app.simulation.cost import (
    REFERENCE_DENSE_SAMPLES,
    REQUEST_OVERHEAD_S,
    CostEstimate,
    adaptive_seconds,
    exact_seconds,
    fixed_step_seconds,
    reference_seconds,
)
from app.simulation.memory import integration_inputs, step_history_rate
from app.simulation.methods import EXACT, REFERENCE
from app.simulation.run import reference_method, reference_solution
from app.simulation.scales import AMPLITUDE_FLOOR_M, divergence_bound, fastest_rate_per_s, linearized

LADDER_RUNGS = 10  # rungs of the default ladder: 2^9 between coarsest and finest reaches Euler's asymptotic range
LADDER_SAMPLES = 64  # error is the largest |x - x_true| over this many equally spaced times
COARSEST_STEPS_PER_PERIOD = 10  # the default ladder starts coarse enough to leave the asymptotic regime
DEFAULT_TOLERANCES = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)  # the range the speed tests cover
ASYMPTOTIC_ERROR_FRACTION = 0.1  # rungs with errors above 10 % of the amplitude are not in the asymptotic range
ROUNDOFF_ERROR_FRACTION = 1e-11  # rungs below this fraction of the amplitude are at the rounding floor
REFERENCE_FLOOR_FACTOR = 10.0  # rungs within 10x of the reference's own error measure the reference, not the method
REFERENCE_CHECK_LOOSER = 10.0  # the reference's error is bounded by its difference from a run 10x looser
MIN_DEFAULT_RUNGS = 3  # a default tolerance ladder trimmed to fit the budget keeps at least three rungs (a slope)
FIT_RUNGS = 8  # the order is fitted to the finest rungs in range: eight average out where a kink of the force falls in a step
ADAPTIVE_ATOL_PER_RTOL = 1e-3  # atol = rtol x 1e-3 x amplitude: the relative test governs
BATCH_STEPS_PER_PERIOD = 400  # rk4 at 400 steps a period is accurate to ~1e-9 of the amplitude
BATCH_STABILITY_FRACTION = 0.5  # half rk4's real stability limit of 2.785
RK4_REAL_STABILITY_LIMIT = 2.785  # |h lambda| on the negative real axis
MAX_STIFF_STEPS_PER_PERIOD = 200_000  # a fluid whose stability needs more rk4 steps a period is left to radau
RATE_FLOOR_PER_S = 1e-300  # an undamped, unsprung case has no decay rate; this keeps its step finite
FLUID_ROW_S = 60e-6  # one fluid's row of the comparison: its derived quantities (harmonic balance for a nonlinear law)


def default_time_steps(system: SphereOnSpring, duration_s: float) -> list[float]:
    """Halving steps from about 10 a period, each dividing ``duration_s`` into a multiple of 64 steps."""
    period = 2.0 * math.pi / system.natural_angular_frequency_rad_per_s
    coarsest = max(1, math.ceil(duration_s / (period / COARSEST_STEPS_PER_PERIOD) / LADDER_SAMPLES)) * LADDER_SAMPLES
    return [duration_s / (coarsest * 2**k) for k in range(LADDER_RUNGS)]


def fitted_order(steps: list[float], errors: list[float | None], amplitude: float, floor_m: float = 0.0) -> float | None:
    """Slope of log(error) against log(step) over the finest rungs in the asymptotic range; None if fewer than 3.

    Rungs whose error is within :data:`REFERENCE_FLOOR_FACTOR` of ``floor_m`` (the truth's own error) are left out.
    """
    lowest = max(ROUNDOFF_ERROR_FRACTION * amplitude, REFERENCE_FLOOR_FACTOR * floor_m)
    points = [
        (math.log(h), math.log(e))
        for h, e in zip(steps, errors, strict=True)
        if e is not None and lowest < e < ASYMPTOTIC_ERROR_FRACTION * amplitude
    ]
    if len(points) < 3:
        return None
    x, y = np.array(sorted(points)[:FIT_RUNGS]).T
    return float(np.polyfit(x, y, 1)[0])


def convergence_cost(
    system: SphereOnSpring,
    duration_s: float,
    methods: list[str],
    steps: list[float],
    tolerances: dict[str, list[float]],
    steps_field: str,
    limits: WorkLimits,
) -> CostEstimate:
    """The CPU cost of a work-precision study: every rung of every ladder and the truth."""
    amplitude = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M)
    cost = CostEstimate()
    cost.add("overhead", REQUEST_OVERHEAD_S, "methods")
    if not system.has_exact_solution:  # the reference, and the looser one that bounds its error
        truth = reference_method(system, duration_s, limits)
        samples = REFERENCE_DENSE_SAMPLES + LADDER_SAMPLES * len(steps)
        cost.add(REFERENCE, 2.0 * reference_seconds(system, duration_s, samples, truth, restarted=True), "duration_s")
    for name in methods:
        method = solver.METHODS[name]
        if isinstance(method, solver.ButcherTableau):
            seconds = sum(
                fixed_step_seconds(method, system, solver.plan_steps(duration_s, h, 1, WHOLE_STEPS_REL_TOL).n_steps, h, duration_s)
                for h in steps
            )
            cost.add(name, seconds, steps_field)
        else:
            seconds = sum(
                adaptive_seconds(method, system, duration_s, tol, tol * ADAPTIVE_ATOL_PER_RTOL * amplitude, LADDER_SAMPLES + 1)
                for tol in tolerances[name]
            )
            cost.add(name, seconds, "tolerances")
    return cost


def ladders(
    system: SphereOnSpring, duration_s: float, methods: list[str], tolerances: list[float] | None, limits: WorkLimits
) -> dict[str, list[float]]:
    """Each adaptive method's tolerances: those given, or the default ladder less the rungs too stiff for the method.

    A history force's fastest mode grows as rtol shrinks (:mod:`app.simulation.memory`), so an explicit pair may
    afford only the looser rungs; with no rung left the method keeps the whole ladder and is refused for it.
    """
    amplitude = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M)
    s, d = linearized(system, amplitude * system.natural_angular_frequency_rad_per_s)
    out = {}
    for name in methods:
        method = solver.METHODS[name]
        if not isinstance(method, solver.AdaptiveMethod):
            continue
        if tolerances:
            out[name] = list(tolerances)
            continue
        affordable = [tol for tol in DEFAULT_TOLERANCES if not too_stiff_for(method, system, duration_s, s, d, limits, tol)]
        out[name] = affordable or list(DEFAULT_TOLERANCES)
    return out


def _plan(
    system: SphereOnSpring,
    duration_s: float,
    methods: list[str],
    time_steps: list[float] | None,
    tolerances: list[float] | None,
    limits: WorkLimits,
) -> tuple[list[float], dict[str, list[float]], CostEstimate]:
    """The study's steps, each adaptive method's tolerances and the estimated cost.

    Default ladders lose their tightest rungs, the dearest method's first, while the study is over
    ``limits`` and a method keeps more than :data:`MIN_DEFAULT_RUNGS`; given ladders are kept as given.
    """
    steps = time_steps or default_time_steps(system, duration_s)
    tols = ladders(system, duration_s, methods, tolerances, limits)
    field = "time_steps_s" if time_steps else "duration_s"
    cost = convergence_cost(system, duration_s, methods, steps, tols, field, limits)
    while tolerances is None and cost.seconds > limits.cpu_seconds:
        trimmable = [name for name, ladder in tols.items() if len(ladder) > MIN_DEFAULT_RUNGS]
        if not trimmable:
            break
        dearest = max(trimmable, key=lambda name: cost.parts[name])
        tols[dearest] = tols[dearest][:-1]
        cost = convergence_cost(system, duration_s, methods, steps, tols, field, limits)
    return steps, tols, cost


def convergence_plan(
    system: SphereOnSpring,
    duration_s: float,
    methods: list[str],
    time_steps: list[float] | None,
    tolerances: list[float] | None,
    limits: WorkLimits,
) -> CostEstimate:
    """The study's estimated cost; refuses it (before any work) if that is over ``limits``."""
    _, tols, cost = _plan(system, duration_s, methods, time_steps, tolerances, limits)
    amplitude = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M)
    s, d = linearized(system, amplitude * system.natural_angular_frequency_rad_per_s)
    for name, ladder in tols.items():
        check_stiffness(solver.METHODS[name], system, duration_s, s, d, limits, min(ladder))  # type: ignore[arg-type]
    check_cost(
        cost,
        limits,
        {
            "time_steps_s": "use larger or fewer steps",
            "duration_s": "shorten duration_s",
            "tolerances": "use fewer or looser tolerances, or fewer adaptive methods",
            "methods": "ask for fewer methods",
        },
    )
    return cost


def convergence(
    system: SphereOnSpring,
    duration_s: float,
    methods: list[str],
    time_steps: list[float] | None,
    tolerances: list[float] | None,
    limits: WorkLimits | None = None,
    cancel: np.ndarray | None = None,
) -> dict[str, Any]:
    """Run fixed-step methods over a ladder of steps and adaptive ones over a ladder of tolerances.

    Each rung reports the largest error against the truth over 64 (or the rung's own) sample times,
    the final error, the right-hand-side evaluations and the wall time; each fixed-step method its
    fitted order. Refused before any work if its estimated cost is over ``limits``.
    """
    limits = limits or WorkLimits()
    convergence_plan(system, duration_s, methods, time_steps, tolerances, limits)
    steps, tols, _ = _plan(system, duration_s, methods, time_steps, tolerances, limits)
    amplitude = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M)
    budget = AdaptiveBudget(limits, cancel=cancel)
    plans = [solver.plan_steps(duration_s, h, LADDER_SAMPLES, WHOLE_STEPS_REL_TOL) for h in steps]
    adaptive_times = np.linspace(0.0, duration_s, LADDER_SAMPLES + 1)
    all_times = np.unique(np.concatenate([adaptive_times, *(plan.sample_times for plan in plans)]))
    floor: float | None = None
    if system.has_exact_solution:
        label = EXACT
        truth_x = system.exact(all_times)[0]
    else:
        label = REFERENCE
        reference, _ = reference_solution(system, duration_s, all_times, budget)
        looser, _ = reference_solution(system, duration_s, all_times, budget, REFERENCE_CHECK_LOOSER)
        truth_x = reference.x
        floor = float(np.max(np.abs(reference.x - looser.x)))

    def truth(t: np.ndarray) -> np.ndarray:
        return truth_x[np.searchsorted(all_times, t)]

    blowup = divergence_bound(system)
    x0 = system.initial_position_m
    results: dict[str, Any] = {}
    for name in methods:
        method = solver.METHODS[name]
        rungs = []
        if isinstance(method, solver.ButcherTableau):
            for h, plan in zip(steps, plans, strict=True):
                params, z0, v_start = integration_inputs(system, step_history_rate(min(plan.h, duration_s)), duration_s)
                started = time.perf_counter()
                trajectory = solver.integrate_fixed(method, system.dynamics, params, x0, v_start, plan, blowup, cancel, z0)
                elapsed = time.perf_counter() - started
                rungs.append(_rung(trajectory, truth(plan.sample_times), elapsed) | {"time_step_s": h, "rtol": None})
            order = fitted_order(steps, [r["max_abs_error_m"] for r in rungs], amplitude, floor or 0.0)
            results[name] = {"kind": "fixed_step", "order": method.order, "fitted_order": order, "rungs": rungs}
        else:
            sample_times = adaptive_times
            exact_samples = truth(sample_times)
            for tol in tols[name]:
                started = time.perf_counter()
                trajectory = budget.run(method, system, duration_s, sample_times, tol, tol * ADAPTIVE_ATOL_PER_RTOL * amplitude, name)
                elapsed = time.perf_counter() - started
                rungs.append(_rung(trajectory, exact_samples, elapsed) | {"time_step_s": None, "rtol": tol})
            results[name] = {"kind": "adaptive", "order": method.order, "fitted_order": None, "rungs": rungs}
    return {"error_reference": label, "reference_error_m": floor, "amplitude_m": amplitude, "results": results}


def _rung(trajectory: solver.Trajectory, truth_x: np.ndarray, elapsed_s: float) -> dict[str, Any]:
    diverged = trajectory.final_x is None
    return {
        "max_abs_error_m": None if diverged else float(np.max(np.abs(trajectory.x - truth_x))),
        "final_abs_error_m": None if diverged else abs(float(trajectory.final_x) - float(truth_x[-1])),  # type: ignore[arg-type]
        "steps": trajectory.steps,
        "rhs_evaluations": trajectory.rhs_evaluations,
        "wall_time_s": elapsed_s,
        "diverged": diverged,
    }


def _linear_columns(systems: list[SphereOnSpring]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    x0 = np.array([s.initial_position_m - s.equilibrium_position_m for s in systems])
    v0 = np.array([s.initial_velocity_m_per_s for s in systems])
    gamma = np.array([s.decay_rate_per_s for s in systems])
    w0 = np.array([s.natural_angular_frequency_rad_per_s for s in systems])
    return x0, v0, gamma, w0


def batch_steps(systems: list[SphereOnSpring], duration_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each case's rk4 step (1/400 of its period, or half rk4's stability limit), steps needed, and whether it is too stiff."""
    steps, stiff = [], []
    for system in systems:
        s, d = linearized(system, system.amplitude_scale_m * system.natural_angular_frequency_rad_per_s)
        period = 2.0 * math.pi / system.natural_angular_frequency_rad_per_s
        stable = BATCH_STABILITY_FRACTION * RK4_REAL_STABILITY_LIMIT / max(fastest_rate_per_s(s, d), RATE_FLOOR_PER_S)
        steps.append(min(period / BATCH_STEPS_PER_PERIOD, stable, duration_s))
        stiff.append(period / stable > MAX_STIFF_STEPS_PER_PERIOD)
    h, too_stiff = np.array(steps), np.array(stiff, dtype=bool)
    needed = np.ceil(duration_s / h)
    return np.where(too_stiff, duration_s, h), needed, too_stiff


def compare_fluids_cost(
    template: SphereOnSpring, fluids: list[tuple[str, float, float]], duration_s: float, limits: WorkLimits
) -> CostEstimate:
    """The comparison's estimated cost; refuses it (before any work) if that is over ``limits``."""
    cost = CostEstimate()
    cost.add("overhead", REQUEST_OVERHEAD_S + FLUID_ROW_S * len(fluids), "fluids")
    if not template.has_exact_solution:
        systems = [dataclasses.replace(template, viscosity_pa_s=eta, fluid_density_kg_m3=rho) for _, eta, rho in fluids]
        _, needed, too_stiff = batch_steps(systems, duration_s)
        steps = int(needed[~too_stiff].sum())
        cost.add("rk4 batch", fixed_step_seconds(solver.RK4, template, steps, duration_s / max(steps, 1), duration_s), "duration_s")
    elif not template.drag_law.classical_closed_form:
        systems = [dataclasses.replace(template, viscosity_pa_s=eta, fluid_density_kg_m3=rho) for _, eta, rho in fluids]
        cost.add(EXACT, sum(exact_seconds(system, 1, duration_s) for system in systems), "fluids")
    check_cost(cost, limits, {"duration_s": "shorten duration_s", "fluids": "compare fewer fluids"})
    return cost


def compare_fluids(
    template: SphereOnSpring,
    fluids: list[tuple[str, float, float]],
    duration_s: float,
    limits: WorkLimits | None = None,
    cancel: np.ndarray | None = None,
) -> tuple[list[dict[str, Any]], list[str]]:
    """The same sphere and spring in each ``(id, viscosity, density)`` fluid, all fluids in one batch.

    Linear drag: the closed form, vectorized over fluids. Nonlinear drag: rk4 in one compiled batch,
    each fluid with a step of 1/400 of its period (or half rk4's stability limit, if smaller).
    Refused before any integration if its estimated cost is over ``limits``.
    """
    limits = limits or WorkLimits()
    compare_fluids_cost(template, fluids, duration_s, limits)
    systems = [dataclasses.replace(template, viscosity_pa_s=eta, fluid_density_kg_m3=rho) for _, eta, rho in fluids]
    warnings: list[str] = []
    if template.has_exact_solution and not template.drag_law.classical_closed_form:
        ends = [s.exact(duration_s) for s in systems]
        final_x, final_v = (np.array([float(end[i]) for end in ends]) for i in (0, 1))
        peak = np.array([s.peak_speed_m_per_s(duration_s) for s in systems])
    elif template.has_exact_solution:
        columns = _linear_columns(systems)
        peak = peak_speeds(duration_s, *columns)
        x_end, final_v = free_motion(np.full(len(systems), duration_s), *columns)
        final_x = x_end + np.array([s.equilibrium_position_m for s in systems])
    else:
        h, _, too_stiff = batch_steps(systems, duration_s)
        params = np.array([s.acceleration_parameters for s in systems])
        x0 = np.array([s.initial_position_m for s in systems])
        v0 = np.array([s.initial_velocity_m_per_s for s in systems])
        blowup = max(divergence_bound(s) for s in systems)
        batch = solver.integrate_fixed_batch(solver.RK4, template.dynamics, params, x0, v0, duration_s, h, blowup, cancel)
        final_x = np.where(too_stiff, np.nan, batch.x)
        final_v = np.where(too_stiff, np.nan, batch.v)
        peak = np.where(too_stiff, np.nan, batch.peak_speed)
        for (fid, _, _), stiff in zip(fluids, too_stiff, strict=True):
            if stiff:
                warnings.append(f"{fid}: too stiff for the batch run's fixed steps; simulate it alone with radau for its final position.")
    rows = []
    for (fid, eta, rho), system, xf, vf, vp in zip(fluids, systems, final_x, final_v, peak, strict=True):
        reynolds = None if not np.isfinite(vp) else system.reynolds_number(float(vp))
        valid = system.valid_drag_law(reynolds)  # type: ignore[arg-type]
        rows.append(
            {
                "id": fid,
                "viscosity_pa_s": eta,
                "density_kg_m3": rho,
                "drag_coefficient_kg_per_s": system.stokes_drag_coefficient_kg_per_s,
                "effective_damping_kg_per_s": system.effective_damping_kg_per_s,
                "effective_mass_kg": system.effective_mass_kg,
                "damping_ratio": system.damping_ratio,
                "regime": system.regime.value,
                "decay_time_s": system.decay_time_s,
                "peak_speed_m_per_s": float(vp) if np.isfinite(vp) else None,
                "max_reynolds_number": reynolds,
                "valid_drag_law": None if valid is None else valid.name,
                "final_position_m": float(xf) if np.isfinite(xf) else None,
                "final_velocity_m_per_s": float(vf) if np.isfinite(vf) else None,
            }
        )
    return rows, warnings
