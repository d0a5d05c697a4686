"""The physical model against independent truths: the matrix exponential, the ODE itself, energy bookkeeping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import expm

from app.model.regimes import Regime
from app.model.sphere import SphereOnSpring

MASS, RADIUS, K = 0.5, 0.05, 10.0


def with_zeta(zeta: float, x0: float = 0.1, v0: float = 0.0, mass: float = MASS, k: float = K) -> SphereOnSpring:
    """The default sphere in a fluid whose viscosity gives damping ratio ``zeta``."""
    eta = zeta * 2.0 * math.sqrt(k * mass) / (6.0 * math.pi * RADIUS)
    return SphereOnSpring(mass, RADIUS, k, eta, 1000.0, x0, v0)


def flow(system: SphereOnSpring, t: np.ndarray) -> np.ndarray:
    """Independent truth: ``y(t) = expm(J t) y0`` for ``y = [x, v]``."""
    jac = np.array(
        [[0.0, 1.0], [-system.spring_constant_n_per_m / system.mass_kg, -system.stokes_drag_coefficient_kg_per_s / system.mass_kg]]
    )
    y0 = np.array([system.initial_position_m, system.initial_velocity_m_per_s])
    return np.array([expm(jac * ti) @ y0 for ti in t]).T


REGIMES = {
    "undamped": (0.0, Regime.UNDAMPED),
    "underdamped": (0.2, Regime.UNDERDAMPED),
    "critical": (1.0, Regime.CRITICALLY_DAMPED),
    "overdamped": (3.0, Regime.OVERDAMPED),
}


@pytest.mark.parametrize("name", REGIMES)
@pytest.mark.parametrize("v0", [0.0, -0.3])
def test_exact_matches_matrix_exponential(name: str, v0: float) -> None:
    zeta, regime = REGIMES[name]
    system = with_zeta(zeta, v0=v0)
    assert system.regime is regime
    t = np.linspace(0.0, 8.0, 41)
    x, v = system.exact(t)
    truth = flow(system, t)
    scale = max(abs(system.initial_position_m), abs(v0) / system.natural_angular_frequency_rad_per_s)
    np.testing.assert_allclose(x, truth[0], atol=1e-13 * scale, rtol=1e-11)
    np.testing.assert_allclose(v, truth[1], atol=1e-13 * scale * system.natural_angular_frequency_rad_per_s, rtol=1e-11)


@pytest.mark.parametrize("name", REGIMES)
def test_exact_satisfies_the_equation_and_initial_conditions(name: str) -> None:
    system = with_zeta(REGIMES[name][0], v0=0.25)
    x0, v0 = system.exact(0.0)
    assert float(x0) == pytest.approx(system.initial_position_m, abs=1e-15)
    assert float(v0) == pytest.approx(system.initial_velocity_m_per_s, abs=1e-15)
    t = np.linspace(0.1, 5.0, 50)
    h = 1e-4
    x_minus, _ = system.exact(t - h)
    x_mid, v_mid = system.exact(t)
    x_plus, _ = system.exact(t + h)
    velocity_fd = (x_plus - x_minus) / (2 * h)
    acceleration_fd = (x_plus - 2 * x_mid + x_minus) / h**2
    np.testing.assert_allclose(velocity_fd, v_mid, atol=1e-7)  # truncation h^2 x'''/6
    m, c, k = system.mass_kg, system.stokes_drag_coefficient_kg_per_s, system.spring_constant_n_per_m
    residual = m * acceleration_fd + c * v_mid + k * x_mid
    assert np.max(np.abs(residual)) < 1e-5 * k * 0.25  # FD truncation ~h^2, rounding ~eps/h^2


@pytest.mark.parametrize("offset", [1e-13, 1e-10, 1e-8, 1e-6, 1e-4])
@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_no_cancellation_near_critical_damping(offset: float, side: float) -> None:
    system = with_zeta(1.0 + side * offset, v0=0.05)
    t = np.linspace(0.0, 10.0, 101)
    x, v = system.exact(t)
    truth = flow(system, t)
    np.testing.assert_allclose(x, truth[0], rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(v, truth[1], rtol=1e-10, atol=1e-15)


def test_undamped_is_a_cosine() -> None:
    system = SphereOnSpring(MASS, RADIUS, K, 0.0, 1000.0, 0.1, 0.2)
    w0 = system.natural_angular_frequency_rad_per_s
    t = np.linspace(0, 30, 301)
    x, v = system.exact(t)
    np.testing.assert_allclose(x, 0.1 * np.cos(w0 * t) + 0.2 / w0 * np.sin(w0 * t), atol=1e-14)
    np.testing.assert_allclose(v, -0.1 * w0 * np.sin(w0 * t) + 0.2 * np.cos(w0 * t), atol=1e-13)
    assert system.regime is Regime.UNDAMPED
    assert system.quality_factor is None
    assert system.decay_time_s is None
    assert system.logarithmic_decrement == 0.0


def test_heavily_overdamped_small_sphere_in_honey() -> None:
    system = SphereOnSpring(1e-5, 1e-3, 1.0, 10.0, 1420.0, 0.01, 0.0)
    assert system.regime is Regime.OVERDAMPED
    slow, fast = system.eigenvalues_per_s
    assert abs(fast.real) / abs(slow.real) > 10
    t = np.geomspace(1e-6, 1.0, 60)
    truth = flow(system, t)
    x, v = system.exact(t)
    np.testing.assert_allclose(x, truth[0], rtol=1e-9, atol=1e-16)
    np.testing.assert_allclose(v, truth[1], rtol=1e-9, atol=1e-14)


@pytest.mark.parametrize(
    ("zeta", "expected"),
    [
        (0.0, Regime.UNDAMPED),
        (1e-13, Regime.UNDAMPED),
        (1e-6, Regime.UNDERDAMPED),
        (0.999, Regime.UNDERDAMPED),
        (1 - 1e-9, Regime.CRITICALLY_DAMPED),
        (1 + 1e-9, Regime.CRITICALLY_DAMPED),
        (1.001, Regime.OVERDAMPED),
    ],
)
def test_regime_uses_a_tolerance(zeta: float, expected: Regime) -> None:
    assert with_zeta(zeta).regime is expected


def test_derived_quantities() -> None:
    system = with_zeta(0.1)
    m, k, c = system.mass_kg, system.spring_constant_n_per_m, system.stokes_drag_coefficient_kg_per_s
    assert system.stokes_drag_coefficient_kg_per_s == pytest.approx(6 * math.pi * system.viscosity_pa_s * RADIUS)
    assert system.damping_ratio == pytest.approx(0.1, rel=1e-12)
    assert system.natural_angular_frequency_rad_per_s == pytest.approx(math.sqrt(k / m))
    assert system.damped_angular_frequency_rad_per_s == pytest.approx(math.sqrt(k / m) * math.sqrt(1 - 0.01))
    assert system.quality_factor == pytest.approx(5.0)
    assert system.decay_time_s == pytest.approx(2 * m / c)
    assert system.sphere_density_kg_m3 == pytest.approx(m / (4 / 3 * math.pi * RADIUS**3))
    # the logarithmic decrement is the log ratio of displacements one damped period apart
    period = system.damped_period_s
    assert period is not None
    x_a, _ = system.exact(0.7)
    x_b, _ = system.exact(0.7 + period)
    assert system.logarithmic_decrement == pytest.approx(math.log(float(x_a) / float(x_b)), rel=1e-9)
    assert with_zeta(2.0).damped_angular_frequency_rad_per_s is None
    assert with_zeta(2.0).logarithmic_decrement is None


@pytest.mark.parametrize("zeta", [0.05, 1.0, 4.0])
def test_energy_lost_equals_work_done_by_drag(zeta: float) -> None:
    system = with_zeta(zeta, v0=0.2)
    duration = 6.0
    c = system.stokes_drag_coefficient_kg_per_s
    work, _ = quad(lambda s: c * float(system.exact(s)[1]) ** 2, 0.0, duration, limit=200, epsabs=1e-14)
    e0 = system.mechanical_energy_j(system.initial_position_m, system.initial_velocity_m_per_s)
    e1 = system.mechanical_energy_j(*system.exact(duration))
    assert e0 - e1 == pytest.approx(work, rel=1e-8)


@pytest.mark.parametrize(("zeta", "v0", "x0"), [(0.0, 0.0, 0.1), (0.02, 0.3, 0.1), (0.7, 0.0, -0.2), (1.0, 0.1, 0.1), (50.0, 0.0, 0.1)])
def test_peak_speed_matches_a_dense_scan(zeta: float, v0: float, x0: float) -> None:
    system = with_zeta(zeta, x0=x0, v0=v0)
    duration = 20.0
    t = np.concatenate([np.linspace(0, duration, 400_001), np.geomspace(1e-9, duration, 100_001)])
    brute = float(np.max(np.abs(system.exact(t)[1])))
    assert system.peak_speed_m_per_s(duration) == pytest.approx(brute, rel=1e-6)


def test_reynolds_number() -> None:
    system = SphereOnSpring(MASS, RADIUS, K, 1e-3, 1000.0, 0.1, 0.0)
    assert system.reynolds_number(0.5) == pytest.approx(1000.0 * 0.5 * 0.1 / 1e-3)
    assert SphereOnSpring(MASS, RADIUS, K, 0.0, 0.0, 0.1).reynolds_number(1.0) is None


def test_decay_time_is_the_e_folding_time_in_every_damped_regime() -> None:
    for zeta in (0.3, 1.0):  # up to critical damping the envelope is e^{-gamma t}
        system = with_zeta(zeta, mass=0.01, k=1.0)
        assert system.decay_time_s == pytest.approx(2 * system.mass_kg / system.stokes_drag_coefficient_kg_per_s)
    system = with_zeta(47.0, mass=0.01, k=1.0)  # overdamped: the slow exponential sets the pace
    tau = system.decay_time_s
    assert tau is not None
    late = 5.0 * tau
    assert float(system.exact(late)[0]) / float(system.exact(late + tau)[0]) == pytest.approx(math.e, rel=1e-6)
    assert tau > 100 * 2 * system.mass_kg / system.stokes_drag_coefficient_kg_per_s


def test_the_closed_form_peak_speed_is_the_sampled_maximum() -> None:
    """The peak |v| from the extremum's exact time, against the maximum over a dense grid, in every regime and near zeta = 1."""
    from app.model.closed_form import free_motion, peak_speeds

    rng = np.random.default_rng(20240613)
    for _ in range(400):
        w0 = 10 ** rng.uniform(-2, 3)
        zeta = 1 + rng.choice([-1, 1]) * 10 ** rng.uniform(-13, -3) if rng.random() < 0.2 else 10 ** rng.uniform(-4, 2)
        x0, v0 = rng.uniform(-1, 1), (rng.uniform(-1, 1) * w0 if rng.random() < 0.7 else 0.0)
        duration = 10 ** rng.uniform(-2, 3) / w0
        t = np.union1d(np.linspace(0, duration, 100_001), np.geomspace(duration * 1e-12, duration, 10_001))
        sampled = np.abs(free_motion(t, x0, v0, zeta * w0, w0)[1]).max()
        peak = peak_speeds(duration, [x0], [v0], [zeta * w0], [w0])[0]
        assert sampled * (1 - 1e-12) <= peak <= sampled * (1 + 1e-3) + 1e-300, (w0, zeta, x0, v0, duration)
