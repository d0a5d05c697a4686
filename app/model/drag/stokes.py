"""Stokes drag: creeping flow past a sphere, ``F = 6 pi eta r v``.

G. G. Stokes, "On the effect of the internal friction of fluids on the motion of pendulums",
Trans. Camb. Phil. Soc. 9, 8-106 (1851). Exact for Re -> 0; within about 10 % up to Re = 1.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from app.integrators.compiled import Dynamics, FloatVector
from app.model.constants import UNSTEADY_EFFECT_THRESHOLD
from app.model.drag.base import P_CONSTANT, P_DRAG, P_STIFFNESS, DragLaw, LawState

if TYPE_CHECKING:
    from app.model.sphere import SphereOnSpring

STOKES_REYNOLDS_LIMIT = 1.0  # Stokes drag is accurate only for Re below about 1
P_DAMPING = P_DRAG  # c / m_eff [1/s]


def linear_acceleration(t: float, x: float, v: float, p: FloatVector) -> float:  # noqa: ARG001
    """``a = -(k/m_eff) x - (c/m_eff) v + (m - rho_f V) g / m_eff`` for any linear damping c."""
    return -p[P_STIFFNESS] * x - p[P_DAMPING] * v + p[P_CONSTANT]


LINEAR_DYNAMICS = Dynamics("linear", linear_acceleration)
"""Shared by every law whose force is ``c v``: one set of compiled kernels."""


def stokes_coefficient_kg_per_s(system: SphereOnSpring) -> float:
    """``c = 6 pi eta r K`` [kg/s], ``K`` the system's viscous correction (1 in an unbounded fluid; a wall makes it larger)."""
    return 6.0 * math.pi * system.viscosity_pa_s * system.radius_m * system.viscous_correction


class Stokes(DragLaw):
    """Steady creeping-flow drag, linear in v."""

    name = "stokes"
    label = "Stokes"
    prose = "Stokes drag"
    formula = "F = 6 pi eta r v"
    description = "Creeping flow past a sphere (Stokes 1851): linear in v, the paper's law; holds for Re below about 1."
    reference = "G. G. Stokes, Trans. Camb. Phil. Soc. 9, 8-106 (1851)"
    linear = True
    reynolds_range = (0.0, STOKES_REYNOLDS_LIMIT)
    priority = 1
    dynamics = LINEAR_DYNAMICS
    cost_per_evaluation_ns = 2.0  # measured in the compiled loops (python -m bench, cost section)

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        return (stokes_coefficient_kg_per_s(system) / system.effective_mass_kg,)

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:
        return stokes_coefficient_kg_per_s(system) * np.asarray(v, dtype=np.float64)

    def state(self, system: SphereOnSpring) -> LawState:
        return LawState(damping_kg_per_s=stokes_coefficient_kg_per_s(system))

    def applies(self, system: SphereOnSpring, max_reynolds: float) -> bool:
        """Within its Re range, and where the fluid's inertia does not matter (r well below the penetration depth)."""
        return super().applies(system, max_reynolds) and system.unsteady_ratio <= UNSTEADY_EFFECT_THRESHOLD
