"""What every integrator returns, and how it reports running out of its allowance."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class EvaluationLimitError(RuntimeError):
    """An adaptive integration needed more right-hand-side evaluations than allowed."""

    def __init__(self, method: str, limit: int) -> None:
        super().__init__(f"{method} needed more than {limit} right-hand-side evaluations")
        self.method = method
        self.limit = limit


@dataclass
class Trajectory:
    """One method's answer: ``x`` [m] and ``v`` [m/s] on the output times and the full-resolution final state.

    ``x``/``v`` are NaN after a divergence; ``final_*`` are None then.
    """

    method: str
    x: np.ndarray
    v: np.ndarray
    final_t: float
    final_x: float | None
    final_v: float | None
    steps: int
    rhs_evaluations: int
    rejected_steps: int | None = None
    diverged_at_step: int | None = None
    diverged_at_t: float | None = None
    failure: str | None = None
    """Why an adaptive method stopped before ``t_end``, in the integrator's words."""
