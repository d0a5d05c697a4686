"""Unsteady Stokes drag on a sphere oscillating at angular frequency w, at its self-consistent frequency.

``F = 6 pi eta r (1 + r/delta) v + 3 pi r^2 sqrt(2 eta rho_f / w) (1 + 2r/(9 delta)) dv/dt`` with the
viscous penetration depth ``delta = sqrt(2 eta / (rho_f w))`` (G. G. Stokes 1851; L. D. Landau and
E. M. Lifshitz, *Fluid Mechanics*, 2nd ed., Pergamon 1987, section 24, problem 5). Linear: an effective
damping ``6 pi eta r (1 + r/delta)`` and an added mass ``3 pi r^2 rho_f delta + rho_f V / 2``, evaluated
at the frequency ``w = wd(w)`` at which the system oscillates (Brent's method).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from app.model.constants import UNSTEADY_EFFECT_THRESHOLD
from app.model.drag.base import DragLaw, LawState
from app.model.drag.stokes import LINEAR_DYNAMICS, STOKES_REYNOLDS_LIMIT

if TYPE_CHECKING:
    from app.model.sphere import SphereOnSpring

FREQUENCY_BRACKET = 1e-12  # lower end of the self-consistent frequency search, relative to sqrt(k/m)


def unsteady_stokes_terms(radius_m: float, viscosity_pa_s: float, density_kg_m3: float, omega_rad_per_s: float) -> tuple[float, float]:
    """``(added mass [kg], damping [kg/s])`` of a sphere oscillating at ``omega`` (Landau & Lifshitz 24.5).

    Added mass ``3 pi r^2 sqrt(2 eta rho / w) + 2/3 pi r^3 rho`` (``= 3 pi r^2 rho delta + rho V / 2``),
    damping ``6 pi eta r + 6 pi r^2 sqrt(eta rho w / 2)`` (``= 6 pi eta r (1 + r / delta)``); written without
    dividing by delta so an inviscid or a massless fluid needs no special case.
    """
    r, eta, rho, w = radius_m, viscosity_pa_s, density_kg_m3, omega_rad_per_s
    added = 3.0 * math.pi * r * r * math.sqrt(2.0 * eta * rho / w) + 2.0 / 3.0 * math.pi * r**3 * rho
    damping = 6.0 * math.pi * eta * r + 6.0 * math.pi * r * r * math.sqrt(eta * rho * w / 2.0)
    return added, damping


def oscillation_frequency_rad_per_s(system: SphereOnSpring) -> float:
    """The ``w`` at which the damped motion oscillates, found self-consistently.

    Solves ``w = wd(w)`` (the damped frequency of the system whose added mass and damping are
    evaluated at ``w``); where no oscillating solution exists, ``w = sqrt(k / m_eff(w))``.
    """
    k, m = system.spring_constant_n_per_m, system.mass_kg
    r, eta, rho = system.radius_m, system.viscosity_pa_s, system.fluid_density_kg_m3
    bare = math.sqrt(k / m)

    def damped(w: float) -> float:
        added, damping = unsteady_stokes_terms(r, eta, rho, w)
        m_eff = m + added
        q = k / m_eff - (damping / (2.0 * m_eff)) ** 2
        return math.sqrt(q) if q > 0.0 else 0.0

    def natural(w: float) -> float:
        return math.sqrt(k / (m + unsteady_stokes_terms(r, eta, rho, w)[0]))

    low = FREQUENCY_BRACKET * bare
    for target in (damped, natural):
        if target(low) - low > 0.0:
            return float(brentq(lambda w, f=target: f(w) - w, low, bare, xtol=1e-15 * bare, rtol=4 * np.finfo(float).eps))
        if target(bare) - bare == 0.0:
            return bare
    return natural(bare)  # the terms do not depend on w (no viscosity or no density)


class UnsteadyStokes(DragLaw):
    """Stokes drag with the Basset correction and the added mass of an oscillating sphere."""

    name = "unsteady_stokes"
    label = "Unsteady Stokes"
    prose = "Unsteady Stokes drag (a linear theory)"
    formula = "F = 6 pi eta r (1 + r/delta) v + 3 pi r^2 sqrt(2 eta rho_f / w) (1 + 2r/(9 delta)) dv/dt"
    description = "A sphere oscillating at w (Stokes 1851): Stokes drag, the Basset correction and the added mass; Re below about 1."
    reference = "L. D. Landau and E. M. Lifshitz, Fluid Mechanics, 2nd ed. (Pergamon, 1987), section 24, problem 5"
    linear = True
    reynolds_range = (0.0, STOKES_REYNOLDS_LIMIT)
    priority = 0
    dynamics = LINEAR_DYNAMICS
    cost_per_evaluation_ns = 2.0  # measured in the compiled loops (python -m bench, cost section)
    advantage = "The fluid's inertia matters at this frequency (the sphere is large against the viscous penetration depth)"

    def state(self, system: SphereOnSpring) -> LawState:
        w = oscillation_frequency_rad_per_s(system)
        added, damping = unsteady_stokes_terms(system.radius_m, system.viscosity_pa_s, system.fluid_density_kg_m3, w)
        rho = system.fluid_density_kg_m3
        delta = None if rho <= 0.0 else math.sqrt(2.0 * system.viscosity_pa_s / (rho * w))
        return LawState(
            damping_kg_per_s=damping,
            added_mass_kg=added,
            quantities={"oscillation_angular_frequency_rad_per_s": w, "penetration_depth_m": delta},
        )

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        return (system.effective_damping_kg_per_s / system.effective_mass_kg,)

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:
        """The damping part ``6 pi eta r (1 + r/delta) v``; the inertia part is in the effective mass."""
        return system.effective_damping_kg_per_s * np.asarray(v, dtype=np.float64)

    def applies(self, system: SphereOnSpring, max_reynolds: float) -> bool:
        """Within its Re range, where the fluid's inertia matters (r not small against the penetration depth)."""
        return super().applies(system, max_reynolds) and system.unsteady_ratio > UNSTEADY_EFFECT_THRESHOLD
