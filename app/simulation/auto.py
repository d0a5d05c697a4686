"""``drag=auto``: the drag law the Reynolds number says holds, found by running, checking Re and running again.

Start from the default law (Stokes); find the peak speed of its motion (the closed form for a linear law,
a short compiled rk4 run for a nonlinear one), hence the peak Re; if the registry's valid law for that Re
(:func:`app.model.drag.valid_drag_law`) is another law, take it and repeat. It settles in one or two rounds
on every table fluid; a law whose Re points back at a law already tried ends the search there.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from app import solver
from app.model.drag import DEFAULT_DRAG_LAW, DRAG_LAWS, DragLaw
from app.model.sphere import SphereOnSpring
from app.simulation.scales import divergence_bound
from app.simulation.studies import batch_steps

AUTO_DRAG_LAW = "auto"
MAX_ROUNDS = 4  # more laws than the registry's chain of Re ranges: every case settles in at most two (tested)
PEAK_PERIODS = 3.0  # a passive oscillator's fastest swing is its first: three periods hold it
MAX_PEAK_STEPS = 20_000  # about 0.6 ms of rk4 (it runs while the request is priced); a stiffer case gets its energy bound


@dataclass(frozen=True)
class AutoChoice:
    """The system with the law chosen, and the laws tried in turn (the last is the one chosen)."""

    system: SphereOnSpring
    tried: tuple[str, ...]
    settled: bool
    """Whether the chosen law's own Re lies in its range (False: the search went round in a circle)."""


def peak_speed_m_per_s(system: SphereOnSpring, duration_s: float) -> float:
    """The largest |v| over the first periods of the motion (its closed form, or rk4 for a nonlinear law)."""
    if system.has_exact_solution:
        return system.peak_speed_m_per_s(duration_s)
    horizon = min(duration_s, PEAK_PERIODS * 2.0 * math.pi / system.natural_angular_frequency_rad_per_s)
    steps, needed, _ = batch_steps([system], horizon)  # the fluid comparison's rk4 steps: accurate, and stable
    h = float(steps[0])
    bound = math.sqrt(2.0 * system.initial_energy_j / system.effective_mass_kg)  # no passive motion is faster
    if needed[0] > MAX_PEAK_STEPS:
        return bound
    params = np.array([system.acceleration_parameters])
    batch = solver.integrate_fixed_batch(
        solver.RK4,
        system.dynamics,
        params,
        np.array([system.initial_position_m]),
        np.array([system.initial_velocity_m_per_s]),
        horizon,
        np.array([h]),
        divergence_bound(system),
    )
    peak = float(batch.peak_speed[0])
    return peak if math.isfinite(peak) else bound


def nearest_law(reynolds: float) -> DragLaw:
    """The law whose Reynolds range lies nearest ``reynolds`` (in ln Re): past the drag crisis, the Newton-regime laws."""

    def distance(law: DragLaw) -> float:
        low, high = law.reynolds_range
        if reynolds > high:
            return math.log(reynolds / high)
        return math.log(low / reynolds) if 0.0 < reynolds < low else 0.0

    return min(sorted(DRAG_LAWS.values(), key=lambda law: law.priority), key=distance)


def resolve_drag_law(system: SphereOnSpring, duration_s: float) -> AutoChoice:
    """The law the Reynolds number of its own motion says holds for ``system`` (whatever law it came with)."""
    law: DragLaw = DRAG_LAWS[DEFAULT_DRAG_LAW]
    tried: list[str] = []
    candidate = system
    for _ in range(MAX_ROUNDS):
        candidate = dataclasses.replace(system, drag_law=law)
        tried.append(law.name)
        reynolds = candidate.reynolds_number(peak_speed_m_per_s(candidate, duration_s))
        if reynolds is None:  # an inviscid fluid: no Re, and no drag in any law's viscous part
            return AutoChoice(candidate, tuple(tried), False)
        valid = candidate.valid_drag_law(float(reynolds))
        if valid is law:
            return AutoChoice(candidate, tuple(tried), True)
        following = valid or nearest_law(float(reynolds))
        if following.name in tried:  # two laws point at each other: keep the one the registry tries first
            if following.priority < law.priority:
                candidate = dataclasses.replace(system, drag_law=following)
                tried.append(following.name)
            break
        law = following
    return AutoChoice(candidate, tuple(tried), False)


def auto_note(choice: AutoChoice) -> str:
    """One sentence for the warnings: what drag=auto chose and why."""
    chain = " -> ".join(choice.tried)
    law = choice.system.drag_law
    if choice.settled:
        return f"drag=auto chose {law.name} ({chain}): the Reynolds number of its own motion lies in its range."
    if choice.system.reynolds_number(1.0) is None:
        return f"drag=auto kept {law.name}: an inviscid fluid has no Reynolds number to choose a law by."
    return (
        f"drag=auto tried {chain} and kept {law.name}: no law is valid at the Reynolds number of its own motion "
        "(past the drag crisis), or two laws each say the other holds (near the edge of a range; the registry's first is kept)."
    )
