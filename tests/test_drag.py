"""Drag laws, added mass, gravity and buoyancy: hand-checked forces, limits, and energy bookkeeping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from app import solver
from app.model.drag import DRAG_LAWS as LAWS
from app.model.drag import DragLaw
from app.model.drag.base import number
from app.model.sphere import Orientation, SphereOnSpring
from app.simulation.errors import RefusedError
from app.simulation.run import Numerics, simulate

WATER = (1.0e-3, 1000.0)
GLYCERIN = (1.412, 1261.0)


def sphere(law: DragLaw, fluid: tuple[float, float] = WATER, radius: float = 0.005, **kw) -> SphereOnSpring:
    return SphereOnSpring(0.5, radius, 10.0, fluid[0], fluid[1], 0.1, 0.0, drag_law=law, **kw)


# --- forces at a few Reynolds numbers, checked by hand -----------------------------------
def test_stokes_force_by_hand() -> None:
    s = sphere(LAWS["stokes"], radius=0.01)
    assert float(s.drag_force_n(1e-4)) == pytest.approx(6 * math.pi * 1e-3 * 0.01 * 1e-4, rel=1e-12)  # 1.885e-8 N
    assert float(s.drag_force_n(1e-4)) == pytest.approx(1.88496e-8, rel=1e-5)


def test_quadratic_force_by_hand() -> None:
    s = sphere(LAWS["quadratic"], radius=0.05)
    # 1/2 * 1000 * 0.47 * pi * 0.05^2 * 0.5^2 = 0.46142 N
    assert float(s.drag_force_n(0.5)) == pytest.approx(0.461426, rel=1e-5)
    assert float(s.drag_force_n(-0.5)) == pytest.approx(-0.461426, rel=1e-5)


@pytest.mark.parametrize(
    ("reynolds", "force_n"),
    [
        (10.0, 1.6301e-7),  # 6 pi eta r v (1 + 0.15 * 10^0.687), v = 1e-3 m/s
        (100.0, 6 * math.pi * 1e-3 * 0.005 * 0.01 * (1 + 0.15 * 100**0.687)),  # v = 1e-2 m/s: 4.287e-6 N
        (5000.0, 4.3197e-3),  # 1/2 rho 0.44 pi r^2 v^2, v = 0.5 m/s
    ],
)
def test_schiller_naumann_force_by_hand(reynolds: float, force_n: float) -> None:
    s = sphere(LAWS["schiller_naumann"])  # d = 1 cm in water: Re = 1e4 v
    v = reynolds * 1e-3 / (1000.0 * 0.01)
    assert float(s.reynolds_number(v)) == pytest.approx(reynolds)
    assert float(s.drag_force_n(v)) == pytest.approx(force_n, rel=2e-4)


@pytest.mark.parametrize("reynolds", [0.5, 10.0, 500.0])
def test_schiller_naumann_drag_coefficient_form(reynolds: float) -> None:
    s = sphere(LAWS["schiller_naumann"])
    v = reynolds * 1e-3 / (1000.0 * 0.01)
    cd = float(s.drag_force_n(v)) / (0.5 * 1000.0 * math.pi * 0.005**2 * v * v)
    assert cd == pytest.approx(24 / reynolds * (1 + 0.15 * reynolds**0.687), rel=1e-12)


def test_schiller_naumann_is_continuous_where_it_meets_the_newton_regime() -> None:
    """The join is where 24/Re (1 + 0.15 Re^0.687) = 0.44 (Re = 988.9), so the force does not jump there."""
    from scipy.optimize import brentq

    from app.model.drag.schiller_naumann import NEWTON_DRAG_COEFFICIENT, RE_MAX

    meeting = brentq(lambda re: 24 / re * (1 + 0.15 * re**0.687) - NEWTON_DRAG_COEFFICIENT, 100.0, 5000.0, xtol=1e-13)
    assert pytest.approx(meeting, rel=1e-13) == RE_MAX
    s = sphere(LAWS["schiller_naumann"])
    v_join = RE_MAX * 1e-3 / (1000.0 * 0.01)
    below, above = (float(s.drag_force_n(v_join * (1 + d))) for d in (-1e-12, 1e-12))
    assert above == pytest.approx(below, rel=1e-10)  # the old switch at Re = 1000 jumped by 0.39 %
    assert (0.0, pytest.approx(v_join)) == LAWS["schiller_naumann"].nonsmooth_speeds_m_per_s(s)


def test_schiller_naumann_tends_to_stokes() -> None:
    sn, st = sphere(LAWS["schiller_naumann"]), sphere(LAWS["stokes"])
    for v in (1e-6, 1e-8, 1e-10):  # Re = 1e-2 ... 1e-6
        assert float(sn.drag_force_n(v)) / float(st.drag_force_n(v)) == pytest.approx(1.0, abs=0.15 * (1e4 * v) ** 0.687 * 1.01)
    assert float(sn.drag_force_n(1e-10)) / float(st.drag_force_n(1e-10)) == pytest.approx(1.0, abs=2e-5)  # Re = 1e-6


def test_harmonic_balance_of_quadratic_drag() -> None:
    s = sphere(LAWS["quadratic"], radius=0.05)
    beta = 0.5 * 1000.0 * 0.47 * math.pi * 0.05**2
    w = math.sqrt(10.0 / 0.5)
    assert s.effective_damping_kg_per_s == pytest.approx(8 / (3 * math.pi) * beta * w * 0.1, rel=1e-9)


# --- added mass, gravity and buoyancy --------------------------------------------------------
def test_added_mass_changes_the_natural_frequency_of_the_exact_solution() -> None:
    s = sphere(LAWS["stokes"], radius=0.05, added_mass=True)
    m_eff = 0.5 + 0.5 * 1000.0 * 4 / 3 * math.pi * 0.05**3
    assert s.effective_mass_kg == pytest.approx(m_eff)
    assert s.natural_angular_frequency_rad_per_s == pytest.approx(math.sqrt(10.0 / m_eff))
    t = np.linspace(0.1, 3.0, 30)
    h = 1e-4
    x_minus, _ = s.exact(t - h)
    x, v = s.exact(t)
    x_plus, _ = s.exact(t + h)
    residual = m_eff * (x_plus - 2 * x + x_minus) / h**2 + s.stokes_drag_coefficient_kg_per_s * v + 10.0 * x
    assert np.max(np.abs(residual)) < 1e-5


def test_vertical_equilibrium_and_motion_about_it() -> None:
    kwargs = {"radius": 0.03, "added_mass": True}
    horizontal = sphere(LAWS["stokes"], GLYCERIN, **kwargs)
    x_eq = (0.5 - 1261.0 * 4 / 3 * math.pi * 0.03**3) * 9.80665 / 10.0
    vertical = SphereOnSpring(0.5, 0.03, 10.0, *GLYCERIN, 0.1 + x_eq, 0.0, orientation=Orientation.VERTICAL, added_mass=True)
    assert vertical.equilibrium_position_m == pytest.approx(x_eq, rel=1e-12)
    t = np.linspace(0, 5, 51)
    np.testing.assert_allclose(vertical.exact(t)[0] - x_eq, horizontal.exact(t)[0], atol=1e-15)
    numerics = Numerics(5.0, 0.001, ("rk4", "rk45"), 1e-9, 1e-12, 50)
    up, flat = simulate(vertical, numerics), simulate(horizontal, numerics)
    for name in ("rk4", "rk45"):
        np.testing.assert_allclose(np.asarray(up["results"][name]["x_m"]) - x_eq, flat["results"][name]["x_m"], atol=1e-9)


def test_a_light_sphere_rests_above_the_unloaded_length() -> None:
    ball = SphereOnSpring(0.01, 0.03, 10.0, *WATER, 0.0, orientation=Orientation.VERTICAL)  # 88 kg/m3, a ping-pong ball
    assert ball.lighter_than_fluid
    assert ball.equilibrium_position_m < 0
    out = simulate(ball, Numerics(2.0, 0.001, ("rk4",), 1e-6, 1e-9, 10))
    assert any("lighter than the fluid" in w for w in out["warnings"])


@pytest.mark.parametrize(
    ("mass_kg", "spring_n_per_m", "fluid", "expected"),
    [
        (0.5, 10.0, (1.526e-3, 13534.0), "compressed by 6.46 m"),  # the default sphere in mercury: it floats, 65 diameters
        (5.0, 1.0, WATER, "stretched by 43.9 m"),  # a heavy sphere on a soft spring
        (0.5, 10.0, GLYCERIN, None),  # 1.6 diameters above: plausible
    ],
)
def test_an_implausible_rest_position_is_warned_about(mass_kg: float, spring_n_per_m: float, fluid: tuple, expected: str | None) -> None:
    s = SphereOnSpring(mass_kg, 0.05, spring_n_per_m, *fluid, 0.1, orientation=Orientation.VERTICAL)
    out = simulate(s, Numerics(1.0, 0.01, ("rk4",), 1e-6, 1e-9, 10))
    far = [w for w in out["warnings"] if "sphere diameters" in w]
    if expected is None:
        assert not far
    else:
        assert len(far) == 1, out["warnings"]
        assert expected in far[0]
    horizontal = simulate(SphereOnSpring(mass_kg, 0.05, spring_n_per_m, *fluid, 0.1), Numerics(1.0, 0.01, ("rk4",), 1e-6, 1e-9, 10))
    assert not [w for w in horizontal["warnings"] if "sphere diameters" in w]


# --- reference solutions and errors -------------------------------------------------------------
@pytest.mark.parametrize("law", [LAWS["quadratic"], LAWS["schiller_naumann"]])
def test_nonlinear_laws_are_measured_against_a_reference(law: DragLaw) -> None:
    s = sphere(law, radius=0.05)
    out = simulate(s, Numerics(5.0, 0.001, ("rk4", "rk45", "reference"), 1e-8, 1e-11, 100))
    assert out["system"]["error_reference"] == "reference"
    assert out["results"]["reference"]["kind"] == "reference"
    assert out["results"]["rk4"]["max_abs_error_m"] < 1e-8
    with pytest.raises(RefusedError, match=r"exact is unavailable: drag=\w+ has no closed form"):
        simulate(s, Numerics(5.0, 0.001, ("rk4", "exact"), 1e-6, 1e-9, 100))


def test_default_water_run_says_stokes_is_wrong_here() -> None:
    eta, rho, r = 1.0016e-3, 998.21, 0.05
    out = simulate(SphereOnSpring(0.5, r, 10.0, eta, rho, 0.1), Numerics(10.0, 0.01, ("rk4", "exact"), 1e-6, 1e-9, 100))
    assert out["system"]["valid_drag_law"] == "schiller_naumann"
    # barely damped: the peak speed is w0 x0 at the first zero crossing
    reynolds = rho * math.sqrt(10.0 / 0.5) * 0.1 * 2 * r / eta
    assert out["system"]["max_reynolds_number"] == pytest.approx(reynolds, rel=1e-3)
    expected = f"Re reaches {number(out['system']['max_reynolds_number'])}"
    assert any(w.startswith(expected) and "Stokes drag" in w and "use schiller_naumann" in w for w in out["warnings"])
    assert any("set added_mass=true" in w for w in out["warnings"])


# --- energy bookkeeping with every law ------------------------------------------------------------
@pytest.mark.parametrize("law", [law for law in LAWS.values() if not law.has_memory])
@pytest.mark.parametrize("fluid", [WATER, GLYCERIN])
def test_energy_never_increases_and_drag_work_accounts_for_the_loss(law: DragLaw, fluid: tuple[float, float]) -> None:
    s = sphere(law, fluid, radius=0.03, added_mass=True)
    duration, h = 5.0, 1e-4
    plan = solver.plan_steps(duration, h, 50_000, 1e-9)
    run = solver.integrate_fixed(solver.RK4, s.dynamics, s.acceleration_parameters, 0.1, 0.0, plan, 1e6)
    energy = s.mechanical_energy_j(run.x, run.v)
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    work = trapezoid(s.drag_force_n(run.v) * run.v, plan.sample_times)
    assert energy[0] - energy[-1] == pytest.approx(work, rel=1e-6, abs=1e-12 * energy[0])


# --- the spring's own mass (Rayleigh) ------------------------------------------------------------
def test_a_third_of_the_springs_mass_moves_and_half_its_weight_hangs() -> None:
    from app.model.sphere import spring_fundamental_ratio

    light = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1, orientation=Orientation.VERTICAL)
    heavy = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1, orientation=Orientation.VERTICAL, spring_mass_kg=0.3)
    assert heavy.effective_mass_kg == pytest.approx(light.effective_mass_kg + 0.1, rel=1e-12)
    assert heavy.equilibrium_position_m == pytest.approx(light.equilibrium_position_m + 0.15 * 9.80665 / 10.0, rel=1e-12)
    # the exact fundamental of a spring as heavy as its load: beta tan beta = 1, beta = 0.860333589 (French, ch. 6)
    assert spring_fundamental_ratio(1.0, 1.0) == pytest.approx(0.860333589 * math.sqrt(4.0 / 3.0), rel=1e-9)
    assert spring_fundamental_ratio(1.0, 1e-6) == pytest.approx(1.0, abs=1e-9)
    out = simulate(heavy, Numerics(10.0, 0.01, ("rk4", "exact"), 1e-6, 1e-9, 1001, energy_terms=True))
    assert out["system"]["effective_mass_kg"] == pytest.approx(0.6, rel=1e-12)
    assert any(m["name"] == "rayleigh" for m in out["system"]["models"])
    # energy bookkeeping with the spring's share of kinetic energy: the loss is the drag's work
    run = out["results"]["rk4"]
    work = trapezoid(heavy.drag_force_n(np.array(run["v_m_per_s"])) * np.array(run["v_m_per_s"]), out["t_s"])
    assert run["energy_j"][0] - run["energy_j"][-1] == pytest.approx(work, rel=1e-3)
    warned = simulate(
        SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1, spring_mass_kg=2.0), Numerics(5.0, 0.01, ("exact",), 1e-6, 1e-9, 11)
    )
    assert any("Rayleigh's third" in w for w in warned["warnings"])
    assert not any("Rayleigh's third" in w for w in out["warnings"])
