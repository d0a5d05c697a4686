"""The reference for forces with kinks: restarted at each kink, against a law whose motion is known piece by piece."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from app import solver
from app.model.drag import DRAG_LAWS, DragLaw, register, unregister
from app.model.sphere import SphereOnSpring
from app.simulation.budget import AdaptiveBudget, WorkLimits
from app.simulation.methods import REFERENCE_ATOL_FRACTION, REFERENCE_RTOL
from app.simulation.run import Numerics, reference_solution, simulate
from app.simulation.studies import convergence

FORWARD, BACKWARD = 0.8, 2.4  # damping [kg/s] while v > 0 and while v < 0: the force's slope jumps at v = 0


def bilinear_acceleration(t, x, v, p):  # noqa: ARG001
    """``a = -(k/m) x - (c_+/m) v`` for v > 0, ``(c_-/m) v`` for v < 0."""
    return -p[0] * x - (p[2] if v > 0.0 else p[3]) * v + p[1]


class BilinearDrag(DragLaw):
    """A toy law with a kink at v = 0 whose motion is a damped oscillation in every half swing."""

    name = "toy_bilinear"
    label = "Toy bilinear"
    prose = "toy bilinear damping"
    formula = "F = c+ v (v > 0), c- v (v < 0)"
    description = "A law that exists only in the test suite."
    reference = "the test suite"
    linear = False
    reynolds_range = (0.0, math.inf)
    priority = 99
    dynamics = solver.Dynamics("toy_bilinear", bilinear_acceleration)
    cost_per_evaluation_ns = 1.0

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        return (FORWARD / system.effective_mass_kg, BACKWARD / system.effective_mass_kg)

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:  # noqa: ARG002
        v = np.asarray(v, dtype=np.float64)
        return np.where(v > 0.0, FORWARD, BACKWARD) * v

    def nonsmooth_speeds_m_per_s(self, system: SphereOnSpring) -> tuple[float, ...]:  # noqa: ARG002
        return (0.0,)


@pytest.fixture
def bilinear() -> Iterator[DragLaw]:
    law = register(BilinearDrag())
    yield law
    unregister(law.name)


def piecewise_exact(t: np.ndarray, m: float, k: float, x0: float) -> np.ndarray:
    """From rest at x0: each half swing between turning points is a damped oscillation with its own damping, in closed form."""
    x = np.empty_like(t)
    start, position = 0.0, x0
    while start < t[-1]:
        c = FORWARD if position < 0.0 else BACKWARD  # from a negative turning point the sphere moves with v > 0
        gamma, w0 = c / (2 * m), math.sqrt(k / m)
        wd = math.sqrt(w0 * w0 - gamma * gamma)
        end = start + math.pi / wd
        inside = (t >= start) & (t <= end)
        tau = t[inside] - start
        x[inside] = position * np.exp(-gamma * tau) * (np.cos(wd * tau) + gamma / wd * np.sin(wd * tau))
        start, position = end, -position * math.exp(-gamma * math.pi / wd)
    return x


def test_the_restarted_reference_follows_the_piecewise_closed_form(bilinear: DragLaw) -> None:
    system = SphereOnSpring(0.5, 0.05, 10.0, 1e-3, 1000.0, 0.1, 0.0, drag_law=bilinear)
    t = np.linspace(0.0, 10.0, 257)
    truth = piecewise_exact(t, 0.5, 10.0, 0.1)
    reference, _ = reference_solution(system, 10.0, t, AdaptiveBudget(WorkLimits(10.0)))
    assert np.max(np.abs(reference.x - truth)) < 1e-13 * 0.1
    # DOP853 stepping across the kinks at the smooth laws' reference tolerances is tens of times further off (measured 72x)
    atol = np.array([0.1, 0.1 * math.sqrt(10.0 / 0.5)]) * REFERENCE_ATOL_FRACTION
    plain = solver.DOP853.integrate(system.dynamics, system.acceleration_parameters, 0.1, 0.0, 10.0, t, REFERENCE_RTOL, atol, 10**7)
    assert np.max(np.abs(plain.x - truth)) > 30 * np.max(np.abs(reference.x - truth))


def test_a_simulation_reports_the_restarted_reference(bilinear: DragLaw) -> None:
    system = SphereOnSpring(0.5, 0.05, 10.0, 1e-3, 1000.0, 0.1, 0.0, drag_law=bilinear)
    out = simulate(system, Numerics(10.0, 0.01, ("rk4", "reference"), 1e-6, 1e-9, 1001))
    truth = piecewise_exact(np.linspace(0.0, 10.0, 1001), 0.5, 10.0, 0.1)
    assert np.max(np.abs(out["results"]["reference"]["x_m"] - truth)) < 1e-13 * 0.1
    assert any("restarted" in model["reference"] for model in out["system"]["models"])


@pytest.mark.parametrize(("fluid", "low", "high"), [((1.0016e-3, 998.21), 3.0, 4.4), ((1.412, 1261.0), 3.0, 4.4)])
def test_rk4_with_quadratic_drag_converges_between_third_and_fourth_order(fluid: tuple[float, float], low: float, high: float) -> None:
    system = SphereOnSpring(0.5, 0.05, 10.0, *fluid, 0.1, drag_law=DRAG_LAWS["quadratic"])
    out = convergence(system, 10.0, ["rk4", "euler"], None, None)
    assert out["error_reference"] == "reference"
    assert 0.0 < out["reference_error_m"] < 1e-12 * out["amplitude_m"]
    assert low <= out["results"]["rk4"]["fitted_order"] <= high
    assert out["results"]["euler"]["fitted_order"] == pytest.approx(1.0, abs=0.1)
