"""Property tests of the physics and the integrators, on random systems within the service's limits.

Each property is a theorem about the model or the method, with its bound derived in the
test's docstring; Hypothesis searches the parameter space for a counterexample. The
sub-ranges are narrower than ``app.web.bounds`` only so that each run is cheap (a few thousand
steps) and the step is resolved (a small fraction of the period and of the decay time).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from app import solver
from app.model.closed_form import free_motion
from app.model.drag import DRAG_LAWS as LAWS
from app.model.sphere import Orientation, SphereOnSpring
from app.simulation.budget import WHOLE_STEPS_REL_TOL
from app.simulation.run import Numerics, simulate
from app.simulation.scales import fastest_rate_per_s, linearized
from app.web import bounds as limits

EPS = float(np.finfo(float).eps)
ENERGY_GROWTH = 1e4  # what the unstable Euler runs are sized to gain on average
MIN_AMPLITUDE_M = 1e-6  # a micrometre; a motion far smaller only tests underflow
BLOWUP = 1e12  # far above any passive motion here: a divergence must not hide behind the blow-up guard

PROPERTY = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """A float spread evenly over the decades from ``lo`` to ``hi``."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


def between(lo: float, hi: float) -> st.SearchStrategy[float]:
    """A float in ``[lo, hi]``, no subnormals (they only test the underflow of the test's own arithmetic)."""
    return st.floats(lo, hi, allow_subnormal=False)


# Sub-ranges of app.web.bounds: a bench-top sphere on a lab spring, in anything from a gas to a syrup.
MASS_KG = (1e-2, 10.0)
RADIUS_M = (2e-3, 0.15)
SPRING_N_PER_M = (0.1, 1e3)
VISCOSITY_PA_S = (1e-5, 10.0)  # > 0: the energy property needs drag; the others pick their own
DENSITY_KG_M3 = (0.1, 3000.0)  # or exactly 0
POSITION_M = (-0.5, 0.5)
VELOCITY_M_PER_S = (-1.0, 1.0)
GRAVITY_M_PER_S2 = (0.0, 30.0)

masses = log_uniform(*MASS_KG)
radii = log_uniform(*RADIUS_M)
stiffnesses = log_uniform(*SPRING_N_PER_M)
viscosities = log_uniform(*VISCOSITY_PA_S)
densities = st.one_of(st.just(0.0), log_uniform(*DENSITY_KG_M3))
positions = between(*POSITION_M)
velocities = between(*VELOCITY_M_PER_S)
orientations = st.sampled_from(list(Orientation))
gravities = between(*GRAVITY_M_PER_S2)


def test_sub_ranges_lie_within_the_service_limits() -> None:
    ranges = {
        "mass": (MASS_KG, (limits.MASS_MIN_KG, limits.MASS_MAX_KG)),
        "radius": (RADIUS_M, (limits.RADIUS_MIN_M, limits.RADIUS_MAX_M)),
        "spring": (SPRING_N_PER_M, (limits.SPRING_CONSTANT_MIN_N_PER_M, limits.SPRING_CONSTANT_MAX_N_PER_M)),
        "viscosity": (VISCOSITY_PA_S, (0.0, limits.VISCOSITY_MAX_PA_S)),
        "density": (DENSITY_KG_M3, (0.0, limits.DENSITY_MAX_KG_M3)),
        "position": (POSITION_M, (-limits.POSITION_MAX_ABS_M, limits.POSITION_MAX_ABS_M)),
        "velocity": (VELOCITY_M_PER_S, (-limits.VELOCITY_MAX_ABS_M_PER_S, limits.VELOCITY_MAX_ABS_M_PER_S)),
        "gravity": (GRAVITY_M_PER_S2, (0.0, limits.GRAVITY_MAX_M_PER_S2)),
    }
    for name, ((low, high), (minimum, maximum)) in ranges.items():
        assert minimum <= low <= high <= maximum, name


def run(tableau: solver.ButcherTableau, system: SphereOnSpring, h: float, n_steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, x, v)`` of ``n_steps`` steps of ``h``, every step kept."""
    plan = solver.plan_steps(n_steps * h, h, n_steps, WHOLE_STEPS_REL_TOL)
    trajectory = solver.integrate_fixed(
        tableau, system.dynamics, system.acceleration_parameters, system.initial_position_m, system.initial_velocity_m_per_s, plan, BLOWUP
    )
    assert trajectory.diverged_at_step is None
    return plan.sample_times, trajectory.x, trajectory.v


def energy_roundoff(system: SphereOnSpring) -> float:
    """What rounding alone can move the computed energy by in one step [J].

    ``x`` carries an absolute rounding of ~eps (|x_eq| + A), and ``k (x - x_eq)^2 / 2`` turns it into
    ``k A eps (|x_eq| + A)``; a generous multiple of that, and of ``eps E0`` for the kinetic part.
    """
    a = system.amplitude_scale_m
    return 64.0 * EPS * (system.spring_constant_n_per_m * a * (abs(system.equilibrium_position_m) + a) + system.initial_energy_j)


# --- 1. Drag only takes energy away -------------------------------------------------------------


@PROPERTY
@given(
    law=st.sampled_from([law for law in LAWS.values() if not law.has_memory]),
    mass=masses,
    radius=radii,
    k=stiffnesses,
    eta=viscosities,
    rho=densities,
    x0=positions,
    v0=velocities,
    added_mass=st.booleans(),
    orientation=orientations,
    g=gravities,
    fraction=between(0.002, 0.02),
    n_steps=st.integers(500, 5000),
)
def test_rk4_energy_never_increases_with_drag(
    law, mass, radius, k, eta, rho, x0, v0, added_mass, orientation, g, fraction, n_steps
) -> None:
    """``dE/dt = -F_drag(v) v <= 0`` for every law, so rk4's sampled energy must not rise beyond rounding.

    For the linear laws this is a theorem about rk4 too: in ``u = (x - x_eq, v / w0)`` the energy is
    ``k |u|^2 / 2`` and one step is the matrix ``R(hJ)`` (the degree-4 Taylor polynomial of ``e^{hJ}``),
    whose 2-norm stays <= 1 for ``|h lambda|`` this small. For the nonlinear laws it is what the
    service promises. The step is ``fraction`` (0.2 % to 2 %) of the shorter of the period and the
    fastest decay time at the largest speed the energy allows, ``w0 A``.
    """
    system = SphereOnSpring(mass, radius, k, eta, rho, x0, v0, law, added_mass=added_mass, orientation=orientation, gravity_m_per_s2=g)
    assume(system.amplitude_scale_m >= MIN_AMPLITUDE_M)
    e0 = system.initial_energy_j
    w0 = system.natural_angular_frequency_rad_per_s
    s, d = linearized(system, w0 * system.amplitude_scale_m)
    h = fraction * min(2.0 * math.pi / w0, 1.0 / max(fastest_rate_per_s(s, d), 1e-300))
    _, x, v = run(solver.RK4, system, h, n_steps)
    energy = system.mechanical_energy_j(x, v)
    rise = np.diff(energy)
    tolerance = 1e-12 * e0 + energy_roundoff(system)
    worst = int(np.argmax(rise))
    assert rise[worst] <= tolerance, f"energy rose by {rise[worst]:.3e} J ({rise[worst] / e0:.3e} E0) at step {worst + 1}"
    assert energy[-1] <= e0 + tolerance


# --- 2. rk4 against the closed form ----------------------------------------------------------------


def linear_system(law, mass, radius, k, rho, zeta, x0, v0, added_mass, orientation, g) -> SphereOnSpring:
    """A linear-drag system near damping ratio ``zeta``: the viscosity is chosen for it (exactly so for Stokes)."""
    m_eff = mass + (0.5 * rho * 4.0 / 3.0 * math.pi * radius**3 if added_mass else 0.0)
    eta = 2.0 * zeta * math.sqrt(k * m_eff) / (6.0 * math.pi * radius)
    return SphereOnSpring(mass, radius, k, eta, rho, x0, v0, law, added_mass=added_mass, orientation=orientation, gravity_m_per_s2=g)


def rk4_error_constant(zeta: float, omega_h: float, n_steps: int) -> float:
    """``C`` in ``max |x - x_exact| <= C (w0 h)^4 A (periods + 1)``, from a bound that holds for every step.

    In ``u = (x - x_eq, v / w0)`` the motion is ``u' = J u`` with ``J = [[0, w0], [-w0, -2 gamma]]``,
    ``|J| <= Omega = w0 (1 + 2 zeta)``, and the exact flow never increases ``|u|`` (the energy is
    ``k |u|^2 / 2``). One rk4 step is ``R(hJ) = sum_{j<=4} (hJ)^j / j!``, so its local error is at most
    ``delta = (Omega h)^5 / 120 e^{Omega h}`` times ``|u_n|``, and the global error after N steps is the
    sum of the local ones carried by the (contracting) exact flow: ``<= N delta A / (1 - N delta)``.
    With ``N <= T/h + 1`` and ``w0 T = 2 pi periods``:
    ``N (Omega h)^5 <= (1 + 2 zeta)^5 (w0 h)^4 2 pi (periods + 1)``, hence
    ``C = 2 pi (1 + 2 zeta)^5 e^{Omega h} / (120 (1 - N delta))``. Undamped this is the classic rk4 phase
    error of ``(w0 h)^5 / 120`` a step, and the bound is tight (checked in the test).
    """
    delta = omega_h**5 / 120.0 * math.exp(omega_h)
    assert n_steps * delta < 0.5
    return 2.0 * math.pi * (1.0 + 2.0 * zeta) ** 5 * math.exp(omega_h) / (120.0 * (1.0 - n_steps * delta))


@PROPERTY
@given(
    law=st.sampled_from([law for law in LAWS.values() if law.linear and law.classical_closed_form]),
    mass=masses,
    radius=radii,
    k=stiffnesses,
    rho=densities,
    zeta=st.one_of(st.just(0.0), between(0.0, 0.05), between(0.05, 3.0)),
    x0=positions,
    v0=velocities,
    added_mass=st.booleans(),
    orientation=orientations,
    g=gravities,
    omega_h=between(0.02, 0.3),
    periods=between(0.25, 10.0),
)
def test_rk4_matches_the_exact_solution_within_its_error_bound(
    law, mass, radius, k, rho, zeta, x0, v0, added_mass, orientation, g, omega_h, periods
) -> None:
    """Linear drag laws, every regime: ``max |x - x_exact| <= C (w0 h)^4 A (periods + 1)``, C as derived in
    :func:`rk4_error_constant`; the closed form meets the initial conditions; undamped, the bound is tight."""
    system = linear_system(law, mass, radius, k, rho, zeta, x0, v0, added_mass, orientation, g)
    assume(system.amplitude_scale_m >= MIN_AMPLITUDE_M)
    zeta = system.damping_ratio  # unsteady Stokes lands near, not on, the target
    assume(zeta <= 5.0)
    w0 = system.natural_angular_frequency_rad_per_s
    a = system.amplitude_scale_m
    omega = w0 * (1.0 + 2.0 * zeta)
    h = omega_h / omega
    n_steps = max(1, math.ceil(periods * 2.0 * math.pi / w0 / h))
    t, x, _ = run(solver.RK4, system, h, n_steps)
    exact_x, exact_v = system.exact(t)

    # The closed form starts where the system does (and the run's grid starts at t = 0).
    assert t[0] == 0.0
    x_eq = system.equilibrium_position_m
    assert abs(exact_x[0] - system.initial_position_m) <= 4 * EPS * (abs(x_eq) + abs(system.initial_position_m))
    assert abs(exact_v[0] - system.initial_velocity_m_per_s) <= 4 * EPS * abs(system.initial_velocity_m_per_s)

    periods_run = w0 * t[-1] / (2.0 * math.pi)
    w0h = w0 * h
    bound = rk4_error_constant(zeta, omega_h, n_steps) * w0h**4 * a * (periods_run + 1.0)
    roundoff = 16.0 * EPS * n_steps * (a + abs(x_eq))
    error = float(np.max(np.abs(x - exact_x)))
    assert error <= bound + roundoff, f"max |x - x_exact| = {error:.3e} m > bound {bound:.3e} m (zeta {zeta:.3g}, w0 h {w0h:.3g})"
    if zeta == 0.0 and periods_run >= 2.0:
        # Undamped, the error is the accumulated phase error N (w0 h)^5 / 120 times A: the bound is tight.
        assert error >= 0.8 * 2.0 * math.pi * periods_run * w0h**4 * a / 120.0


# --- 3. Explicit Euler: the stability limit w0 tau = 2 zeta (regression) -------------------------------


@PROPERTY
@given(
    mass=masses,
    radius=radii,
    k=stiffnesses,
    rho=densities,
    zeta=between(0.01, 0.2),
    ratio=st.one_of(between(0.2, 0.95), between(1.05, 3.0)),
    x0=positions,
    v0=velocities,
)
def test_regression_euler_instability_warning_and_energy_growth_exactly_when_w0_tau_exceeds_two_zeta(
    mass, radius, k, rho, zeta, ratio, x0, v0
) -> None:
    """Explicit Euler on ``x'' + 2 zeta w0 x' + w0^2 x = 0`` has ``det M = 1 - 2 zeta w0 tau + (w0 tau)^2``:

    its amplitude grows exactly when ``w0 tau > 2 zeta`` (for ``zeta < 1``; the trace condition then holds
    as well). ``simulate`` must warn "euler is unstable ..." exactly then (tau = ``ratio`` x 2 zeta / w0,
    never within 5 % of the limit), report the limit as the largest stable step, and the Euler energy
    must grow: the run lasts long enough for ``det^N`` (the mean growth of the energy) to reach 1e4, far
    above the factor by which the energy swings within a period and far below the divergence guard.
    """
    system = linear_system(LAWS["stokes"], mass, radius, k, rho, zeta, x0, v0, False, Orientation.HORIZONTAL, 0.0)
    assume(system.amplitude_scale_m >= MIN_AMPLITUDE_M)
    w0 = system.natural_angular_frequency_rad_per_s
    zeta = system.damping_ratio
    tau = ratio * 2.0 * zeta / w0
    growth_per_step = w0 * tau * (w0 * tau - 2.0 * zeta)  # det M - 1
    n_steps = 2000 if ratio < 1.0 else max(math.ceil(math.log(ENERGY_GROWTH) / math.log1p(growth_per_step)), 2)
    out = simulate(system, Numerics(n_steps * tau, tau, ("euler", "exact"), 1e-6, 1e-9, 200))
    warned = [w for w in out["warnings"] if w.startswith("euler is unstable")]
    euler = out["results"]["euler"]
    unstable = w0 * tau > 2.0 * zeta
    assert bool(warned) == unstable, out["warnings"]
    assert not euler["diverged"]
    if unstable:
        assert math.isclose(euler["largest_stable_time_step_s"], 2.0 * zeta / w0, rel_tol=1e-9)
        energy = np.asarray(euler["energy_j"])
        assert energy[-1] > energy[0], f"{n_steps} steps at w0 tau = {w0 * tau:.3g} > 2 zeta = {2 * zeta:.3g}, yet no growth"
    else:
        assert euler["largest_stable_time_step_s"] == tau


# --- 4. Other invariants ------------------------------------------------------------------------


@PROPERTY
@given(
    mass=masses,
    radius=radii,
    k=stiffnesses,
    rho=densities,
    x0=positions,
    v0=velocities,
    orientation=orientations,
    g=gravities,
    w0h=between(0.01, 1.95),
    n_steps=st.integers(100, 5000),
)
def test_semi_implicit_euler_conserves_its_modified_energy_without_damping(
    mass, radius, k, rho, x0, v0, orientation, g, w0h, n_steps
) -> None:
    """Without drag, ``v += h a; x += h v`` conserves ``I = v^2 + w0^2 u^2 - h w0^2 u v`` (``u = x - x_eq``) exactly.

    Since ``2 |w0 u v| <= w0^2 u^2 + v^2``, ``I`` lies between ``(1 -/+ w0 h / 2)`` times ``w0^2 u^2 + v^2``,
    so for ``w0 h < 2`` the energy stays within ``[E_I / (1 + w0 h / 2), E_I / (1 - w0 h / 2)]`` with
    ``E_I = m_eff I / 2``: bounded for ever, however many steps.
    """
    system = SphereOnSpring(mass, radius, k, 0.0, rho, x0, v0, LAWS["stokes"], orientation=orientation, gravity_m_per_s2=g)
    assume(system.amplitude_scale_m >= MIN_AMPLITUDE_M)
    w0 = system.natural_angular_frequency_rad_per_s
    h = w0h / w0
    _, x, v = run(solver.SEMI_IMPLICIT_EULER, system, h, n_steps)
    u = x - system.equilibrium_position_m
    invariant = v**2 + w0**2 * u**2 - h * w0**2 * u * v
    scale = 0.5 * system.effective_mass_kg
    slack = 1e-12 * n_steps**0.5 * invariant[0] + energy_roundoff(system) / scale
    assert np.max(np.abs(invariant - invariant[0])) <= slack
    energy = system.mechanical_energy_j(x, v) / scale
    assert energy.max() <= invariant[0] / (1.0 - w0h / 2.0) + slack
    assert energy.min() >= invariant[0] / (1.0 + w0h / 2.0) - slack


@PROPERTY
@given(
    w0=log_uniform(1e-2, 1e3),
    x0=between(-1.0, 1.0),
    v0_over_w0=between(-1.0, 1.0),
    delta=log_uniform(1e-13, 1e-4),
    span=between(0.1, 40.0),
)
def test_closed_form_is_continuous_across_critical_damping(w0, x0, v0_over_w0, delta, span) -> None:
    """``x(t; gamma)`` is analytic in ``gamma``; its derivative obeys ``y'' + 2 gamma y' + w0^2 y = -2 x'``.

    With ``|x'| <= w0 A`` (energy) and the near-critical Green's function integrating to about ``1 / w0^2``,
    ``|dx/dgamma| <= 2 A / w0`` and ``|dv/dgamma| <= 1.5 A``. So from ``gamma = w0 (1 - delta)``
    (underdamped branch) to ``w0 (1 + delta)`` (overdamped branch) ``x`` moves by at most ``4 delta A``
    and ``v`` by ``3 delta w0 A``; down to ``delta = 1e-13``, where a formula that subtracts the two
    exponentials would lose everything to cancellation. At ``gamma = w0`` it is ``(x0 + (v0 + w0 x0) t) e^{-w0 t}``.
    """
    v0 = v0_over_w0 * w0
    a = math.hypot(x0, v0_over_w0)
    assume(a >= MIN_AMPLITUDE_M)
    t = np.linspace(0.0, span / w0, 801)
    below_x, below_v = free_motion(t, x0, v0, w0 * (1.0 - delta), w0)
    above_x, above_v = free_motion(t, x0, v0, w0 * (1.0 + delta), w0)
    at_x, _ = free_motion(t, x0, v0, w0, w0)
    roundoff = 1e-13 * a
    assert np.max(np.abs(above_x - below_x)) <= 4.5 * delta * a + roundoff
    assert np.max(np.abs(above_v - below_v)) <= (3.5 * delta * a + roundoff) * w0
    assert np.max(np.abs(at_x - (x0 + (v0 + w0 * x0) * t) * np.exp(-w0 * t))) <= roundoff


@PROPERTY
@given(s=log_uniform(1e-4, 1e8), zeta=between(1e-3, 0.99), h_over_limit=log_uniform(0.1, 100.0))
def test_euler_largest_stable_step_is_two_zeta_over_w0(s, zeta, h_over_limit) -> None:
    """Underdamped, Euler is stable for ``h <= 2 zeta / w0 = d / s`` and no larger: the search must land there."""
    w0 = math.sqrt(s)
    d = 2.0 * zeta * w0
    limit = d / s
    h = h_over_limit * limit
    assume(abs(h_over_limit - 1.0) > 1e-9)  # at the limit itself the verdict rests on h's last bit (exactly decided)
    largest = solver.largest_stable_step(solver.EULER, h, s, d)
    if h < limit:
        assert largest == h
    else:
        assert largest is not None
        assert math.isclose(largest, limit, rel_tol=1e-12)


@PROPERTY
@given(s=log_uniform(1e-4, 1e8), h_over_limit=log_uniform(0.1, 10.0))
def test_undamped_stability_limits(s, h_over_limit) -> None:
    """Without damping: Euler is never stable; semi-implicit Euler up to ``w0 h = 2``; rk4 up to ``2 sqrt(2)``."""
    w0 = math.sqrt(s)
    assert solver.largest_stable_step(solver.EULER, h_over_limit / w0, s, 0.0) is None
    for tableau, limit in ((solver.SEMI_IMPLICIT_EULER, 2.0 / w0), (solver.RK4, 2.0 * math.sqrt(2.0) / w0)):
        h = h_over_limit * limit
        largest = solver.largest_stable_step(tableau, h, s, 0.0)
        assert largest is not None
        assert math.isclose(largest, min(h, limit), rel_tol=1e-12)


@PROPERTY
@given(
    t_end=log_uniform(limits.DURATION_MIN_S, limits.DURATION_MAX_S),
    steps_wanted=log_uniform(1.0, 1e6),
    max_points=st.integers(limits.MAX_POINTS_MIN, limits.MAX_POINTS_MAX),
)
def test_step_plan_ends_exactly_at_the_duration_and_bounds_the_output(t_end, steps_wanted, max_points) -> None:
    """Full steps of ``h`` then one shorter step land on ``t_end``; at most ``max_points + 1`` samples, both ends kept."""
    h = t_end / steps_wanted
    plan = solver.plan_steps(t_end, h, max_points, WHOLE_STEPS_REL_TOL)
    assert 0.0 <= plan.h_last < h * (1.0 + 1e-9)
    assert math.isclose(plan.n_full * h + plan.h_last, t_end, rel_tol=1e-9)
    times = plan.sample_times
    assert times[0] == 0.0
    assert times[-1] == t_end
    assert np.all(np.diff(times) > 0.0)
    assert len(times) == plan.n_samples <= max_points + 1
