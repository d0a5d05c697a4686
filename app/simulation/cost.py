"""What a request will cost, in CPU seconds on this machine, estimated before anything is integrated.

The estimate is an upper bound built from the registries' own cost figures and a model of how many
steps each method takes:

* fixed step: ``n_steps x (stages x STAGE + STEP + evaluations x law)`` nanoseconds;
* error-controlled: ``A x cycles x rtol^(-e)`` accepted steps (``A`` and ``e`` per method, fitted to an
  undamped oscillator, the worst case), with ``cycles`` the oscillations (or e-folds of decay) while the
  motion is above the absolute tolerance; explicit methods at least ``T lambda_fast / stability limit``;
* the truth (the closed form on the grid, or the DOP853 reference), the output (samples x methods x
  arrays, computed and encoded), and a fixed overhead per request.

Every figure was measured by ``python -m bench`` on the project's 2-core build machine (see
docs/speed.md); :data:`SAFETY` covers run-to-run spread. ``tests/test_cost.py`` checks the estimate against the
process CPU time that runs really take.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from app import solver
from app.model.sphere import SphereOnSpring
from app.simulation.memory import adaptive_history_rate, mode_count, step_history_rate
from app.simulation.methods import EXACT, REFERENCE, REFERENCE_RTOL, RESTARTED_REFERENCE_ATOL_FRACTION, RESTARTED_REFERENCE_RTOL
from app.simulation.scales import AMPLITUDE_FLOOR_M, fastest_rate_per_s, linearized

NS = 1e-9
FIXED_STAGE_NS = 3.5  # one stage of the compiled fixed-step loop, the acceleration aside (rk4 on Stokes: 23 ns a step)
FIXED_STEP_NS = 1.5  # the step's own bookkeeping: sampling, the divergence test
EMBEDDED_EVALUATION_NS = 15.0  # one stage of the compiled Dormand-Prince loop, the acceleration aside
DENSE_SAMPLE_NS = 80.0  # one output time of a compiled pair's dense output (DOP853's, the dearer)
SAMPLE_VALUE_NS = 40.0  # one number of one output array: computed (energies) and written as JSON
PLAIN_ARRAYS = 3  # x, v and the energy per method and sample
ENERGY_TERM_ARRAYS = 9  # and kinetic, potential, dissipated, the energy error, the spring's and the drag's force
EXACT_SAMPLE_NS = 60.0  # one sample of the closed form
PEAK_SEARCH_S = 50e-6  # the closed form's peak speed
OWN_EXACT_S = 10e-3  # a law's own exact solution: its roots in 40 digits (Basset: measured 2.3-4.7 ms)
OWN_EXACT_SAMPLE_NS = 2_000.0  # ... and one sample of it (Basset: four Faddeeva functions, measured 0.5 us)
STABILITY_ANALYSIS_S = 0.5e-3  # the exact stability verdict and largest stable step of one fixed-step method
REQUEST_OVERHEAD_S = 1e-3  # validation, the derived quantities, the warnings, a thread hop
MIN_ADAPTIVE_STEPS = 20  # an error-controlled run takes a few steps whatever the problem
NONSMOOTH_FACTOR = 2.0  # rejected steps at a kink of the force (v = 0, a switch of regime)
DECAY_EFOLDS_MARGIN = 1.0  # e-folds beyond the one that takes the motion below the absolute tolerance
REFERENCE_DENSE_SAMPLES = 4001  # the reference's own dense samples, for the peak speed (see run.REFERENCE_SPEED_SAMPLES)
MODE_STAGE_NS = 1.5  # one history mode in one stage of a fixed-step loop (measured 1.0-1.3 ns)
MEMORY_EVALUATION_S = 12e-6  # one SciPy right-hand side of a system with history modes (measured 7-16 us, 25-33 modes)
MEMORY_STEPS_PER_MODE = 15.0  # accepted steps an error-controlled run spends per history mode at the start (measured 11-15)
MEMORY_IMPLICIT_STEP_FACTOR = 4.0  # SciPy's stiff steps on [x, v, z] against [x, v] (measured 2.2x radau, bdf; 4x lsoda)
RESTARTED_EVALUATION_S = 12e-6  # one evaluation of a reference restarted at kinks: SciPy's DOP853, Python-level (measured 11-12 us)
RESTART_EVALUATIONS = 40  # a restart's own evaluations: the event's root, the new first step (measured 20-35)
SAFETY = 1.5  # the estimate is an upper bound: about the largest run-to-run and problem-to-problem spread measured


@dataclass
class CostEstimate:
    """Estimated CPU seconds of one request, by part, with the request field that governs each part."""

    parts: dict[str, float] = field(default_factory=dict)
    fields: dict[str, str] = field(default_factory=dict)

    def add(self, name: str, seconds: float, governed_by: str) -> None:
        """Add ``seconds`` of work called ``name``, which ``governed_by`` (a request field) controls."""
        self.parts[name] = self.parts.get(name, 0.0) + seconds
        self.fields[name] = governed_by

    @property
    def seconds(self) -> float:
        """The whole estimate [s of CPU]."""
        return sum(self.parts.values())

    @property
    def dominant(self) -> str:
        """The part that costs most."""
        return max(self.parts, key=self.parts.__getitem__)

    def summary(self, most: int = 3) -> str:
        """``"rk4 2.9 s, rk45 0.2 s"``: the largest parts."""
        top = sorted(self.parts.items(), key=lambda item: -item[1])[:most]
        return ", ".join(f"{name} {seconds:.2g} s" for name, seconds in top)


def fixed_step_seconds(tableau: solver.ButcherTableau, system: SphereOnSpring, n_steps: int, h: float, duration_s: float) -> float:
    """CPU seconds of ``n_steps`` steps of ``h`` of ``tableau`` under the system's drag law (and its history modes)."""
    law_ns = system.drag_law.cost_per_evaluation_ns
    modes = mode_count(step_history_rate(h), duration_s) if system.drag_law.has_memory else 0
    per_step = tableau.stages * (FIXED_STAGE_NS + modes * MODE_STAGE_NS) + FIXED_STEP_NS + tableau.evaluations_per_step * law_ns
    return SAFETY * n_steps * per_step * NS


def _cycles(system: SphereOnSpring, duration_s: float, atol: float) -> tuple[float, float]:
    """``(active, rest)``: oscillations (or e-folds of a decay) while the motion is above ``atol``, and the oscillations after.

    An error control follows the motion closely while it is above the absolute tolerance and more loosely after.
    """
    amplitude = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M)
    decay = system.decay_time_s
    active = duration_s
    if decay is not None and math.isfinite(decay):
        active = min(duration_s, decay * (math.log1p(amplitude / max(atol, AMPLITUDE_FLOOR_M)) + DECAY_EFOLDS_MARGIN))
    wd = system.damped_angular_frequency_rad_per_s
    if wd:
        return active * wd / (2.0 * math.pi), (duration_s - active) * wd / (2.0 * math.pi)
    return (active / decay if decay else active * system.natural_angular_frequency_rad_per_s), 0.0


def adaptive_steps(method: solver.AdaptiveMethod, system: SphereOnSpring, duration_s: float, rtol: float, atol: float) -> float:
    """Upper bound of the accepted steps of an error-controlled method on this system."""
    active, rest = _cycles(system, duration_s, atol)
    if not method.decayed_step_scale:  # no model of the decayed motion: follow it as closely as the live one
        active, rest = active + rest, 0.0
    accuracy: float = method.steps_per_cycle * active * rtol ** (-method.tolerance_exponent)
    if rest:
        accuracy += rest * 2.0 * math.pi / (method.decayed_step_scale * rtol**method.decayed_step_exponent)
    if system.drag_law.nonsmooth_speeds_m_per_s(system):
        accuracy *= NONSMOOTH_FACTOR
    if system.drag_law.has_memory:  # every decade of the history's rates has its own transient to follow
        accuracy = max(accuracy, MEMORY_STEPS_PER_MODE * mode_count(adaptive_history_rate(method, system, rtol), duration_s))
    stability = 0.0
    if method.real_stability_limit is not None:  # the step stays below limit / |lambda|, |lambda| = w0 for an oscillation
        s, d = linearized(system, 0.0)
        largest_rate = max(fastest_rate_per_s(s, d), system.natural_angular_frequency_rad_per_s)
        if system.drag_law.has_memory:
            largest_rate = max(largest_rate, adaptive_history_rate(method, system, rtol))
        stability = duration_s * largest_rate / method.real_stability_limit
    return max(accuracy, stability, MIN_ADAPTIVE_STEPS)


def evaluation_seconds(method: solver.AdaptiveMethod, system: SphereOnSpring) -> float:
    """CPU seconds of one right-hand-side evaluation of ``method`` under the system's drag law."""
    if system.drag_law.has_memory:
        return MEMORY_EVALUATION_S * (MEMORY_IMPLICIT_STEP_FACTOR if method.implicit else 1.0)
    if method.seconds_per_evaluation is not None:
        return method.seconds_per_evaluation
    return (EMBEDDED_EVALUATION_NS + system.drag_law.cost_per_evaluation_ns) * NS


def adaptive_seconds(
    method: solver.AdaptiveMethod, system: SphereOnSpring, duration_s: float, rtol: float, atol: float, samples: int
) -> float:
    """CPU seconds of one error-controlled run sampled at ``samples`` times."""
    steps = adaptive_steps(method, system, duration_s, rtol, atol)
    if system.drag_law.has_memory and method.implicit:
        seconds = steps * method.seconds_per_step * MEMORY_IMPLICIT_STEP_FACTOR
    elif system.drag_law.has_memory:
        seconds = steps * method.evaluations_per_step * MEMORY_EVALUATION_S
    elif method.tableau is not None:
        seconds = steps * method.evaluations_per_accepted_step * evaluation_seconds(method, system) + samples * DENSE_SAMPLE_NS * NS
    else:
        seconds = steps * method.seconds_per_step
    return SAFETY * seconds


def reference_seconds(
    system: SphereOnSpring, duration_s: float, samples: int, method: solver.AdaptiveMethod, restarted: bool = False
) -> float:
    """CPU seconds of the reference solution with ``method`` (DOP853 at rtol 1e-12, or Radau where that is too stiff).

    ``restarted`` (a force with kinks): SciPy's method restarted at each, two crossings of each kink a period (or an
    e-fold of decay).
    """
    kinks = 2 * len(system.drag_law.nonsmooth_speeds_m_per_s(system))
    if not kinks or not restarted:
        scale = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M) * REFERENCE_RTOL
        return adaptive_seconds(method, system, duration_s, REFERENCE_RTOL, scale, samples)
    scale = max(system.amplitude_scale_m, AMPLITUDE_FLOOR_M) * RESTARTED_REFERENCE_ATOL_FRACTION
    steps = adaptive_steps(method, system, duration_s, RESTARTED_REFERENCE_RTOL, scale)
    active, rest = _cycles(system, duration_s, scale)
    restarts = kinks * (active + rest + 1.0)
    evaluations = steps * max(method.evaluations_per_step, 1) + restarts * RESTART_EVALUATIONS
    return SAFETY * evaluations * RESTARTED_EVALUATION_S * (MEMORY_IMPLICIT_STEP_FACTOR if method.implicit else 1.0)


def exact_seconds(system: SphereOnSpring, n_samples: int, duration_s: float) -> float:
    """CPU seconds of the closed form on ``n_samples`` times and its peak speed (a law's own exact solution costs more)."""
    if system.drag_law.classical_closed_form:
        return PEAK_SEARCH_S + n_samples * EXACT_SAMPLE_NS * NS
    samples = n_samples + system.drag_law.peak_search_samples(system, duration_s)
    return SAFETY * (OWN_EXACT_S + OWN_EXACT_SAMPLE_NS * NS * samples)


def simulation_cost(
    system: SphereOnSpring,
    methods: tuple[str, ...],
    n_steps: int,
    time_step_s: float,
    n_samples: int,
    duration_s: float,
    rtol: float,
    atol: float,
    energy_terms: bool,
    reference_method: solver.AdaptiveMethod,
    restarted: bool = False,
) -> CostEstimate:
    """The CPU cost of one run: every method, the truth (``reference_method`` where there is no closed form), the output."""
    cost = CostEstimate()
    cost.add("overhead", REQUEST_OVERHEAD_S, "methods")
    if system.has_exact_solution:
        cost.add(EXACT, exact_seconds(system, n_samples, duration_s), "max_points")
    if not system.has_exact_solution or REFERENCE in methods:  # the reference runs when it is the truth or is asked for
        samples = n_samples + REFERENCE_DENSE_SAMPLES
        cost.add(REFERENCE, reference_seconds(system, duration_s, samples, reference_method, restarted), "duration_s")
    for name in methods:
        method = solver.METHODS.get(name)
        if isinstance(method, solver.ButcherTableau):
            cost.add(name, fixed_step_seconds(method, system, n_steps, time_step_s, duration_s) + STABILITY_ANALYSIS_S, "time_step_s")
        elif isinstance(method, solver.AdaptiveMethod):
            cost.add(name, adaptive_seconds(method, system, duration_s, rtol, atol, n_samples), "rtol")
    arrays = ENERGY_TERM_ARRAYS if energy_terms else PLAIN_ARRAYS
    cost.add("output", SAFETY * len(methods) * n_samples * arrays * SAMPLE_VALUE_NS * NS, "max_points")
    return cost
