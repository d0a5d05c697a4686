"""The scales of a system as the integrators see it: its linearization, decay rates, stiffness and bounds."""

from __future__ import annotations

import math

from app.model.sphere import SphereOnSpring

DIVERGENCE_FACTOR = 1e6  # a passive system never exceeds its initial amplitude scale
AMPLITUDE_FLOOR_M = 1e-15  # amplitudes below this are rounding; tolerances and bounds scale from at least this


def linearized(system: SphereOnSpring, speed_m_per_s: float) -> tuple[float, float]:
    """``(s, d)`` of the linear system ``x'' = -s x - d v`` the integrators feel at ``speed``."""
    m_eff = system.effective_mass_kg
    damping = system.linear_damping_kg_per_s
    if damping is None:
        damping = system.drag_slope_kg_per_s(speed_m_per_s)
    return system.spring_constant_n_per_m / m_eff, damping / m_eff


def fastest_rate_per_s(s: float, d: float) -> float:
    """Largest decay rate ``|Re lambda|`` of ``x'' = -s x - d v`` (the fast root when overdamped)."""
    half = 0.5 * d
    return half + math.sqrt(max(half * half - s, 0.0))


def stiffness_ratio(s: float, d: float) -> float:
    """Ratio of the fastest to the slowest decay rate (1 for an oscillating system)."""
    fast = fastest_rate_per_s(s, d)
    if 0.25 * d * d <= s or fast == 0.0:
        return 1.0
    return fast / (s / fast)


def divergence_bound(system: SphereOnSpring) -> float:
    """|x| or |v| beyond which a passive system's numerical state has run away [m, m/s]."""
    return DIVERGENCE_FACTOR * (max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M) + abs(system.equilibrium_position_m))
