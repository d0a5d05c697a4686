"""The sphere on its spring fitted to a measured trajectory: which parameters make the model's motion the data's.

The data ``x_i`` at times ``t_i`` are compared with

    ``x_model(t_i) = x(t_i - t_0 - tau) - x_eq + e``

where ``x(t)`` is the motion of :class:`~app.model.sphere.SphereOnSpring` released at ``t = 0``, ``x_eq`` its
rest position, ``t_0`` the first data time, ``tau`` the time offset (``time_offset_s``: the release happened
``-tau`` before the first point, ``tau <= 0``) and ``e`` where the rest position lies in the data's coordinates
(``equilibrium_offset_m``). Any subset of :data:`UNKNOWNS` is found by ``scipy.optimize.least_squares`` (trust
region reflective, bounds where a parameter is physically positive); the motion is the law's closed form where
it has one, else the compiled RK4 loop at a fixed step sampled by cubic Hermite interpolation (fourth order, as
RK4 itself), the step fixed for the whole fit so that the model is a smooth function of the parameters.

Uncertainties are the covariance ``s^2 (J^T J)^-1`` at the optimum (J the Jacobian of the residuals): with a
stated position uncertainty ``sigma`` the residuals are ``(x_model - x) / sigma`` and ``s = 1``; without one,
``s^2`` is the residual variance ``SSR / (n - p)`` (W. H. Press et al., *Numerical Recipes*, 3rd ed., 2007,
section 15.4; the same as ``scipy.optimize.curve_fit`` with ``absolute_sigma`` false).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from app import solver
from app.inference.reading import Measurement
from app.model.sphere import SphereOnSpring

STEPS_PER_PERIOD = 400  # RK4 at T/400: a relative error near 1e-9 per period, far below any measurement's noise
STEPS_PER_DECAY = 100  # ... and at most a hundredth of the fastest decay time of an overdamped motion
BLOWUP_FACTOR = 1e6  # a trial motion a million times the data's span has left the physical range: a huge residual
CORRELATION_WARNING = 0.99  # |r| above this: the data cannot tell the two unknowns apart
NOISE_CROSSING_FACTOR = 3.0  # a zero crossing counts when the signal passes this many noise levels either side
MIN_PEAK_NOISE_RATIO = 5.0  # peaks below this many noise levels are too noisy for the decrement
WHOLE_STEPS_REL_TOL = 1e-9


@dataclass(frozen=True)
class Unknown:
    """A parameter the fit may find: its unit, its bounds, and whether it is a field of the sphere or an offset."""

    name: str
    unit: str
    lower: float = -math.inf
    upper: float = math.inf
    of_system: bool = True
    label: str = ""


UNKNOWNS: dict[str, Unknown] = {
    u.name: u
    for u in (
        Unknown("viscosity_pa_s", "Pa s", lower=0.0, label="viscosity"),
        Unknown("spring_constant_n_per_m", "N/m", lower=0.0, label="spring constant"),
        Unknown("mass_kg", "kg", lower=0.0, label="mass"),
        Unknown("drag_coefficient_cd", "1", lower=0.0, label="drag coefficient"),
        Unknown("initial_position_m", "m", label="initial position"),
        Unknown("initial_velocity_m_per_s", "m/s", label="initial velocity"),
        Unknown("time_offset_s", "s", upper=0.0, of_system=False, label="time offset"),  # lower: minus the record's span
        Unknown("equilibrium_offset_m", "m", of_system=False, label="equilibrium offset"),
    )
}
DEFAULT_UNKNOWNS = ("viscosity_pa_s", "initial_position_m", "initial_velocity_m_per_s", "equilibrium_offset_m")


class FitError(ValueError):
    """A fit that cannot be set up as asked; ``field`` names the request field to change."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class FitProblem:
    """What is fitted: the system with its known values, the data, the unknowns and the known offsets."""

    system: SphereOnSpring
    measurement: Measurement
    unknowns: tuple[str, ...]
    sigma_m: np.ndarray | None = None
    time_offset_s: float = 0.0
    equilibrium_offset_m: float = 0.0

    @property
    def points(self) -> int:
        return int(self.measurement.t_s.size)


@dataclass(frozen=True)
class QuickEstimate:
    """What a teacher reads off the record by hand: period and logarithmic decrement of successive peaks, hence
    the damping ratio ``zeta = delta / sqrt(4 pi^2 + delta^2)`` and, under Stokes drag, the viscosity
    ``eta = 2 zeta omega_0 m_eff / (6 pi r K)`` with ``omega_0 = 2 pi / (T_d sqrt(1 - zeta^2))``."""

    equilibrium_m: float
    peaks: int
    period_s: float | None = None
    logarithmic_decrement: float | None = None
    damping_ratio: float | None = None
    natural_angular_frequency_rad_per_s: float | None = None
    slow_decay_rate_per_s: float | None = None
    viscosity_pa_s: float | None = None
    note: str = ""


@dataclass
class FitResult:
    """The estimates with their standard errors and correlations, the fit's statistics and its curves."""

    values: dict[str, float]
    standard_errors: dict[str, float | None]
    at_bound: dict[str, bool]
    correlation: list[list[float | None]]
    statistics: dict[str, float | int | None]
    model_x_m: np.ndarray
    residuals_m: np.ndarray
    quick: QuickEstimate
    converged: bool
    message: str
    evaluations: int
    uncertainty_basis: str
    warnings: list[str] = field(default_factory=list)


# --- The model on the data's times -------------------------------------------------------------------


def fit_step_s(system: SphereOnSpring, span_s: float) -> float:
    """The fixed RK4 step of a fit's trial motions [s]: :data:`STEPS_PER_PERIOD` per period and
    :data:`STEPS_PER_DECAY` per fastest decay time of the linearised motion at the starting values."""
    w0 = system.natural_angular_frequency_rad_per_s
    damping = system.effective_damping_kg_per_s / (2.0 * system.effective_mass_kg)
    fastest = damping + math.sqrt(abs(damping * damping - w0 * w0)) if damping > w0 else max(w0, damping)
    h = min(2.0 * math.pi / w0 / STEPS_PER_PERIOD, 1.0 / max(fastest, 1e-300) / STEPS_PER_DECAY)
    return min(h, span_s / 10.0)


def motion_m(system: SphereOnSpring, tau_s: np.ndarray, step_s: float, cancel: np.ndarray | None = None) -> np.ndarray:
    """``x(tau)`` [m] of ``system`` released at ``tau = 0`` (``tau >= 0``, increasing): its closed form if it has
    one, else RK4 at ``step_s`` with cubic Hermite interpolation between steps."""
    if system.has_exact_solution:
        return np.asarray(system.exact(tau_s)[0], dtype=float)
    end = float(tau_s[-1])
    if end <= 0.0:
        return np.full(tau_s.shape, system.initial_position_m)
    plan = solver.plan_steps(end, step_s, 1 << 62, WHOLE_STEPS_REL_TOL)
    blowup = BLOWUP_FACTOR * max(system.amplitude_scale_m, abs(system.equilibrium_position_m), 1e-12)
    trajectory = solver.integrate_fixed(
        solver.RK4,
        system.dynamics,
        system.acceleration_parameters,
        system.initial_position_m,
        system.initial_velocity_m_per_s,
        plan,
        blowup,
        cancel,
    )
    times, x, v = plan.sample_times, trajectory.x, trajectory.v
    if trajectory.diverged_at_step is not None or not np.all(np.isfinite(x)):
        return np.full(tau_s.shape, blowup)
    k = np.clip(np.searchsorted(times, tau_s, side="right") - 1, 0, times.size - 2)
    h = times[k + 1] - times[k]
    s = (tau_s - times[k]) / h
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    positions: np.ndarray = h00 * x[k] + h10 * h * v[k] + h01 * x[k + 1] + h11 * h * v[k + 1]
    return positions


def with_values(system: SphereOnSpring, values: dict[str, float]) -> SphereOnSpring:
    """``system`` with the fields among ``values`` (the unknowns that are its own) replaced."""
    fields: dict[str, Any] = {k: v for k, v in values.items() if UNKNOWNS[k].of_system}
    return dataclasses.replace(system, **fields)


def model_positions(problem: FitProblem, values: dict[str, float], step_s: float, cancel: np.ndarray | None = None) -> np.ndarray:
    """The model's positions on the data's times, in the data's coordinates [m], for ``values`` of the unknowns."""
    system = with_values(problem.system, values)
    tau_offset = values.get("time_offset_s", problem.time_offset_s)
    offset = values.get("equilibrium_offset_m", problem.equilibrium_offset_m)
    t = problem.measurement.t_s
    tau = t - t[0] - tau_offset
    return motion_m(system, tau, step_s, cancel) - system.equilibrium_position_m + offset


# --- The estimate by hand --------------------------------------------------------------------------------


def noise_level_m(x: np.ndarray) -> float:
    """The record's noise [m] from its second differences: ``1.4826 MAD / sqrt(6)`` (white noise of standard
    deviation s gives second differences of standard deviation ``s sqrt(6)``; the MAD is robust to the signal)."""
    if x.size < 5:
        return 0.0
    d2 = np.diff(x, 2)
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def _crossings(t: np.ndarray, y: np.ndarray, band: float) -> list[float]:
    """Times where ``y`` passes from below ``-band`` to above ``+band`` or back (linearly interpolated at 0)."""
    times: list[float] = []
    side = 0
    last_index = 0
    for i, value in enumerate(y):
        now = 1 if value > band else (-1 if value < -band else 0)
        if now == 0:
            continue
        if side != 0 and now != side:
            j = max(last_index, i - 1)
            while j > last_index and (y[j] > 0) == (y[i] > 0):
                j -= 1
            a, b = y[j], y[j + 1]
            frac = 0.0 if b == a else -a / (b - a)
            times.append(float(t[j] + frac * (t[j + 1] - t[j])))
        side = now
        last_index = i
    return times


PEAK_WINDOW_FRACTION = 0.7  # a peak's parabola is fitted to the points above this fraction of the half-cycle's largest


def _peak(t: np.ndarray, y: np.ndarray, a: float, b: float) -> float | None:
    """The height of the half-cycle's extremum between crossings ``a`` and ``b``: the vertex of a parabola fitted to
    the points near it (the largest sample alone is biased upward by the noise)."""
    inside = (t >= a) & (t <= b)
    if not np.any(inside):
        return None
    ti, yi = t[inside], np.abs(y[inside])
    near = yi >= PEAK_WINDOW_FRACTION * yi.max()
    if np.count_nonzero(near) < 3:
        return float(yi.max())
    tn = ti[near] - ti[near].mean()
    scale = float(np.max(np.abs(tn))) or 1.0
    c2, c1, c0 = np.polyfit(tn / scale, yi[near], 2)  # on [-1, 1]: well conditioned whatever the time unit
    if c2 >= 0.0:
        return float(yi.max())
    return float(c0 - c1 * c1 / (4.0 * c2))


def quick_estimate(measurement: Measurement, system: SphereOnSpring) -> QuickEstimate:
    """Period and decrement from the record's zero crossings and peaks, hence damping ratio and (Stokes) viscosity;
    a record with no oscillation gives its slow decay rate instead."""
    t, x = measurement.t_s, measurement.x_m
    noise = noise_level_m(x)
    centre = float(np.median(x[x.size // 2 :]))
    for _ in range(3):
        crossings = _crossings(t, x - centre, NOISE_CROSSING_FACTOR * noise)
        if len(crossings) < 2:
            break
        extrema = []
        edges = [t[0], *crossings, t[-1]]
        for a, b in itertools.pairwise(edges):
            inside = (t >= a) & (t <= b)
            if np.count_nonzero(inside) >= 1:
                y = x[inside] - centre
                extrema.append(float(y[np.argmax(np.abs(y))] + centre))
        triples = [
            (e0 * e2 - e1 * e1) / (e0 + e2 - 2 * e1)
            for e0, e1, e2 in zip(extrema[1:-2], extrema[2:-1], extrema[3:], strict=False)
            if abs(e0 + e2 - 2 * e1) > 0
        ]
        if not triples:
            break
        centre = float(np.median(triples))
    crossings = _crossings(t, x - centre, NOISE_CROSSING_FACTOR * noise)
    m_eff = system.effective_mass_kg
    stokes = 6.0 * math.pi * system.radius_m * system.viscous_correction
    if len(crossings) >= 2:
        half = float(np.median(np.diff(crossings)))
        edges = [*crossings]
        peaks = [p for a, b in itertools.pairwise(edges) if (p := _peak(t, x - centre, a, b)) is not None]
        peaks = [p for p in peaks if p > MIN_PEAK_NOISE_RATIO * noise]
        period = 2.0 * half
        if len(peaks) < 2:
            return QuickEstimate(centre, len(peaks), period_s=period, note="too few peaks above the noise for a decrement")
        ratios = [math.log(a / b) for a, b in itertools.pairwise(peaks) if a > 0 and b > 0]
        delta = 2.0 * float(np.median(ratios))
        zeta = delta / math.sqrt(4.0 * math.pi**2 + delta**2)
        w0 = 2.0 * math.pi / period / math.sqrt(max(1.0 - zeta * zeta, 1e-12))
        eta = 2.0 * zeta * w0 * m_eff / stokes
        return QuickEstimate(
            centre, len(peaks), period, delta, zeta, w0, viscosity_pa_s=max(eta, 0.0), note="Stokes drag, from the decrement"
        )
    # No oscillation: the slow exponential, from log |x - centre| over the points well above the noise.
    centre = float(np.median(x[-max(3, x.size // 10) :]))
    y = np.abs(x - centre)
    keep = y > MIN_PEAK_NOISE_RATIO * max(noise, 1e-300)
    if np.count_nonzero(keep) < 3:
        return QuickEstimate(centre, 0, note="no oscillation and no decay above the noise")
    tk = t[keep]
    scale = float(np.ptp(tk)) or 1.0
    slope = float(np.polyfit((tk - tk[0]) / scale, np.log(y[keep]), 1)[0]) / scale  # on [0, 1]: well conditioned
    rate = -slope
    if rate <= 0.0:
        return QuickEstimate(centre, 0, note="no oscillation and no decay: the record does not settle")
    w0 = system.natural_angular_frequency_rad_per_s
    gamma = (rate * rate + w0 * w0) / (2.0 * rate)  # the slow root gamma - sqrt(gamma^2 - w0^2) = rate
    eta = 2.0 * gamma * m_eff / stokes
    return QuickEstimate(centre, 0, slow_decay_rate_per_s=rate, viscosity_pa_s=eta, note="no oscillation: Stokes drag, from the slow decay")


# --- The fit ------------------------------------------------------------------------------------------


def starting_values(problem: FitProblem, quick: QuickEstimate) -> dict[str, float]:
    """Starting values of the unknowns from the data: the quick estimate, the first points, the centre line."""
    system = problem.system
    t, x = problem.measurement.t_s, problem.measurement.x_m
    offset = quick.equilibrium_m if "equilibrium_offset_m" in problem.unknowns else problem.equilibrium_offset_m
    start: dict[str, float] = {}
    w0 = quick.natural_angular_frequency_rad_per_s
    for name in problem.unknowns:
        if name == "viscosity_pa_s":
            start[name] = quick.viscosity_pa_s if quick.viscosity_pa_s else max(system.viscosity_pa_s, 1e-3)
        elif name == "spring_constant_n_per_m":
            start[name] = system.effective_mass_kg * w0 * w0 if w0 else system.spring_constant_n_per_m
        elif name == "mass_kg":
            share = system.effective_mass_kg - system.mass_kg
            start[name] = max(system.spring_constant_n_per_m / (w0 * w0) - share, 1e-9) if w0 else system.mass_kg
        elif name == "drag_coefficient_cd":
            start[name] = system.drag_coefficient_cd
        elif name == "initial_position_m":
            start[name] = system.equilibrium_position_m + float(x[0]) - offset
        elif name == "initial_velocity_m_per_s":
            n = min(5, x.size)
            span = float(t[n - 1] - t[0]) or 1.0
            start[name] = float(np.polyfit((t[:n] - t[0]) / span, x[:n], 1 if n < 4 else 2)[-2]) / span if n >= 2 else 0.0
        elif name == "time_offset_s":
            start[name] = 0.0
        elif name == "equilibrium_offset_m":
            start[name] = offset
    return start


def check_unknowns(problem: FitProblem) -> None:
    """Refuse unknowns the model does not depend on (viscosity under a law without it, C_d under a law without it)."""
    system = problem.system
    if "drag_coefficient_cd" in problem.unknowns and "drag_coefficient_cd" not in system.drag_law.extra_inputs:
        raise FitError(
            "unknowns", f"drag_coefficient_cd does not enter the {system.drag_law.name} law: choose drag=quadratic or leave it out"
        )
    if "viscosity_pa_s" in problem.unknowns:
        probe = [dataclasses.replace(system, viscosity_pa_s=eta).effective_damping_kg_per_s for eta in (1e-3, 1.0)]
        if probe[0] == probe[1]:
            raise FitError(
                "unknowns", f"the {system.drag_law.name} law does not depend on viscosity: fit drag_coefficient_cd or choose another law"
            )


def _covariance(jac: np.ndarray, scale: float) -> tuple[np.ndarray, int]:
    """``scale (J^T J)^-1`` by the SVD with numerically null directions dropped (as ``curve_fit`` does); its rank."""
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    threshold = np.finfo(float).eps * max(jac.shape) * (s[0] if s.size else 0.0)
    keep = s > threshold
    inverse = (vt[keep].T / s[keep] ** 2) @ vt[keep]
    return inverse * scale, int(np.count_nonzero(keep))


@dataclass(frozen=True)
class Prepared:
    """What a fit starts from: the estimate by hand, the starting values, the fixed RK4 step, the longest motion."""

    quick: QuickEstimate
    start: dict[str, float]
    step_s: float
    span_s: float


def prepare(problem: FitProblem) -> Prepared:
    """The fit's start, found from the data before anything is priced or run.

    The longest trial motion runs from the release to the last point: the record's span, plus a known offset, plus
    (an unknown offset being bounded by it) one span more.
    """
    check_unknowns(problem)
    quick = quick_estimate(problem.measurement, problem.system)
    start = starting_values(problem, quick)
    record = float(np.ptp(problem.measurement.t_s))
    offset = record if "time_offset_s" in problem.unknowns else abs(problem.time_offset_s)
    span = record + offset
    return Prepared(quick, start, fit_step_s(with_values(problem.system, start), span), span)


def fit(problem: FitProblem, max_evaluations: int, cancel: np.ndarray | None = None, prepared: Prepared | None = None) -> FitResult:
    """Least squares of the model's positions against the data over the unknowns; see the module's docstring."""
    ready = prepared or prepare(problem)
    measurement = problem.measurement
    quick, start, step = ready.quick, ready.start, ready.step_s
    names = list(problem.unknowns)
    sigma = problem.sigma_m
    evaluations = 0

    def residuals(p: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        evaluations += 1
        model = model_positions(problem, dict(zip(names, p.tolist(), strict=True)), step, cancel)
        r: np.ndarray = model - measurement.x_m
        return r / sigma if sigma is not None else r

    if problem.points <= len(names):
        raise FitError("unknowns", f"{problem.points} points cannot determine {len(names)} unknowns: give more points or fewer unknowns")
    record = float(np.ptp(measurement.t_s))
    lower = np.array([-record if n == "time_offset_s" else UNKNOWNS[n].lower for n in names])  # released at most a span before
    upper = np.array([UNKNOWNS[n].upper for n in names])
    p0 = np.clip(np.array([start[n] for n in names]), lower, upper)
    p0 = np.where((p0 == lower) & np.isfinite(lower), lower + 1e-9 * np.maximum(1.0, np.abs(p0)), p0)
    p0 = np.where((p0 == upper) & np.isfinite(upper), upper - 1e-9, p0)
    budget = max(1, max_evaluations // (len(names) + 1))
    if not np.all(np.isfinite(p0)) or not np.all(np.isfinite(residuals(p0))):
        raise FitError("measurement", "the model cannot be evaluated at the record's starting values: check the units and the known fields")
    try:
        result = least_squares(residuals, p0, bounds=(lower, upper), x_scale="jac", method="trf", max_nfev=budget)
    except ValueError as exc:  # a trial motion left the floating-point range
        message = "a trial motion left the floating-point range: check the record's units and the known fields"
        raise FitError("measurement", message) from exc
    values = dict(zip(names, result.x.tolist(), strict=True))
    model = model_positions(problem, values, step, cancel)
    residual = model - measurement.x_m
    n, p = measurement.t_s.size, len(names)
    dof = n - p
    ssr = float(np.sum(residual**2))
    weighted = float(np.sum((residual / sigma) ** 2)) if sigma is not None else None
    scale = 1.0 if sigma is not None else (ssr / dof if dof > 0 else math.inf)
    covariance, rank = _covariance(result.jac, scale)
    se = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    warnings: list[str] = []
    errors: dict[str, float | None] = {}
    for i, name in enumerate(names):
        errors[name] = float(se[i]) if math.isfinite(se[i]) and rank == p else None
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = covariance / np.outer(se, se)
    correlation = [[float(c) if math.isfinite(c) else None for c in row] for row in corr]
    if rank < p:
        warnings.append(
            f"the data determine only {rank} combinations of the {p} unknowns ({', '.join(names)}): "
            "fix some of them (give their values) for standard errors to mean anything"
        )
    for i in range(p):
        for j in range(i + 1, p):
            c = corr[i, j]
            if math.isfinite(c) and abs(c) > CORRELATION_WARNING:
                warnings.append(
                    f"{names[i]} and {names[j]} are correlated at {c:+.4f}: the data hardly separate them; give one of them its known value"
                )
    at_bound = {name: bool(result.active_mask[i] != 0) for i, name in enumerate(names)}
    for i, (name, flag) in enumerate(at_bound.items()):
        if flag:
            bound = UNKNOWNS[name].lower if result.active_mask[i] < 0 else UNKNOWNS[name].upper
            warnings.append(f"{name} stopped at its bound ({bound:g}): its standard error does not describe a bounded estimate")
    if not result.success:
        warnings.append(f"the fit stopped before converging: {result.message}")
    if sigma is None:
        warnings.append(
            "no position_uncertainty_m given: standard errors are scaled by the residual variance and chi-square is not reported"
        )
    total = float(np.sum((measurement.x_m - np.mean(measurement.x_m)) ** 2))
    statistics: dict[str, float | int | None] = {
        "chi_square": weighted,
        "reduced_chi_square": weighted / dof if weighted is not None and dof > 0 else None,
        "r_squared": 1.0 - ssr / total if total > 0 else None,
        "residual_rms_m": math.sqrt(ssr / n),
        "degrees_of_freedom": dof,
        "points_used": n,
        "points_skipped": measurement.skipped_rows,
    }
    return FitResult(
        values=values,
        standard_errors=errors,
        at_bound=at_bound,
        correlation=correlation,
        statistics=statistics,
        model_x_m=model,
        residuals_m=residual,
        quick=quick,
        converged=bool(result.success),
        message=str(result.message),
        evaluations=evaluations,
        uncertainty_basis="position_uncertainty_m" if sigma is not None else "residual_variance",
        warnings=warnings,
    )


Candidate = tuple[str, str, float, float | None]  # id, name, viscosity [Pa s], its relative uncertainty


def matching_fluids(estimate: float, standard_error: float | None, candidates: list[Candidate], within: float) -> list[dict[str, object]]:
    """The candidates whose viscosity lies within ``within`` combined standard errors of the estimate, nearest first.

    The combined error adds the estimate's and the fluid's own (its stated relative uncertainty) in quadrature. An
    estimate the data do not determine (no standard error) matches nothing.
    """
    rows: list[dict[str, object]] = []
    if standard_error is None or not math.isfinite(standard_error):
        return rows
    for fid, name, eta, relative in candidates:
        combined = math.hypot(standard_error or 0.0, (relative or 0.0) * eta)
        if combined <= 0.0:
            continue
        away = abs(eta - estimate) / combined
        if away <= within:
            rows.append({"id": fid, "name": name, "viscosity_pa_s": eta, "standard_errors_away": away})
    key: Callable[[dict[str, object]], float] = lambda row: float(row["standard_errors_away"])  # type: ignore[arg-type]  # noqa: E731
    return sorted(rows, key=key)
