"""The linear Basset-Boussinesq-Oseen force on a sphere in a fluid at rest: Stokes drag, added mass and the history force.

``F = 6 pi eta r v + (rho_f V / 2) dv/dt + 6 r^2 sqrt(pi eta rho_f) integral_{0-}^t (dv/ds) / sqrt(t - s) ds``
(J. Boussinesq, C. R. Acad. Sci. Paris 100, 935 (1885); A. B. Basset, *A Treatise on Hydrodynamics*,
vol. 2, Deighton Bell 1888, ch. 22; M. R. Maxey and J. J. Riley, Phys. Fluids 26, 883 (1983)). The
integral starts at ``0-``: a sphere released with ``v0`` was set moving impulsively in still fluid,
which adds Maxey and Riley's initial term ``6 r^2 sqrt(pi eta rho_f) v0 / sqrt(t)``.

The exact motion comes from the Laplace transform (:mod:`app.model.basset`). The integrators carry
the history as decaying modes (:mod:`app.model.history`): with ``beta = 6 r^2 sqrt(pi eta rho_f)``,
the kernel ``w_0 + sum_j w_j e^(-a_j u)`` and its unresolved core as the inertia ``m_near``,

    (M + m_near) x'' = -k x - (c + beta w_0) v - beta sum_j w_j g_j + (m - rho_f V) g,   g_j' = x'' - a_j g_j,

with ``M = m + rho_f V / 2``, ``c = 6 pi eta r``; released with ``v0`` (the impulsive start) the run begins at
``v = g_j = v0 M / (M + m_near)``, the core having taken its momentum at once.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from app.integrators.compiled import Dynamics, FloatVector
from app.model.basset import BassetOscillator
from app.model.constants import UNSTEADY_EFFECT_THRESHOLD
from app.model.drag.base import P_CONSTANT, P_STIFFNESS, DragLaw, LawState
from app.model.drag.stokes import STOKES_REYNOLDS_LIMIT, stokes_coefficient_kg_per_s
from app.model.history import HistoryModes

if TYPE_CHECKING:
    from app.model.sphere import SphereOnSpring

P_HISTORY_DAMPING = 2  # (c + beta w_0) / (M + m_near) [1/s]
P_MODES = 3  # then beta w_j / (M + m_near) [s^(-3/2)] for each mode, then the modes' rates a_j [1/s]
PEAK_SAMPLES = 4001  # samples of the exact speed searched for its peak (at least, and PEAK_SAMPLES_PER_PERIOD a period)
PEAK_SAMPLES_PER_PERIOD = 64  # the speed's maximum between samples lies within (pi/64)^2/2 = 0.12 % of the sampled one
MAX_PEAK_SAMPLES = 100_001  # a bound on that search (a fast spring over a long run)
# A pole pair with zeta = -Re s/|s| at or above 0.9 turns through one cycle only after 13 of its decay times: it is
# gone before it oscillates, and the motion creeps back. Stokes drag's critical damping gives the pair zeta 0.77-0.96.
CREEPING_DAMPING_RATIO = 0.9


def history_acceleration(t: float, x: float, v: float, z: FloatVector, p: FloatVector) -> float:  # noqa: ARG001
    """``x'' = -(k/M') x - ((c + beta w_0)/M') v - sum_j (beta w_j/M') g_j + (m - rho_f V) g / M'``, ``M' = M + m_near``."""
    n = z.size
    history = 0.0
    for j in range(n):
        history += p[P_MODES + j] * z[j]
    return -p[P_STIFFNESS] * x - p[P_HISTORY_DAMPING] * v - history + p[P_CONSTANT]


def history_modes(t: float, x: float, v: float, a: float, z: FloatVector, p: FloatVector, dz: FloatVector) -> None:  # noqa: ARG001
    """``g_j' = x'' - a_j g_j``: each mode follows the acceleration with its own memory ``1/a_j``."""
    n = z.size
    for j in range(n):
        dz[j] = a - p[P_MODES + n + j] * z[j]


BASSET_DYNAMICS = Dynamics("basset", history_acceleration, history_modes)


def basset_coefficient_kg_per_sqrt_s(system: SphereOnSpring) -> float:
    """``beta = 6 r^2 sqrt(pi eta rho_f)`` [kg/s^(1/2)], the history force's coefficient."""
    return 6.0 * system.radius_m**2 * math.sqrt(math.pi * system.viscosity_pa_s * system.fluid_density_kg_m3)


def oscillator(system: SphereOnSpring) -> BassetOscillator:
    """The system's exact solver: ``M = m + rho_f V/2 + m_s/3``, ``c = 6 pi eta r`` (wall-corrected), ``b = beta sqrt(pi)``, ``k``."""
    return BassetOscillator(
        inertia_kg=system.mass_kg + 0.5 * system.displaced_mass_kg + system.spring_mass_kg / 3.0,  # Rayleigh's share
        damping_kg_per_s=stokes_coefficient_kg_per_s(system),
        history_kg_per_sqrt_s=basset_coefficient_kg_per_sqrt_s(system) * math.sqrt(math.pi),
        stiffness_n_per_m=system.spring_constant_n_per_m,
    )


class UnsteadyStokes(DragLaw):
    """Stokes drag, the potential-flow added mass and the Basset history force: linear, with memory."""

    name = "unsteady_stokes"
    label = "Unsteady Stokes (Basset-Boussinesq-Oseen)"
    prose = "Unsteady Stokes drag with the Basset history force (a linear theory)"
    formula = "F = 6 pi eta r v + (rho_f V/2) dv/dt + 6 r^2 sqrt(pi eta rho_f) int_0^t (dv/ds) / sqrt(t - s) ds"
    description = (
        "Unsteady creeping flow (Boussinesq 1885, Basset 1888): Stokes drag, added mass rho_f V/2 and the history force; "
        "the fluid starts at rest; Re below about 1."
    )
    reference = (
        "A. B. Basset, A Treatise on Hydrodynamics, vol. 2 (Deighton Bell, 1888), ch. 22; J. Boussinesq, C. R. Acad. Sci. "
        "Paris 100, 935 (1885); M. R. Maxey and J. J. Riley, Phys. Fluids 26, 883 (1983)"
    )
    linear = True
    classical_closed_form = False
    reynolds_range = (0.0, STOKES_REYNOLDS_LIMIT)
    priority = 0
    dynamics = BASSET_DYNAMICS
    cost_per_evaluation_ns = 4.0  # the memoryless part; the modes are priced per stage (cost.MODE_STAGE_NS, python -m bench history)
    advantage = "The fluid's inertia matters at this frequency (the sphere is large against the viscous penetration depth)"

    def state(self, system: SphereOnSpring) -> LawState:
        """Without a history force (an inviscid or massless fluid) the classical oscillator, whose poles need no cut."""
        exact = oscillator(system)
        if exact.history_kg_per_sqrt_s <= 0.0:
            return LawState(damping_kg_per_s=exact.damping_kg_per_s, added_mass_kg=0.5 * system.displaced_mass_kg)
        pair = exact.dominant_pair
        rho = system.fluid_density_kg_m3
        oscillates = pair is not None and -pair.real / abs(pair) < CREEPING_DAMPING_RATIO
        w = abs(pair.imag) if oscillates and pair is not None else None
        delta = None if rho <= 0.0 or not w else math.sqrt(2.0 * system.viscosity_pa_s / (rho * w))
        return LawState(
            damping_kg_per_s=exact.damping_kg_per_s,
            added_mass_kg=0.5 * system.displaced_mass_kg,
            quantities={
                "oscillation_angular_frequency_rad_per_s": w,
                "penetration_depth_m": delta,
                "basset_coefficient_kg_per_sqrt_s": basset_coefficient_kg_per_sqrt_s(system),
            },
            poles_per_s=None if pair is None else (pair, pair.conjugate()),
            model=exact,
            oscillates=oscillates,
        )

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        """The memoryless part ``c / M``; the history enters through :meth:`memory_inputs`."""
        return (system.effective_damping_kg_per_s / system.effective_mass_kg,)

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:
        """The Stokes part ``6 pi eta r v``; the added mass is in the inertia and the history in the modes."""
        return system.effective_damping_kg_per_s * np.asarray(v, dtype=np.float64)

    def memory_inputs(self, system: SphereOnSpring, fastest_rate_per_s: float, horizon_s: float) -> tuple[np.ndarray, np.ndarray, float]:
        """``([k/M', (m - rho_f V) g/M', (c + beta w_0)/M', beta w_j/M'..., a_j...], g(0), v(0))`` with ``M' = M + m_near``.

        Released with ``v0``, the sphere meets the kernel's unresolved core at once: within ``~1/a_top`` it
        gives up the momentum ``m_near v0``, so the modes' run starts from ``v = g_j = v0 M / M'`` (measured:
        without this, released spheres in honey were 3-10 % off, with it 2e-4 to 5e-6).
        """
        modes = HistoryModes(fastest_rate_per_s, horizon_s)
        beta = basset_coefficient_kg_per_sqrt_s(system)
        inertia = system.effective_mass_kg + beta * modes.near_field_s
        head = [0.0] * P_MODES
        head[P_STIFFNESS] = system.spring_constant_n_per_m / inertia
        head[P_CONSTANT] = system.net_weight_n / inertia
        head[P_HISTORY_DAMPING] = (system.effective_damping_kg_per_s + beta * modes.constant_per_sqrt_s) / inertia
        params = np.concatenate([head, beta * modes.weights / inertia, modes.rates_per_s])
        start = system.initial_velocity_m_per_s * system.effective_mass_kg / inertia
        return params, np.full(modes.rates_per_s.size, start), start

    def exact(self, system: SphereOnSpring, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Poles plus branch cut of the Laplace transform (:class:`~app.model.basset.BassetOscillator`), about equilibrium."""
        model = system.drag_state.model
        if model is None:
            return super().exact(system, t)
        x_eq = system.equilibrium_position_m
        y, v = model.motion(t, system.initial_position_m - x_eq, system.initial_velocity_m_per_s)
        return y + x_eq, v

    def peak_speed_m_per_s(self, system: SphereOnSpring, duration_s: float) -> float:
        """Largest ``|v|`` of the exact motion, searched on a grid of at least 64 samples a period of the pole pair."""
        if system.drag_state.model is None:
            return super().peak_speed_m_per_s(system, duration_s)
        count = self.peak_search_samples(system, duration_s)
        y0 = system.initial_position_m - system.equilibrium_position_m
        return float(system.drag_state.model.peak_speed(duration_s, y0, system.initial_velocity_m_per_s, count))

    def peak_search_samples(self, system: SphereOnSpring, duration_s: float) -> int:
        """At least :data:`PEAK_SAMPLES`, and :data:`PEAK_SAMPLES_PER_PERIOD` a period of the pole pair (or of ``sqrt(k/M)``)."""
        if system.drag_state.model is None:
            return 0
        w = max(abs(system.eigenvalues_per_s[0]), system.natural_angular_frequency_rad_per_s)
        return min(max(PEAK_SAMPLES, math.ceil(duration_s * w / (2.0 * math.pi) * PEAK_SAMPLES_PER_PERIOD)), MAX_PEAK_SAMPLES)

    def notes(self, system: SphereOnSpring) -> list[str]:
        """Where the pole pair barely oscillates, what the motion does instead."""
        if system.drag_state.model is None or system.drag_state.oscillates:
            return []
        return [
            f"With the history force the motion's pole pair has zeta = {system.damping_ratio:.3g}: it decays before it turns "
            "through a cycle, so the motion counts as overdamped and x(t) creeps back; the history's t^(-3/2) tail outlasts "
            "the pair, so x(t) may cross equilibrium only late, if at all."
        ]

    def applies(self, system: SphereOnSpring, max_reynolds: float) -> bool:
        """Within its Re range, where the fluid's inertia matters (r not small against the penetration depth)."""
        return super().applies(system, max_reynolds) and system.unsteady_ratio > UNSTEADY_EFFECT_THRESHOLD
