"""How finely a run resolves a history force: the fastest mode each method carries, and the inputs that follow.

A law with memory (:attr:`~app.model.drag.base.DragLaw.has_memory`) represents its kernel by decaying
modes up to a fastest rate ``a_top``; the part of the kernel faster than that acts as added inertia
(:mod:`app.model.history`). The error of that split falls as ``a_top`` grows, and the modes cost:

* fixed steps: ``a_top = 1/h``, the fastest memory a step can follow (``h a_top`` = 1 keeps every mode
  inside the stability region of every tableau here); the run's error falls about as ``h``;
* error-controlled implicit methods: at least :data:`MAX_HISTORY_RATE_PER_S`, and the explicit pairs' rate
  where a stiff spring asks for more; more modes cost them little;
* explicit pairs: ``a_top = w (C / rtol)^(2/3)``, where the measured error of the split,
  ``0.073 (a_top / w)^(-3/2)`` of the amplitude, is ten times below rtol; the mode makes them stiff, and
  the stiffness check refuses what would cost too much.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from app import solver
from app.model.history import HistoryModes
from app.model.sphere import SphereOnSpring

STEP_HISTORY_RATE = 1.0  # a_top h for fixed steps
ADAPTIVE_HISTORY_CONSTANT = 7.3e-3  # C of a_top = w (C/rtol)^(2/3): the split's error 0.073 (a_top/w)^-1.5, 10x below rtol
MAX_HISTORY_RATE_PER_S = 1e5  # past this the kernel's own error (about 2e-6 of the amplitude, measured) governs
HIGHEST_HISTORY_RATE_PER_S = 1e9  # a stiff solver's modes stop here (about 40 of them): beyond any spring the bounds allow
MIN_HISTORY_RATE_PER_S = 1e-6  # a rate for a system with no time scale at all (an undamped, unsprung case)


def step_history_rate(h: float) -> float:
    """``a_top`` [1/s] of a fixed-step run with step ``h`` [s]."""
    return STEP_HISTORY_RATE / h


def adaptive_history_rate(method: solver.AdaptiveMethod, system: SphereOnSpring, rtol: float) -> float:
    """``a_top`` [1/s] of an error-controlled run at ``rtol``: the cap for stiff solvers, from rtol for explicit pairs."""
    w = max(abs(system.eigenvalues_per_s[0]), system.natural_angular_frequency_rad_per_s, MIN_HISTORY_RATE_PER_S)
    accurate = w * (ADAPTIVE_HISTORY_CONSTANT / rtol) ** (2.0 / 3.0)
    if method.real_stability_limit is None:  # a stiff solver: the cap, or more where a stiff spring needs it
        return float(min(max(accurate, MAX_HISTORY_RATE_PER_S), HIGHEST_HISTORY_RATE_PER_S))
    return float(min(accurate, MAX_HISTORY_RATE_PER_S))


def mode_count(rate_per_s: float, horizon_s: float) -> int:
    """How many modes a history resolved to ``rate_per_s`` over ``horizon_s`` carries."""
    return int(HistoryModes(rate_per_s, horizon_s).rates_per_s.size)


class IntegrationInputs(NamedTuple):
    """What the integrators are given: the parameter array, the auxiliary states' start (None: none), the start velocity."""

    params: np.ndarray
    z0: np.ndarray | None
    v0_m_per_s: float


def report_requested_start(trajectory: solver.Trajectory, t: np.ndarray, v0: float) -> solver.Trajectory:
    """The sample at t = 0 shows the request's v0, whatever start velocity the law gave the integrators for the first instant."""
    trajectory.v[np.asarray(t) == 0.0] = v0
    return trajectory


def integration_inputs(system: SphereOnSpring, rate_per_s: float, horizon_s: float) -> IntegrationInputs:
    """The law's memory resolved to ``rate_per_s``, or its plain parameters (no auxiliary states, the request's v0)."""
    if not system.drag_law.has_memory:
        return IntegrationInputs(system.acceleration_parameters, None, system.initial_velocity_m_per_s)
    return IntegrationInputs(*system.drag_law.memory_inputs(system, rate_per_s, horizon_s))
