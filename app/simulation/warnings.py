"""What a user should know about an answer, in plain sentences: physics out of range, unstable or inaccurate steps."""

from __future__ import annotations

from typing import Any

import numpy as np

from app import solver
from app.model.constants import DRAG_CRISIS_REYNOLDS
from app.model.drag import DRAG_LAWS
from app.model.sphere import Orientation, SphereOnSpring, spring_fundamental_ratio
from app.simulation.memory import integration_inputs, step_history_rate
from app.simulation.text import g, sci

ADDED_MASS_NOTE_FRACTION = 0.05  # an added mass above 5 % of the sphere's changes w0 by more than 2 %
ACCURACY_WARNING_FRACTION = 1e-2  # an error of 1 % of the amplitude is visible on a plot
ACCURACY_TARGET_FRACTION = 1e-3  # the step a warning recommends aims at 0.1 %
# A sphere on a lab spring rests within a few of its diameters of the spring's unloaded length; ten and more
# means a spring metres long (or, for a floating sphere, one held compressed far beyond what it could bear).
EQUILIBRIUM_WARNING_DIAMETERS = 10.0
SPRING_MASS_FREQUENCY_TOLERANCE = 0.01  # Rayleigh's w0 within 1 % of the exact fundamental: up to m_s = 1.33 m
CONTAINER_REYNOLDS_LIMIT = 1.0  # the wall and tank corrections are creeping-flow (Stokes) results
MEMORY_STABILITY_HALVINGS = 20  # a stable step a million times below the requested one is none worth naming


def _drag_warnings(system: SphereOnSpring, described: dict[str, Any]) -> list[str]:
    """The chosen law against the Reynolds number reached, and a better law where the registry knows one."""
    law = system.drag_law
    re_max = described["max_reynolds_number"]
    valid = DRAG_LAWS.get(described["valid_drag_law"] or "")
    if re_max is None:
        return []
    advice = f"use {valid.name}" if valid else f"no drag law here covers Re above {sci(DRAG_CRISIS_REYNOLDS)}, past the drag crisis"
    warnings = []
    outside = law.reynolds_warning(re_max, described["peak_speed_m_per_s"], advice)
    if outside:
        warnings.append(outside)
    elif valid is not None and valid is not law and valid.advantage:
        warnings.append(f"{valid.advantage}: use {valid.name}.")
    return warnings


def physics_warnings(system: SphereOnSpring, described: dict[str, Any]) -> list[str]:
    """Warnings about the model: the drag law's range, drag that vanishes, added mass left out, a floating sphere."""
    warnings = _drag_warnings(system, described)
    law = system.drag_law
    speed_scale = system.amplitude_scale_m * system.natural_angular_frequency_rad_per_s
    if system.fluid_density_kg_m3 > 0.0 and speed_scale > 0.0 and float(system.drag_force_n(speed_scale)) == 0.0:
        warnings.append(
            f"The viscosity is {g(system.viscosity_pa_s)}: no drag acts, although a real fluid of this density would resist the motion."
        )
    law_carries_added_mass = system.drag_state.added_mass_kg is not None
    if not system.added_mass and not law_carries_added_mass:
        carried = 0.5 * system.displaced_mass_kg
        if carried > ADDED_MASS_NOTE_FRACTION * system.mass_kg:
            warnings.append(
                f"The sphere carries about {g(carried)} kg of fluid with it (half its displaced mass, "
                f"{100 * carried / system.mass_kg:.3g} % of its own), which lowers w0; set added_mass=true to include it."
            )
    if system.added_mass and law_carries_added_mass:
        warnings.append(f"{law.name} already includes the added mass; added_mass=true adds nothing more.")
    if system.orientation is Orientation.VERTICAL:
        warnings += _equilibrium_warnings(system)
    return warnings + _container_warnings(system, described) + _spring_mass_warnings(system) + law.notes(system)


def _spring_mass_warnings(system: SphereOnSpring) -> list[str]:
    """Where Rayleigh's third of the spring's mass misses the exact fundamental frequency by more than 1 %."""
    ratio = spring_fundamental_ratio(system.mass_kg, system.spring_mass_kg)
    if abs(ratio - 1.0) <= SPRING_MASS_FREQUENCY_TOLERANCE:
        return []
    return [
        f"The spring is {system.spring_mass_kg / system.mass_kg:.3g} times as heavy as the sphere: Rayleigh's third of its mass "
        f"puts w0 {100 * abs(1.0 - 1.0 / ratio):.2g} % off the spring's exact fundamental frequency, and its own waves "
        "(higher modes) are not modelled."
    ]


def _container_warnings(system: SphereOnSpring, described: dict[str, Any]) -> list[str]:
    """Where the wall's or tank's factor on the drag is unreliable: near contact, or outside creeping flow."""
    placement = system.container
    if placement.size_m is None:
        return []
    warnings = []
    label = placement.container.label.lower()
    why = placement.out_of_range(system.radius_m)
    if why:
        warnings.append(f"The {label}'s factor on the drag ({system.viscous_correction:.3g}) is unreliable here: {why}.")
    reynolds = described["max_reynolds_number"]
    if reynolds is not None and reynolds > CONTAINER_REYNOLDS_LIMIT:
        warnings.append(
            f"Re reaches {sci(reynolds)}: the {label}'s factor on the drag ({system.viscous_correction:.3g}) is a creeping-flow "
            f"result (Re below about {CONTAINER_REYNOLDS_LIMIT:g}); at this Re the wall's effect is weaker and not modelled."
        )
    return warnings


def _equilibrium_warnings(system: SphereOnSpring) -> list[str]:
    """A floating sphere, and a rest position implausibly far from the spring's unloaded length."""
    x_eq = system.equilibrium_position_m
    diameters = abs(x_eq) / (2.0 * system.radius_m)
    warnings = []
    if system.lighter_than_fluid:
        warnings.append(
            f"The sphere ({g(system.sphere_density_kg_m3)} kg/m3) is lighter than the fluid ({g(system.fluid_density_kg_m3)} kg/m3): "
            f"buoyancy pulls it up, so it rests {g(-x_eq)} m above the spring's unloaded length."
        )
    if diameters <= EQUILIBRIUM_WARNING_DIAMETERS:
        return warnings
    if system.lighter_than_fluid:
        warnings.append(
            f"To hold the floating sphere down the spring must stay compressed by {g(-x_eq)} m ({g(diameters)} sphere diameters): "
            "a spring of this stiffness would buckle long before; a stiffer spring or a denser sphere keeps it plausible."
        )
    else:
        warnings.append(
            f"At rest the spring is stretched by {g(x_eq)} m ({g(diameters)} sphere diameters): a real spring this soft under this "
            "load would be metres long; check spring_constant_n_per_m, the mass and the fluid."
        )
    return warnings


def stability_warning(
    tableau: solver.ButcherTableau, system: SphereOnSpring, h: float, s: float, d: float
) -> tuple[str | None, float | None]:
    """A warning when steps of ``h`` are unstable for ``x'' = -s x - d v``, and the largest stable step up to ``h``."""
    largest = solver.largest_stable_step(tableau, h, s, d)
    where = f"w0 = {g(system.natural_angular_frequency_rad_per_s)} rad/s and zeta = {g(system.damping_ratio)}"
    if largest is None:
        others = "semi_implicit_euler or rk4" if tableau.name == "euler" else "rk4"
        return f"{tableau.name} is unstable at every step size for {where}: its amplitude grows each step; use {others}.", None
    if largest < h:
        return (
            f"{tableau.name} is unstable at time_step_s = {g(h)} s for {where}: its amplitude grows each step. "
            f"Steps below {g(largest)} s are stable.",
            largest,
        )
    return None, largest


def memory_stability_warning(
    tableau: solver.ButcherTableau, system: SphereOnSpring, h: float, duration_s: float
) -> tuple[str | None, float | None]:
    """:func:`stability_warning` for a system with history modes (resolved to ``1/h``, so each step has its own modes)."""

    def stable(step: float) -> bool:
        params, z0, _ = integration_inputs(system, step_history_rate(step), duration_s)
        assert z0 is not None
        return solver.is_stable_linear(tableau, step, solver.linear_jacobian(system.dynamics, params, z0.size))

    if stable(h):
        return None, h
    for halvings in range(1, MEMORY_STABILITY_HALVINGS + 1):
        if stable(smaller := h * 2.0**-halvings):
            return (
                f"{tableau.name} is unstable at time_step_s = {g(h)} s for this system and its history modes: its amplitude grows "
                f"each step. A step of {g(smaller)} s is stable.",
                smaller,
            )
    return f"{tableau.name} is unstable at every step tried for this system and its history modes; use an implicit method.", None


def accuracy_warning(name: str, order: int, max_error: float, amplitude: float, h: float) -> str | None:
    """A warning when a fixed-step method's error exceeds 1 % of the amplitude, with the step that would bring it near 0.1 %."""
    if not amplitude > 0.0 or max_error <= ACCURACY_WARNING_FRACTION * amplitude:
        return None
    target = ACCURACY_TARGET_FRACTION * amplitude
    recommended = h * (target / max_error) ** (1.0 / order)
    return (
        f"{name}'s error reaches {100.0 * max_error / amplitude:.3g} % of the amplitude at time_step_s = {g(h)} s; "
        f"a step of about {g(recommended)} s would bring it near {100.0 * ACCURACY_TARGET_FRACTION:g} %."
    )


def divergence_warning(name: str, result: dict[str, Any], failure: str | None) -> str:
    """Why a method's values stop: it diverged, or the integrator gave up (in its own words)."""
    at, at_t = result["diverged_at_step"], result["diverged_at_t_s"]
    where = (f" at step {at}" if at else "") + (f" (t = {g(at_t)} s)" if at_t is not None and np.isfinite(at_t) else "")
    if failure:
        return f"{name} failed{where}: {failure} Its values are null; radau or bdf may manage."
    return f"{name} diverged{where}: its state left every physical bound, so its values from there on are null."
