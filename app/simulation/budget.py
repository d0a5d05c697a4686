"""The work bounds of one request, and the checks that enforce them before anything is integrated.

A request may cost at most :attr:`WorkLimits.cpu_seconds` of CPU (estimated by :mod:`app.simulation.cost`
before any work; enforced again while error-controlled methods run, with :data:`RUNTIME_HEADROOM`) and
return at most :data:`MAX_OUTPUT_SAMPLES` samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app import solver
from app.model.sphere import SphereOnSpring
from app.simulation.cost import RESTARTED_EVALUATION_S, CostEstimate, evaluation_seconds
from app.simulation.errors import RefusedError
from app.simulation.memory import adaptive_history_rate, integration_inputs, report_requested_start
from app.simulation.scales import fastest_rate_per_s, stiffness_ratio
from app.simulation.text import g, sci

DEFAULT_CPU_SECONDS = 1.0  # per request: a second of one core, against milliseconds for the common request
RUNTIME_HEADROOM = 1.2  # a run may overshoot its estimate by this factor before it is stopped
MAX_OUTPUT_SAMPLES = 60_000  # samples x methods; about 4 MB of JSON at most
WHOLE_STEPS_REL_TOL = 1e-9  # duration/step within this of an integer counts as whole


@dataclass(frozen=True)
class WorkLimits:
    """How much one request may cost: CPU seconds on this machine."""

    cpu_seconds: float = DEFAULT_CPU_SECONDS


def check_output(methods: int, samples: int, smallest_max_points: int) -> None:
    """Refuse an answer of more than :data:`MAX_OUTPUT_SAMPLES` samples over all methods."""
    if samples * methods > MAX_OUTPUT_SAMPLES:
        most = max(MAX_OUTPUT_SAMPLES // methods - 1, smallest_max_points)
        raise RefusedError(
            "max_points",
            f"{methods} methods x {samples} samples exceed the output limit of {MAX_OUTPUT_SAMPLES}: "
            f"ask for max_points <= {most} or fewer methods",
        )


def check_stiffness(
    method: solver.AdaptiveMethod, system: SphereOnSpring, duration_s: float, s: float, d: float, limits: WorkLimits, rtol: float
) -> None:
    """Refuse an explicit adaptive method whose stability alone would cost more than the budget.

    A history force's fastest mode at ``rtol`` (:func:`~app.simulation.memory.adaptive_history_rate`) counts as a decay rate.
    """
    if method.real_stability_limit is None:
        return
    history = adaptive_history_rate(method, system, rtol) if system.drag_law.has_memory else 0.0
    fastest = max(fastest_rate_per_s(s, d), history)
    evaluations = duration_s * fastest / method.real_stability_limit * method.evaluations_per_step
    seconds = evaluations * evaluation_seconds(method, system)
    if seconds > limits.cpu_seconds:
        why = (
            f"the history force's fastest mode at rtol {g(rtol)} decays at {sci(history)}/s"
            if history > fastest_rate_per_s(s, d)
            else f"decay rates differ {sci(stiffness_ratio(s, d))}-fold"
        )
        raise RefusedError(
            "methods",
            f"{method.name} would need about {sci(evaluations)} evaluations ({seconds:.2g} s of CPU): the system is stiff "
            f"({why}) and an explicit method's step is held below "
            f"{g(method.real_stability_limit / fastest)} s; the limit is {limits.cpu_seconds:g} s: use radau, bdf or lsoda",
        )


def too_stiff_for(
    method: solver.AdaptiveMethod, system: SphereOnSpring, duration_s: float, s: float, d: float, limits: WorkLimits, rtol: float
) -> bool:
    """Whether :func:`check_stiffness` would refuse ``method`` here."""
    try:
        check_stiffness(method, system, duration_s, s, d, limits, rtol)
    except RefusedError:
        return True
    return False


def check_cost(cost: CostEstimate, limits: WorkLimits, advice: dict[str, str]) -> None:
    """Refuse a request whose estimated cost is over the budget, naming the field that governs the dearest part.

    ``advice`` maps a field to what to do with it ("raise time_step_s to at least 1e-4 s").
    """
    if cost.seconds <= limits.cpu_seconds:
        return
    field = cost.fields[cost.dominant]
    hint = advice.get(field, f"change {field}")
    raise RefusedError(
        field,
        f"this request would take about {cost.seconds:.2g} s of CPU ({cost.summary()}); the limit is {limits.cpu_seconds:g} s: {hint}",
    )


class AdaptiveBudget:
    """What is left of a request's CPU budget for its error-controlled runs, enforced while they run."""

    def __init__(self, limits: WorkLimits, estimated_other_seconds: float = 0.0, cancel: np.ndarray | None = None) -> None:
        self.left = limits.cpu_seconds * RUNTIME_HEADROOM - estimated_other_seconds
        self.limits = limits
        self.cancel = cancel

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
        kinks_m_per_s: tuple[float, ...] = (),
    ) -> solver.Trajectory:
        """Integrate ``system`` with ``method`` within what is left; a refusal names ``field`` (``label`` names the run).

        With ``kinks_m_per_s`` the run restarts wherever v crosses one (:func:`app.solver.integrate_restarted`).
        """
        x0 = system.initial_position_m
        per_evaluation = RESTARTED_EVALUATION_S if kinks_m_per_s else evaluation_seconds(method, system)
        allowance = max(int(self.left / per_evaluation), 0)
        params, z0, v_start = integration_inputs(system, adaptive_history_rate(method, system, rtol), duration_s)
        try:
            trajectory = method.integrate(
                system.dynamics, params, x0, v_start, duration_s, t, rtol, atol, allowance, self.cancel, z0, kinks_m_per_s
            )
        except solver.EvaluationLimitError as exc:
            raise RefusedError(
                field,
                f"{label} took more work than estimated and passed the budget of {self.limits.cpu_seconds:g} s of CPU of one request; "
                "shorten duration_s, loosen rtol and atol, or ask for fewer adaptive methods"
                + ("" if method.implicit else " (radau, bdf or lsoda if the system is stiff)"),
            ) from exc
        self.left -= trajectory.rhs_evaluations * per_evaluation
        return report_requested_start(trajectory, t, system.initial_velocity_m_per_s)
