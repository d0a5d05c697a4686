"""Work and output bounds of one request, and the checks that enforce them before anything is integrated.

No valid request may take more than about a second of CPU or return more than a few megabytes.
"""

from __future__ import annotations

import math

import numpy as np

from app import solver
from app.model.sphere import SphereOnSpring
from app.simulation.errors import RefusedError
from app.simulation.text import g, sci

MAX_FIXED_STEPS = 10_000_000  # ~0.1-0.3 s for one compiled fixed-step method
MAX_ADAPTIVE_RHS_EVALUATIONS = 60_000  # RK45-equivalent: ~0.5 s of SciPy's Python-level stepping in all
MAX_OUTPUT_SAMPLES = 60_000  # samples x methods; about 4 MB of JSON at most
MIN_SAMPLES_PER_METHOD = 1  # the output grid keeps t = 0 and t = duration_s at least

DIVERGENCE_FACTOR = 1e6  # a passive system never exceeds its initial amplitude scale
AMPLITUDE_FLOOR_M = 1e-15  # amplitudes below this are rounding; tolerances and bounds scale from at least this
WHOLE_STEPS_REL_TOL = 1e-9  # duration/step within this of an integer counts as whole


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


def check_fixed_steps(n_steps: int, duration_s: float) -> None:
    """Refuse a fixed-step run of more than :data:`MAX_FIXED_STEPS` steps."""
    if n_steps > MAX_FIXED_STEPS:
        raise RefusedError(
            "time_step_s",
            f"needs about {sci(n_steps)} fixed steps; the limit is {sci(MAX_FIXED_STEPS)}: "
            f"shorten duration_s or raise time_step_s to at least {g(duration_s / MAX_FIXED_STEPS)} s",
        )


def check_output(methods: int, samples: int, smallest_max_points: int) -> None:
    """Refuse an answer of more than :data:`MAX_OUTPUT_SAMPLES` samples over all methods."""
    if samples * methods > MAX_OUTPUT_SAMPLES:
        most = max(MAX_OUTPUT_SAMPLES // methods - 1, smallest_max_points)
        raise RefusedError(
            "max_points",
            f"{methods} methods x {samples} samples exceed the output limit of {MAX_OUTPUT_SAMPLES}: "
            f"ask for max_points <= {most} or fewer methods",
        )


def check_stiffness(method: solver.AdaptiveMethod, duration_s: float, s: float, d: float, field: str = "methods") -> None:
    """Refuse an explicit adaptive method whose stability alone would need more evaluations than allowed."""
    if method.real_stability_limit is None:
        return
    fastest = fastest_rate_per_s(s, d)
    evaluations = duration_s * fastest / method.real_stability_limit * method.evaluations_per_step
    if evaluations > MAX_ADAPTIVE_RHS_EVALUATIONS:
        raise RefusedError(
            field,
            f"{method.name} would need about {sci(evaluations)} evaluations: the system is stiff (decay rates differ "
            f"{sci(stiffness_ratio(s, d))}-fold) and an explicit method's step is held below "
            f"{g(method.real_stability_limit / fastest)} s; the limit is {sci(MAX_ADAPTIVE_RHS_EVALUATIONS)}: "
            "use radau, bdf or lsoda",
        )


class AdaptiveBudget:
    """The adaptive methods' shared allowance of right-hand-side evaluations (RK45-equivalent) in one request."""

    def __init__(self, total: float = MAX_ADAPTIVE_RHS_EVALUATIONS) -> None:
        self.left = total

    def run(
        self,
        method: solver.AdaptiveMethod,
        system: SphereOnSpring,
        duration_s: float,
        t: np.ndarray,
        rtol: float,
        atol: float | np.ndarray,
        label: str,
        field: str = "methods",
    ) -> solver.Trajectory:
        """Integrate ``system`` with ``method`` within what is left; a refusal names ``field`` (``label`` names the run)."""
        x0, v0 = system.initial_position_m, system.initial_velocity_m_per_s
        allowance = max(int(self.left / method.relative_cost), 0)
        try:
            trajectory = method.integrate(system.dynamics, system.acceleration_parameters, x0, v0, duration_s, t, rtol, atol, allowance)
        except solver.EvaluationLimitError as exc:
            raise RefusedError(
                field,
                f"{label} would exceed the budget of {sci(MAX_ADAPTIVE_RHS_EVALUATIONS)} right-hand-side evaluations "
                "(RK45-equivalent) for the adaptive methods of one request; shorten duration_s, loosen rtol and atol, "
                "or ask for fewer adaptive methods" + ("" if method.implicit else " (radau, bdf or lsoda if the system is stiff)"),
            ) from exc
        self.left -= trajectory.rhs_evaluations * method.relative_cost
        return trajectory
