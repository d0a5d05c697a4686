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
from app.integrators.scipy_methods import integrate_scipy
from app.integrators.tableau import EULER, RK4, SEMI_IMPLICIT_EULER, ButcherTableau

COMPILED_RELATIVE_COST = 0.005  # a compiled evaluation (~15 ns) against SciPy's Python-level one (~7 us), with margin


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
    relative_cost: float = 1.0
    """Time per right-hand-side evaluation, linear algebra included, relative to SciPy's RK45 (measured)."""
    tableau: EmbeddedTableau | None = None
    """For the explicit pairs, the tableau of the compiled loop that reproduces SciPy's; None runs SciPy itself."""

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
    ) -> Trajectory:
        """Integrate to ``t_end`` sampled on ``t_eval``; ``EvaluationLimitError`` past the allowance, ``RunCancelledError`` if told."""
        args = (dynamics, params, x0, v0, t_end, t_eval, rtol, atol, max_rhs_evaluations, cancel)
        if self.tableau is not None:
            return integrate_embedded(self.name, self.tableau, *args)
        return integrate_scipy(self.name, self.scipy_name, *args)


RK45 = AdaptiveMethod(
    "rk45",
    "RK45",
    5,
    False,
    "Dormand-Prince 5(4)",
    "Dormand-Prince 5(4), the method of MATLAB's ode45: explicit, error-controlled (compiled; steps as SciPy's RK45).",
    real_stability_limit=3.3,
    relative_cost=COMPILED_RELATIVE_COST,
    tableau=DORMAND_PRINCE_54,
    evaluations_per_step=6,
)
DOP853 = AdaptiveMethod(
    "dop853",
    "DOP853",
    8,
    False,
    "Dormand-Prince 8(5,3)",
    "Dormand-Prince 8(5,3): explicit, error-controlled, for tight tolerances (compiled; steps as SciPy's DOP853).",
    real_stability_limit=6.0,
    relative_cost=COMPILED_RELATIVE_COST,
    tableau=DORMAND_PRINCE_853,
    evaluations_per_step=12,
)
RADAU = AdaptiveMethod(
    "radau", "Radau", 5, True, "Radau IIA", "Radau IIA, implicit, order 5: for stiff, heavily overdamped systems.", relative_cost=3.0
)
BDF = AdaptiveMethod(
    "bdf", "BDF", 5, True, "BDF", "Backward differentiation formulas, implicit, orders 1 to 5: for stiff systems.", relative_cost=6.0
)
LSODA = AdaptiveMethod(
    "lsoda", "LSODA", 12, True, "LSODA", "LSODA: switches between Adams (non-stiff) and BDF (stiff) automatically.", relative_cost=1.2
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
