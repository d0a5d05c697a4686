"""The registry of integrators: every method by name, as data.

Fixed-step methods are :class:`~app.integrators.tableau.ButcherTableau` entries; error-controlled
ones are :class:`AdaptiveMethod` entries, run either by the compiled Dormand-Prince loop (when they
carry an embedded tableau) or by SciPy. :data:`METHODS` is the source of the API's method names.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from app.integrators.base import Trajectory
from app.integrators.compiled import Dynamics
from app.integrators.embedded import DORMAND_PRINCE_54, DORMAND_PRINCE_853, EmbeddedTableau, integrate_embedded
from app.integrators.scipy_methods import integrate_restarted, integrate_scipy
from app.integrators.tableau import EULER, RK4, SEMI_IMPLICIT_EULER, ButcherTableau


@dataclass(frozen=True)
class AdaptiveMethod:
    """An error-controlled method: the compiled pair of ``tableau``, or SciPy's ``scipy_name``."""

    name: str
    scipy_name: str
    order: int
    implicit: bool
    label: str
    description: str
    real_stability_limit: float | None = None
    """For explicit methods, the largest ``|h lambda|`` that is stable on the negative real axis."""
    evaluations_per_step: int = 0
    seconds_per_evaluation: float | None = None
    """SciPy's methods: CPU time per right-hand-side evaluation, linear algebra included (measured); None: compiled."""
    tableau: EmbeddedTableau | None = None
    """For the explicit pairs, the tableau of the compiled loop that reproduces SciPy's; None runs SciPy itself."""
    steps_per_cycle: float = 1.0
    """Accepted steps per oscillation at rtol = 1 on an undamped oscillator; ``A`` of ``steps = A rtol^(-e)`` (measured)."""
    tolerance_exponent: float = 0.2
    """``e`` of ``steps = A rtol^(-e)``: about 1 / (order of the error estimate + 1) (measured)."""
    seconds_per_step: float = 0.0
    """SciPy's methods: the CPU time of one step, its Newton iterations and Python-level evaluations included (measured)."""
    evaluations_per_accepted_step: float = 0.0
    """Compiled pairs: evaluations per accepted step, rejected attempts and dense output included (measured)."""
    decayed_step_scale: float = 0.0
    """Compiled pairs: ``h w = c rtol^f`` once the motion has decayed below ``atol``; this is ``c`` (measured)."""
    decayed_step_exponent: float = 0.0
    """... and this is ``f``."""

    kind: ClassVar[Literal["adaptive"]] = "adaptive"
    adaptive: ClassVar[bool] = True

    def integrate(
        self,
        dynamics: Dynamics,
        params: np.ndarray,
        x0: float,
        v0: float,
        t_end: float,
        t_eval: np.ndarray,
        rtol: float,
        atol: float | np.ndarray,
        max_rhs_evaluations: int,
        cancel: np.ndarray | None = None,
        z0: np.ndarray | None = None,
        kinks_m_per_s: tuple[float, ...] = (),
    ) -> Trajectory:
        """Integrate to ``t_end`` sampled on ``t_eval``; ``EvaluationLimitError`` past the allowance, ``RunCancelledError`` if told.

        A system with memory (auxiliary states from ``z0``) runs through SciPy's own implementation of the method;
        with ``kinks_m_per_s`` (velocities where the acceleration is not smooth) it restarts at each (SciPy's, too).
        """
        args = (dynamics, params, x0, v0, t_end, t_eval, rtol, atol, max_rhs_evaluations, cancel)
        if kinks_m_per_s:
            if dynamics.has_memory:
                raise TypeError("restarts at kinks are for systems without memory")
            return integrate_restarted(self.name, self.scipy_name, *args[:-1], kinks_m_per_s, cancel)
        if self.tableau is not None and not dynamics.has_memory:
            return integrate_embedded(self.name, self.tableau, *args)
        return integrate_scipy(self.name, self.scipy_name, *args, z0=z0)


RK45 = AdaptiveMethod(
    "rk45",
    "RK45",
    5,
    False,
    "Dormand-Prince 5(4)",
    "Dormand-Prince 5(4), the method of MATLAB's ode45: explicit, error-controlled (compiled; steps as SciPy's RK45).",
    real_stability_limit=3.3,
    tableau=DORMAND_PRINCE_54,
    evaluations_per_step=6,
    steps_per_cycle=1.54,
    tolerance_exponent=0.21,
    evaluations_per_accepted_step=7.6,
    decayed_step_scale=2.8,
    decayed_step_exponent=0.125,
)
DOP853 = AdaptiveMethod(
    "dop853",
    "DOP853",
    8,
    False,
    "Dormand-Prince 8(5,3)",
    "Dormand-Prince 8(5,3): explicit, error-controlled, for tight tolerances (compiled; steps as SciPy's DOP853).",
    real_stability_limit=6.0,
    tableau=DORMAND_PRINCE_853,
    evaluations_per_step=12,
    steps_per_cycle=1.14,
    tolerance_exponent=0.124,
    evaluations_per_accepted_step=15.8,
    decayed_step_scale=5.7,
    decayed_step_exponent=0.067,
)
RADAU = AdaptiveMethod(
    "radau",
    "Radau",
    5,
    True,
    "Radau IIA",
    "Radau IIA, implicit, order 5: for stiff, heavily overdamped systems.",
    seconds_per_evaluation=21e-6,
    steps_per_cycle=1.92,
    tolerance_exponent=0.254,
    seconds_per_step=150e-6,
)
BDF = AdaptiveMethod(
    "bdf",
    "BDF",
    5,
    True,
    "BDF",
    "Backward differentiation formulas, implicit, orders 1 to 5: for stiff systems.",
    seconds_per_evaluation=38e-6,
    steps_per_cycle=8.68,
    tolerance_exponent=0.150,
    seconds_per_step=90e-6,
)
LSODA = AdaptiveMethod(
    "lsoda",
    "LSODA",
    12,
    True,
    "LSODA",
    "LSODA: switches between Adams (non-stiff) and BDF (stiff) automatically.",
    seconds_per_evaluation=5e-6,
    steps_per_cycle=23.6,
    tolerance_exponent=0.0715,
    seconds_per_step=11e-6,
)

Method = ButcherTableau | AdaptiveMethod
METHODS: dict[str, Method] = {m.name: m for m in (EULER, SEMI_IMPLICIT_EULER, RK4, RK45, DOP853, RADAU, BDF, LSODA)}
"""Every integrator by name: the source of the API's method names."""


def register(method: Method) -> Method:
    """Add ``method`` to :data:`METHODS` (after the others); its name must be new."""
    if method.name in METHODS:
        raise ValueError(f"an integrator named {method.name!r} is registered already")
    METHODS[method.name] = method
    return method


def unregister(name: str) -> None:
    """Remove an integrator (for tests that register one of their own)."""
    METHODS.pop(name)
