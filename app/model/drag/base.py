"""What a drag law is: one entry of the registry holds everything about its law.

A law gives the velocity-dependent force ``F_drag(v)`` [N] twice, once as NumPy (for energy
bookkeeping, harmonic balance and the page's numbers) and once as a compiled acceleration for the
integrators, ``a = -(k/m_eff) x - F_drag(v)/m_eff + (m - rho_f V) g / m_eff``, whose parameter
array starts with the two entries every law shares (:data:`P_STIFFNESS`, :data:`P_CONSTANT`) and
continues with the law's own (from :data:`P_DRAG`). Beside the force an entry carries its name,
label, formula, reference, whether it is linear (then the motion has a closed form), the Reynolds
numbers where it holds, where its force is not smooth, and the measured cost of one evaluation.

Hooks for laws that need more: auxiliary states of the integrated system (a history force),
a law's own exact solution (:meth:`DragLaw.exact`), an added mass the law itself carries, and
meta-laws that stand for another law once the flow is known (:meth:`DragLaw.resolve`).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from app.integrators.compiled import Dynamics
from app.model.closed_form import free_motion, peak_speeds

if TYPE_CHECKING:
    from app.model.sphere import SphereOnSpring

P_STIFFNESS = 0  # k / m_eff [1/s^2]
P_CONSTANT = 1  # (m - rho_f V) g / m_eff [m/s^2]
P_DRAG = 2  # index of a law's first own parameter
HARMONIC_BALANCE_SAMPLES = 512  # quadrature points over one cycle; periodic, so spectrally accurate


@dataclass(frozen=True)
class LawState:
    """What a law says about one system before anything is integrated."""

    damping_kg_per_s: float | None = None
    """Linear laws: the damping coefficient c of ``F = c v``; None for a nonlinear law."""
    added_mass_kg: float | None = None
    """Fluid inertia the law itself carries; None: the sphere's own rule (``added_mass``)."""
    quantities: Mapping[str, float | None] = field(default_factory=dict)
    """Law-specific derived quantities, each named with its unit."""
    poles_per_s: tuple[complex, complex] | None = None
    """The dominant pair of the motion's characteristic roots where the law's own differ from ``m_eff s^2 + c s + k``."""
    model: Any = None
    """The law's own solver of the exact motion for this system (built once per system), if it has one."""
    oscillates: bool | None = None
    """The law's own verdict on whether the motion oscillates where its poles say more than zeta (None: zeta decides)."""


def number(value: float) -> str:
    """Three significant figures, plain below 10^4 and as 4.5e4 above (how the warnings write numbers)."""
    if not math.isfinite(value):
        return "infinite"
    if abs(value) < 1e4:
        return f"{value:.3g}"
    mantissa, exponent = f"{value:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


class DragLaw(ABC):
    """One law of fluid resistance; subclasses are data plus the force, and register one instance each."""

    name: ClassVar[str]
    """The API's name of the law (``drag=...``)."""
    label: ClassVar[str]
    """How the law reads as a title, e.g. ``Stokes``."""
    prose: ClassVar[str]
    """How the law reads inside a sentence, e.g. ``Stokes drag``."""
    formula: ClassVar[str]
    """The force in one line, e.g. ``F = 6 pi eta r v``."""
    description: ClassVar[str]
    """One line: what the law is and where it holds."""
    reference: ClassVar[str]
    """Where the law comes from."""
    linear: ClassVar[bool]
    """Linear in v (and dv/dt): the motion then has a closed form."""
    reynolds_range: ClassVar[tuple[float, float]]
    """``(lowest, highest)`` particle Reynolds number ``Re = rho_f |v| 2r / eta`` where the law holds."""
    priority: ClassVar[int]
    """Order in which the laws are tried when choosing the valid one (lowest first)."""
    dynamics: ClassVar[Dynamics]
    """The compiled acceleration the integrators run."""
    cost_per_evaluation_ns: ClassVar[float]
    """Measured time of one compiled acceleration call inside a fixed-step loop [ns] (``python -m bench``)."""
    classical_closed_form: ClassVar[bool] = True
    """Whether the exact motion is the damped oscillator's (vectorizable over systems); False for a law with its own."""
    too_fast: ClassVar[str] = "underestimates the drag here"
    """What goes wrong above the law's Reynolds range, in a sentence."""
    too_slow: ClassVar[str] = "misses the viscous drag below"
    """What goes wrong below it."""
    advantage: ClassVar[str | None] = None
    """Why to prefer this law where another law holds as well; None if there is no reason."""
    extra_inputs: ClassVar[tuple[str, ...]] = ()
    """Inputs of :class:`~app.model.sphere.SphereOnSpring` the law reads beyond the sphere, spring and fluid."""

    # --- the force --------------------------------------------------------------------------
    @abstractmethod
    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        """The law's own entries of the acceleration's parameter array, from :data:`P_DRAG` on (per unit effective mass)."""

    @abstractmethod
    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:
        """``F_drag(v)`` [N] for velocities ``v`` [m/s] (for a law with inertia terms, its damping part)."""

    def state(self, system: SphereOnSpring) -> LawState:  # noqa: ARG002
        """The law's linear damping, own added mass and derived quantities for ``system`` (computed once per system)."""
        return LawState()

    def slope_at_rest_kg_per_s(self, system: SphereOnSpring) -> float:
        """``dF/dv`` at ``v = 0`` [kg/s]: the damping of vanishingly small motion."""
        h = 1e-9 * max(system.amplitude_scale_m * system.natural_angular_frequency_rad_per_s, 1e-12)
        return float(self.force_n(system, np.array(h))) / h

    def equivalent_damping_kg_per_s(self, system: SphereOnSpring) -> float:
        """The energy-equivalent linear damping at the initial amplitude (harmonic balance; exact for linear laws).

        ``c_eq = (1 / (pi A^2 w)) * energy lost over one cycle of x = A cos(w t)``, ``w = sqrt(k / m_eff)``
        (N. Minorsky, *Nonlinear Oscillations*, 1962, ch. 14); at zero amplitude, ``dF/dv`` at rest.
        """
        linear = system.drag_state.damping_kg_per_s
        if linear is not None:
            return linear
        w = system.natural_angular_frequency_rad_per_s
        amplitude = system.amplitude_scale_m
        if amplitude <= 0.0:
            return self.slope_at_rest_kg_per_s(system)
        theta = np.linspace(0.0, 2.0 * math.pi, HARMONIC_BALANCE_SAMPLES, endpoint=False)
        v = amplitude * w * np.cos(theta)
        power = self.force_n(system, v) * v
        return float(np.mean(power) * 2.0 / (amplitude * w) ** 2)

    def nonsmooth_speeds_m_per_s(self, system: SphereOnSpring) -> tuple[float, ...]:  # noqa: ARG002
        """Speeds ``|v|`` at which the force is not smooth (its derivatives jump); an event-restarted reference stops there."""
        return ()

    # --- systems with memory ------------------------------------------------------------------
    @property
    def has_memory(self) -> bool:
        """Whether the integrated system carries auxiliary states (a history force) beside ``[x, v]``."""
        return self.dynamics.has_memory

    def memory_inputs(
        self,
        system: SphereOnSpring,  # noqa: ARG002
        fastest_rate_per_s: float,  # noqa: ARG002
        horizon_s: float,  # noqa: ARG002
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """``(params, z0, v0)`` of a law with memory, its history resolved up to ``fastest_rate_per_s`` over ``horizon_s``.

        ``v0`` is the velocity the integrated run starts from [m/s] (the law may account there for what its
        representation leaves out of the first instant).
        """
        raise TypeError(f"{self.name} has no auxiliary states")

    def notes(self, system: SphereOnSpring) -> list[str]:  # noqa: ARG002
        """Sentences the law adds to a run's warnings about its own model (none by default)."""
        return []

    # --- the exact motion ------------------------------------------------------------------------
    @property
    def has_exact_solution(self) -> bool:
        """Whether :meth:`exact` gives the motion in closed form."""
        return self.linear

    def exact(self, system: SphereOnSpring, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """The closed-form ``(x(t) [m], v(t) [m/s])``; for a linear law the damped oscillator's, in every regime."""
        x_eq = system.equilibrium_position_m
        x, v = free_motion(
            t,
            system.initial_position_m - x_eq,
            system.initial_velocity_m_per_s,
            system.decay_rate_per_s,
            system.natural_angular_frequency_rad_per_s,
        )
        return x + x_eq, v

    def peak_search_samples(self, system: SphereOnSpring, duration_s: float) -> int:  # noqa: ARG002
        """Samples of its own exact motion a law evaluates to find the peak speed (0: found in closed form)."""
        return 0

    def peak_speed_m_per_s(self, system: SphereOnSpring, duration_s: float) -> float:
        """Largest ``|v(t)|`` of the exact motion over ``[0, duration_s]``: the damped oscillator's, found in closed form."""
        x0 = system.initial_position_m - system.equilibrium_position_m
        gamma, w0 = system.decay_rate_per_s, system.natural_angular_frequency_rad_per_s
        v0 = system.initial_velocity_m_per_s
        return float(peak_speeds(duration_s, np.array([x0]), np.array([v0]), np.array([gamma]), np.array([w0]))[0])

    # --- where it holds --------------------------------------------------------------------------------
    def applies(self, system: SphereOnSpring, max_reynolds: float) -> bool:  # noqa: ARG002
        """Whether the law holds for this system at a peak Reynolds number of ``max_reynolds``."""
        low, high = self.reynolds_range
        return low <= max_reynolds <= high

    def reynolds_warning(self, max_reynolds: float, peak_speed_m_per_s: float, advice: str) -> str | None:
        """A sentence when ``max_reynolds`` lies outside the law's range; None inside it."""
        low, high = self.reynolds_range
        if max_reynolds > high:
            return (
                f"Re reaches {number(max_reynolds)} (peak speed {peak_speed_m_per_s:.3g} m/s): {self.prose} holds only below "
                f"about Re = {number(high)} and {self.too_fast}; {advice}."
            )
        if max_reynolds < low:
            return (
                f"Re reaches only {number(max_reynolds)}: {self.prose} holds for about {number(low)} < Re < {number(high)} "
                f"and {self.too_slow}; {advice}."
            )
        return None

    def resolve(self, system: SphereOnSpring) -> DragLaw:  # noqa: ARG002
        """The law that actually acts; a meta-law (one that stands for whichever law the flow calls for) returns that law."""
        return self


DRAG_LAWS: dict[str, DragLaw] = {}
"""Every drag law by name, in the order they were registered: the source of the API's ``drag`` choices."""


def register(law: DragLaw) -> DragLaw:
    """Add ``law`` to :data:`DRAG_LAWS`; its name must be new."""
    if law.name in DRAG_LAWS:
        raise ValueError(f"a drag law named {law.name!r} is registered already")
    DRAG_LAWS[law.name] = law
    return law


def unregister(name: str) -> None:
    """Remove a law (for tests that register a law of their own)."""
    DRAG_LAWS.pop(name)


def valid_drag_law(system: SphereOnSpring, max_reynolds: float | None) -> DragLaw | None:
    """The law the Reynolds number says holds here (first by priority); None if none does or Re is unknown."""
    if max_reynolds is None:
        return None
    for law in sorted(DRAG_LAWS.values(), key=lambda law: law.priority):
        if law.applies(system, max_reynolds):
            return law
    return None
