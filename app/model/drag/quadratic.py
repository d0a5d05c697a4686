"""Quadratic (Newton) drag with a constant drag coefficient, ``F = 1/2 rho_f C_d pi r^2 |v| v``.

I. Newton, *Principia*, book II (1687); for a smooth sphere C_d is about 0.47 for 1e3 < Re < 2e5
(F. M. White, *Fluid Mechanics*, 7th ed., McGraw-Hill 2011, figure 7.16).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from app.integrators.compiled import Dynamics, FloatVector
from app.model.constants import DRAG_CRISIS_REYNOLDS
from app.model.drag.base import P_CONSTANT, P_DRAG, P_STIFFNESS, DragLaw

if TYPE_CHECKING:
    from app.model.sphere import SphereOnSpring

NEWTON_REYNOLDS_MIN = 1e3  # below this the viscous drag a constant C_d leaves out is no longer small
P_QUADRATIC = P_DRAG  # 1/2 rho_f C_d pi r^2 / m_eff [1/m]


def quadratic_acceleration(t: float, x: float, v: float, p: FloatVector) -> float:  # noqa: ARG001
    """``a = -(k/m_eff) x - (1/2 rho_f C_d pi r^2 / m_eff) |v| v + (m - rho_f V) g / m_eff``."""
    return -p[P_STIFFNESS] * x - p[P_QUADRATIC] * abs(v) * v + p[P_CONSTANT]


def quadratic_coefficient_kg_per_m(system: SphereOnSpring, drag_coefficient: float) -> float:
    """``1/2 rho_f C_d pi r^2`` [kg/m]."""
    return 0.5 * system.fluid_density_kg_m3 * drag_coefficient * math.pi * system.radius_m**2


class Quadratic(DragLaw):
    """Form drag of the Newton regime; uses the request's ``drag_coefficient_cd``."""

    name = "quadratic"
    label = "Quadratic"
    prose = "quadratic drag with a constant C_d"
    formula = "F = 1/2 rho_f C_d pi r^2 |v| v"
    description = "Newton's form drag with a constant C_d (0.47 for a smooth sphere): holds for about 1e3 < Re < 2e5."
    reference = "F. M. White, Fluid Mechanics, 7th ed. (McGraw-Hill, 2011), section 7.6 and figure 7.16"
    linear = False
    reynolds_range = (NEWTON_REYNOLDS_MIN, DRAG_CRISIS_REYNOLDS)
    priority = 3
    dynamics = Dynamics("quadratic", quadratic_acceleration)
    cost_per_evaluation_ns = 4.0  # measured in the compiled loops (python -m bench, cost section)
    extra_inputs = ("drag_coefficient_cd",)

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        return (quadratic_coefficient_kg_per_m(system, system.drag_coefficient_cd) / system.effective_mass_kg,)

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:
        velocity = np.asarray(v, dtype=np.float64)
        return quadratic_coefficient_kg_per_m(system, system.drag_coefficient_cd) * np.abs(velocity) * velocity

    def slope_at_rest_kg_per_s(self, system: SphereOnSpring) -> float:  # noqa: ARG002
        return 0.0

    def nonsmooth_speeds_m_per_s(self, system: SphereOnSpring) -> tuple[float, ...]:  # noqa: ARG002
        """``|v| v`` has no second derivative at v = 0."""
        return (0.0,)
