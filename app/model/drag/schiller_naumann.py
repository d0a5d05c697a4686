"""Schiller-Naumann: Stokes drag corrected for inertia, joined continuously to Newton drag (C_d = 0.44).

``F = 6 pi eta r v (1 + 0.15 Re^0.687)``, i.e. ``C_d = 24/Re (1 + 0.15 Re^0.687)`` (L. Schiller and
A. Naumann, "Uber die grundlegenden Berechnungen bei der Schwerkraftaufbereitung", Z. Ver. Dtsch. Ing.
77, 318-320 (1933)), up to the Reynolds number where that curve meets ``C_d = 0.44``, Re = 988.9;
``C_d = 0.44`` above, the Newton-regime value (R. Clift, J. R. Grace and M. E. Weber, *Bubbles, Drops,
and Particles*, Academic Press, 1978, ch. 5: the join of the two regimes is theirs, not Schiller and
Naumann's). The force is continuous; its slope jumps at the join and its second derivative at v = 0.
Tends to Stokes drag as Re -> 0.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from app.integrators.compiled import Dynamics, FloatVector
from app.model.constants import DRAG_CRISIS_REYNOLDS
from app.model.drag.base import P_CONSTANT, P_DRAG, P_STIFFNESS, DragLaw
from app.model.drag.quadratic import quadratic_coefficient_kg_per_m
from app.model.drag.stokes import stokes_coefficient_kg_per_s

if TYPE_CHECKING:
    from app.model.sphere import SphereOnSpring

NEWTON_DRAG_COEFFICIENT = 0.44  # C_d of the Newton regime (Clift, Grace and Weber 1978)
RE_MAX = 988.9478531195837  # where 24/Re (1 + 0.15 Re^0.687) = 0.44: C_d is continuous across the switch (tested)
P_LINEAR = P_DRAG  # c / m_eff [1/s]
P_QUADRATIC = P_DRAG + 1  # 1/2 rho_f 0.44 pi r^2 / m_eff [1/m]
P_RE_PER_SPEED = P_DRAG + 2  # rho_f 2r / eta [s/m]; infinite in an inviscid fluid


def schiller_naumann_acceleration(t: float, x: float, v: float, p: FloatVector) -> float:  # noqa: ARG001
    """``a = -(k/m_eff) x - F(v)/m_eff + (m - rho_f V) g / m_eff`` with the Schiller-Naumann force."""
    speed = abs(v)
    reynolds = p[P_RE_PER_SPEED] * speed
    # reynolds < RE_MAX is False for NaN (an inviscid fluid at rest): the Newton branch then gives 0
    drag = p[P_LINEAR] * v * (1.0 + 0.15 * reynolds**0.687) if reynolds < RE_MAX else p[P_QUADRATIC] * speed * v
    return -p[P_STIFFNESS] * x - drag + p[P_CONSTANT]


def _reynolds_per_speed(system: SphereOnSpring) -> float:
    if system.viscosity_pa_s <= 0.0:
        return math.inf
    return system.fluid_density_kg_m3 * 2.0 * system.radius_m / system.viscosity_pa_s


class SchillerNaumann(DragLaw):
    """The standard correlation for a rigid sphere from creeping flow to the Newton regime."""

    name = "schiller_naumann"
    label = "Schiller-Naumann"
    prose = "the Schiller-Naumann correlation"
    formula = "F = 6 pi eta r v (1 + 0.15 Re^0.687) up to Re = 988.9, where C_d reaches 0.44; C_d = 0.44 above"
    description = (
        "Stokes drag with Schiller and Naumann's inertia correction, joined continuously to C_d = 0.44 at Re = 988.9: Re up to 2e5."
    )
    reference = (
        "L. Schiller and A. Naumann, Z. Ver. Dtsch. Ing. 77, 318-320 (1933); the Newton regime C_d = 0.44 and its join "
        "from R. Clift, J. R. Grace and M. E. Weber, Bubbles, Drops, and Particles (Academic Press, 1978)"
    )
    linear = False
    reynolds_range = (0.0, DRAG_CRISIS_REYNOLDS)
    priority = 2
    dynamics = Dynamics("schiller_naumann", schiller_naumann_acceleration)
    cost_per_evaluation_ns = 32.0  # measured in the compiled loops (python -m bench, cost section)
    too_fast = "overestimates the drag past the drag crisis"

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        m_eff = system.effective_mass_kg
        return (
            stokes_coefficient_kg_per_s(system) / m_eff,
            quadratic_coefficient_kg_per_m(system, NEWTON_DRAG_COEFFICIENT) / m_eff,
            _reynolds_per_speed(system),
        )

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:
        velocity = np.asarray(v, dtype=np.float64)
        speed = np.abs(velocity)
        with np.errstate(invalid="ignore", over="ignore"):
            reynolds = _reynolds_per_speed(system) * speed
            low = stokes_coefficient_kg_per_s(system) * velocity * (1.0 + 0.15 * reynolds**0.687)
        high = quadratic_coefficient_kg_per_m(system, NEWTON_DRAG_COEFFICIENT) * speed * velocity
        return np.where(reynolds < RE_MAX, low, high)

    def slope_at_rest_kg_per_s(self, system: SphereOnSpring) -> float:
        return stokes_coefficient_kg_per_s(system)

    def nonsmooth_speeds_m_per_s(self, system: SphereOnSpring) -> tuple[float, ...]:
        """``|v|^1.687`` at v = 0, and the join with the Newton regime at Re = 988.9 (a kink: the slope jumps)."""
        per_speed = _reynolds_per_speed(system)
        return (0.0,) if not math.isfinite(per_speed) else (0.0, RE_MAX / per_speed)
