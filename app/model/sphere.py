"""The physical model: a sphere on a spring in a still fluid.

Variables and parameters (SI):
    x [m]      displacement from the spring's unloaded length (vertical: positive downward, along gravity)
    v [m/s]    velocity ``dx/dt``
    m [kg] sphere mass;  r [m] sphere radius;  k [N/m] spring constant
    eta [Pa s] fluid dynamic viscosity;  rho_f [kg/m^3] fluid density;  V = 4/3 pi r^3
    g [m/s^2]  gravity (vertical orientation only)

Equation of motion:
    m_eff x'' = -k x - F_drag(v) + (m - rho_f V) g      (the last term only when vertical)
with ``m_eff = m`` or, with added mass, ``m + rho_f V / 2``, plus a third of the spring's mass ``m_s`` (potential flow: G. K. Batchelor,
*An Introduction to Fluid Dynamics*, Cambridge 1967, section 6.4); a law may carry its own added
mass. ``F_drag`` is the chosen law of :data:`app.model.drag.DRAG_LAWS`; the particle Reynolds
number is ``Re = rho_f |v| 2r / eta``.

Energy bookkeeping: ``E = m_eff v^2/2 + k (x - x_eq)^2/2`` obeys ``dE/dt = -F_drag(v) v <= 0``
(the velocity part of the drag), so the energy lost is the work done by drag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property

import numpy as np
from scipy.optimize import brentq

from app.integrators.compiled import Dynamics
from app.model.constants import STANDARD_GRAVITY_M_PER_S2
from app.model.containers import UNBOUNDED, Placement
from app.model.drag import DEFAULT_DRAG_LAW, DRAG_LAWS, P_CONSTANT, P_STIFFNESS, DragLaw, LawState, valid_drag_law
from app.model.drag.stokes import stokes_coefficient_kg_per_s
from app.model.errors import NoClosedFormError
from app.model.regimes import Regime

DEFAULT_DRAG_COEFFICIENT_CD = 0.47  # a smooth sphere in the Newton regime (1e3 < Re < 2e5)
SLOPE_STEP_FRACTION = 1e-6  # relative step of the central difference for dF/dv
SLOPE_STEP_MIN_M_PER_S = 1e-12  # ... and its floor near v = 0


class Orientation(StrEnum):
    """Horizontal (the paper's: gravity normal to the motion) or vertical (gravity and buoyancy act)."""

    HORIZONTAL = "horizontal"
    VERTICAL = "vertical"

    @property
    def label(self) -> str:
        """How the choice reads."""
        return "Horizontal: gravity across the motion" if self is Orientation.HORIZONTAL else "Vertical: gravity and buoyancy, x downward"


LIGHT_SPRING_RATIO = 1e-6  # m_s/m below this: Rayleigh's frequency is exact to O((m_s/m)^2) = 1e-12
RAYLEIGH_REFERENCE = "Lord Rayleigh, The Theory of Sound, vol. 1 (Macmillan, 1877), section 156: a third of the spring's mass"


def spring_inertia_kg(spring_mass_kg: float) -> float:
    """The spring's share of the inertia, ``m_s / 3``: its kinetic energy when each coil moves in proportion to its
    distance from the fixed end (Lord Rayleigh, *The Theory of Sound*, vol. 1, 1877, section 156)."""
    return spring_mass_kg / 3.0


def spring_fundamental_ratio(mass_kg: float, spring_mass_kg: float) -> float:
    """Exact fundamental angular frequency of a uniform spring carrying ``mass_kg``, over Rayleigh's ``sqrt(k / (m + m_s/3))``.

    The wave equation along the spring gives ``w = beta sqrt(k / m_s)`` with ``beta tan beta = m_s / m``
    (A. P. French, *Vibrations and Waves*, Norton 1971, ch. 6); 1 when the spring is massless.
    """
    mu = spring_mass_kg / mass_kg
    if mu < LIGHT_SPRING_RATIO:
        return 1.0
    beta: float = brentq(lambda b: b * math.tan(b) - mu, 1e-12, 0.5 * math.pi - 1e-15)
    return beta * math.sqrt((1.0 + mu / 3.0) / mu)


def _default_law() -> DragLaw:
    return DRAG_LAWS[DEFAULT_DRAG_LAW]


@dataclass(frozen=True)
class SphereOnSpring:
    """A sphere on a spring in a fluid, its drag law and orientation, and its initial state. All SI."""

    mass_kg: float
    radius_m: float
    spring_constant_n_per_m: float
    viscosity_pa_s: float
    fluid_density_kg_m3: float
    initial_position_m: float
    initial_velocity_m_per_s: float = 0.0
    drag_law: DragLaw = field(default_factory=_default_law)
    drag_coefficient_cd: float = DEFAULT_DRAG_COEFFICIENT_CD
    added_mass: bool = False
    orientation: Orientation = Orientation.HORIZONTAL
    gravity_m_per_s2: float = STANDARD_GRAVITY_M_PER_S2
    container: Placement = UNBOUNDED
    spring_mass_kg: float = 0.0
    """The spring's own mass: a third of it moves with the sphere, half of its weight hangs on it (Rayleigh)."""
    """A wall or a tank near the sphere (:mod:`app.model.containers`); it raises the viscous (Stokes) part of the drag."""

    @property
    def viscous_correction(self) -> float:
        """``K``, the factor on the viscous (Stokes) part of every law from the container (1: unbounded fluid)."""
        return self.container.correction(self.radius_m)

    # --- the sphere and the fluid it displaces -----------------------------------
    @property
    def sphere_volume_m3(self) -> float:
        """``V = 4/3 pi r^3``."""
        return 4.0 / 3.0 * math.pi * self.radius_m**3

    @property
    def sphere_density_kg_m3(self) -> float:
        """Mean density of the sphere ``m / V``."""
        return self.mass_kg / self.sphere_volume_m3

    @property
    def displaced_mass_kg(self) -> float:
        """Mass of the fluid the sphere displaces, ``rho_f V``."""
        return self.fluid_density_kg_m3 * self.sphere_volume_m3

    @property
    def stokes_drag_coefficient_kg_per_s(self) -> float:
        """Steady Stokes drag coefficient ``c = 6 pi eta r``."""
        return stokes_coefficient_kg_per_s(self)

    # --- what the drag law says ----------------------------------------------------------
    @cached_property
    def drag_state(self) -> LawState:
        """The law's linear damping, own added mass and derived quantities for this system."""
        return self.drag_law.state(self)

    @property
    def added_mass_kg(self) -> float:
        """Fluid mass carried along: the law's own, else ``rho_f V / 2`` if asked for, else 0."""
        own = self.drag_state.added_mass_kg
        if own is not None:
            return own
        return 0.5 * self.displaced_mass_kg if self.added_mass else 0.0

    @property
    def effective_mass_kg(self) -> float:
        """Inertia of the motion, ``m_eff = m + added mass + m_s / 3`` (the spring's share: Rayleigh, see :func:`spring_inertia_kg`)."""
        return self.mass_kg + self.added_mass_kg + spring_inertia_kg(self.spring_mass_kg)

    @property
    def linear_damping_kg_per_s(self) -> float | None:
        """The damping coefficient of a linear drag law; None for a nonlinear one."""
        return self.drag_state.damping_kg_per_s

    @cached_property
    def effective_damping_kg_per_s(self) -> float:
        """Linear laws: the damping coefficient. Nonlinear: the energy-equivalent linear damping at the initial amplitude."""
        return self.drag_law.equivalent_damping_kg_per_s(self)

    def drag_force_n(self, v: np.ndarray | float) -> np.ndarray:
        """The velocity-dependent drag force ``F_drag(v)`` [N]."""
        return self.drag_law.force_n(self, np.asarray(v, dtype=np.float64))

    def drag_slope_kg_per_s(self, speed: float) -> float:
        """``dF_drag/dv`` at ``speed`` [kg/s]: the local linear damping the integrators feel."""
        h = max(abs(speed), SLOPE_STEP_MIN_M_PER_S) * SLOPE_STEP_FRACTION
        return float((self.drag_force_n(speed + h) - self.drag_force_n(speed - h)) / (2.0 * h))

    @property
    def dynamics(self) -> Dynamics:
        """The compiled right-hand side the integrators run for this law."""
        return self.drag_law.dynamics

    @cached_property
    def acceleration_parameters(self) -> np.ndarray:
        """The parameter array of the law's acceleration: ``[k/m_eff, (m - rho_f V) g/m_eff, *the law's own]``."""
        m_eff = self.effective_mass_kg
        head = [0.0] * (max(P_STIFFNESS, P_CONSTANT) + 1)
        head[P_STIFFNESS] = self.spring_constant_n_per_m / m_eff
        head[P_CONSTANT] = self.net_weight_n / m_eff
        return np.array([*head, *self.drag_law.drag_parameters(self)], dtype=np.float64)

    @property
    def unsteady_ratio(self) -> float:
        """``r / delta`` at the spring's own frequency: how much the fluid's inertia matters (0 without inertia).

        ``delta = sqrt(2 eta / (rho_f w))`` at ``w = sqrt(k / (m + rho_f V/2 + m_s/3))``, the undamped frequency with
        the potential-flow added mass: one frequency whatever the drag law, so laws agree on where each holds.
        """
        rho = self.fluid_density_kg_m3
        if rho <= 0.0:
            return 0.0
        if self.viscosity_pa_s <= 0.0:
            return math.inf
        inertia = self.mass_kg + 0.5 * self.displaced_mass_kg + spring_inertia_kg(self.spring_mass_kg)
        w = math.sqrt(self.spring_constant_n_per_m / inertia)
        return self.radius_m / math.sqrt(2.0 * self.viscosity_pa_s / (rho * w))

    # --- gravity and buoyancy ------------------------------------------------------------
    @property
    def net_weight_n(self) -> float:
        """Weight minus buoyancy ``(m + m_s/2 - rho_f V) g`` along the motion (0 when horizontal) [N].

        A uniform spring's own weight stretches it as half its mass hung at its end would.
        """
        if self.orientation is Orientation.HORIZONTAL:
            return 0.0
        return (self.mass_kg + 0.5 * self.spring_mass_kg - self.displaced_mass_kg) * self.gravity_m_per_s2

    @property
    def equilibrium_position_m(self) -> float:
        """Rest position ``(m - rho_f V) g / k`` below the unloaded length (negative: above it)."""
        return self.net_weight_n / self.spring_constant_n_per_m

    @property
    def lighter_than_fluid(self) -> bool:
        """Whether the sphere is less dense than the fluid (it floats up on the spring)."""
        return self.sphere_density_kg_m3 < self.fluid_density_kg_m3

    # --- the linear oscillator it behaves like -------------------------------------------
    @property
    def natural_angular_frequency_rad_per_s(self) -> float:
        """``w0 = sqrt(k / m_eff)``."""
        return math.sqrt(self.spring_constant_n_per_m / self.effective_mass_kg)

    @property
    def decay_rate_per_s(self) -> float:
        """Amplitude decay rate ``gamma = c / (2 m_eff)`` (not the damping ratio); a law's own poles: ``-Re`` of their mean."""
        own = self.drag_state.poles_per_s
        if own is not None:
            return -0.5 * (own[0] + own[1]).real
        return self.effective_damping_kg_per_s / (2.0 * self.effective_mass_kg)

    @property
    def damping_ratio(self) -> float:
        """``zeta = c / (2 sqrt(k m_eff))``; 1 is critical damping. A law's own pole pair: ``zeta = -Re s / |s|``."""
        own = self.drag_state.poles_per_s
        if own is not None:
            return self.decay_rate_per_s / math.sqrt(abs(own[0] * own[1]))
        return self.effective_damping_kg_per_s / (2.0 * math.sqrt(self.spring_constant_n_per_m * self.effective_mass_kg))

    @property
    def regime(self) -> Regime:
        """Undamped, under-, critically or overdamped, with a relative tolerance on zeta = 1 (or the law's own verdict)."""
        if self.drag_state.oscillates is False:
            return Regime.OVERDAMPED
        return Regime.of(self.damping_ratio)

    @property
    def oscillates(self) -> bool:
        """Whether the motion is undamped or underdamped."""
        return self.regime.oscillates

    @property
    def damped_angular_frequency_rad_per_s(self) -> float | None:
        """``wd = w0 sqrt(1 - zeta^2)`` for oscillating regimes, else None."""
        if not self.oscillates:
            return None
        own = self.drag_state.poles_per_s
        if own is not None:
            return abs(own[0].imag)
        zeta = self.damping_ratio
        return self.natural_angular_frequency_rad_per_s * math.sqrt((1.0 - zeta) * (1.0 + zeta))

    @property
    def damped_period_s(self) -> float | None:
        """Period of the damped oscillation ``2 pi / wd``, else None."""
        wd = self.damped_angular_frequency_rad_per_s
        return None if wd is None else 2.0 * math.pi / wd

    @property
    def quality_factor(self) -> float | None:
        """``Q = 1 / (2 zeta)``; None (infinite) without damping."""
        return None if self.regime is Regime.UNDAMPED else 1.0 / (2.0 * self.damping_ratio)

    @property
    def decay_time_s(self) -> float | None:
        """Amplitude e-folding time: ``2 m_eff / c`` up to critical damping, ``1 / |slow root|`` above it; None without damping."""
        return None if self.regime is Regime.UNDAMPED else 1.0 / abs(self.eigenvalues_per_s[0].real)

    @property
    def logarithmic_decrement(self) -> float | None:
        """``ln(x_n / x_{n+1})`` over one period, ``2 pi zeta / sqrt(1 - zeta^2)``; None if not oscillating."""
        if not self.oscillates:
            return None
        zeta = self.damping_ratio
        return 2.0 * math.pi * zeta / math.sqrt((1.0 - zeta) * (1.0 + zeta))

    @property
    def eigenvalues_per_s(self) -> tuple[complex, complex]:
        """Roots of ``lambda^2 + 2 gamma lambda + w0^2 = 0``, slow root first (no cancellation); or the law's own pole pair."""
        own = self.drag_state.poles_per_s
        if own is not None:
            return own
        gamma = self.decay_rate_per_s
        w0 = self.natural_angular_frequency_rad_per_s
        if gamma <= w0:
            wd = math.sqrt((w0 - gamma) * (w0 + gamma))
            return complex(-gamma, wd), complex(-gamma, -wd)
        fast = -(gamma + math.sqrt((gamma - w0) * (gamma + w0)))
        return complex(w0 * w0 / fast), complex(fast)

    def critical_viscosity_pa_s(self) -> float:
        """The viscosity that makes Stokes drag critically damp this sphere: ``eta = 2 sqrt(k m_eff) / (6 pi r)``.

        ``m_eff`` includes the potential-flow added mass when ``added_mass`` is set (it depends on the
        fluid's density, not its viscosity).
        """
        m_eff = self.mass_kg + (0.5 * self.displaced_mass_kg if self.added_mass else 0.0) + spring_inertia_kg(self.spring_mass_kg)
        return 2.0 * math.sqrt(self.spring_constant_n_per_m * m_eff) / (6.0 * math.pi * self.radius_m * self.viscous_correction)

    # --- energy and flow -------------------------------------------------------------------
    def kinetic_energy_j(self, v: np.ndarray | float) -> np.ndarray:
        """``m_eff v^2 / 2`` [J]; NaN where it overflows."""
        with np.errstate(over="ignore", invalid="ignore"):
            energy = 0.5 * self.effective_mass_kg * np.square(np.asarray(v, dtype=np.float64))
        return np.where(np.isfinite(energy), energy, np.nan)

    def potential_energy_j(self, x: np.ndarray | float) -> np.ndarray:
        """``k (x - x_eq)^2 / 2`` [J], the spring's and gravity's together (zero at equilibrium); NaN where it overflows."""
        with np.errstate(over="ignore", invalid="ignore"):
            energy = 0.5 * self.spring_constant_n_per_m * np.square(np.asarray(x, dtype=np.float64) - self.equilibrium_position_m)
        return np.where(np.isfinite(energy), energy, np.nan)

    def spring_force_n(self, x: np.ndarray | float) -> np.ndarray:
        """``-k (x - x_eq)`` [N]: the spring's force with gravity and buoyancy, about the rest position; NaN where it overflows."""
        with np.errstate(over="ignore", invalid="ignore"):
            force = -self.spring_constant_n_per_m * (np.asarray(x, dtype=np.float64) - self.equilibrium_position_m)
        return np.where(np.isfinite(force), force, np.nan)

    def mechanical_energy_j(self, x: np.ndarray | float, v: np.ndarray | float) -> np.ndarray:
        """``E = m_eff v^2 / 2 + k (x - x_eq)^2 / 2`` [J]: zero at rest in equilibrium; NaN where it overflows."""
        with np.errstate(over="ignore", invalid="ignore"):
            offset = np.asarray(x, dtype=np.float64) - self.equilibrium_position_m
            velocity = np.asarray(v, dtype=np.float64)
            energy = 0.5 * (self.effective_mass_kg * velocity * velocity + self.spring_constant_n_per_m * offset * offset)
        if np.ndim(energy) == 0:
            return np.asarray(energy if math.isfinite(energy) else math.nan)
        energy[~np.isfinite(energy)] = np.nan
        return energy

    @cached_property
    def initial_energy_j(self) -> float:
        """Mechanical energy at t = 0 [J]."""
        return float(self.mechanical_energy_j(self.initial_position_m, self.initial_velocity_m_per_s))

    @cached_property
    def amplitude_scale_m(self) -> float:
        """Largest distance from equilibrium the free motion can reach: ``sqrt(2 E0 / k)``."""
        return math.sqrt(2.0 * self.initial_energy_j / self.spring_constant_n_per_m)

    def reynolds_number(self, speed_m_per_s: float | np.ndarray) -> np.ndarray | float | None:
        """Particle Reynolds number ``Re = rho_f |v| 2r / eta``; None for an inviscid fluid."""
        if self.viscosity_pa_s <= 0.0:
            return None
        with np.errstate(over="ignore"):
            reynolds = self.fluid_density_kg_m3 * np.abs(speed_m_per_s) * 2.0 * self.radius_m / self.viscosity_pa_s
        return reynolds if np.all(np.isfinite(reynolds)) else None

    def valid_drag_law(self, max_reynolds: float | None) -> DragLaw | None:
        """The law the Reynolds number (and, at low Re, the penetration depth) says holds; None past the drag crisis."""
        return valid_drag_law(self, max_reynolds)

    # --- the closed-form solution -------------------------------------------------------------
    @property
    def has_exact_solution(self) -> bool:
        """Whether the motion has a closed form under this drag law."""
        return self.drag_law.has_exact_solution

    def exact(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """The closed-form ``(x(t) [m], v(t) [m/s])``; raises :class:`NoClosedFormError` for a law without one."""
        if not self.has_exact_solution:
            raise NoClosedFormError(self.drag_law.name)
        return self.drag_law.exact(self, t)

    def peak_speed_m_per_s(self, duration_s: float) -> float:
        """Largest ``|v(t)|`` of the exact motion over ``[0, duration_s]`` (laws with a closed form)."""
        if not self.has_exact_solution:
            raise NoClosedFormError(self.drag_law.name)
        return self.drag_law.peak_speed_m_per_s(self, duration_s)
