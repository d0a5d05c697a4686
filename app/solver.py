"""The integrators' face: what the simulation layer uses to solve ``x'' = a(t, x, v)``.

The state is ``y = [x, v]`` (metres, metres per second; seconds for ``t``). A problem arrives as
:class:`Dynamics` (a key and a compilable acceleration ``a(t, x, v, params)``) with a ``float64``
parameter array; nothing here knows of springs, fluids or HTTP.

* :data:`METHODS` names every integrator: fixed-step tableaus (``euler``, ``semi_implicit_euler``,
  ``rk4``), compiled Dormand-Prince pairs that take SciPy's steps (``rk45``, ``dop853``) and SciPy's
  implicit methods (``radau``, ``bdf``, ``lsoda``).
* :func:`integrate_fixed` and :func:`integrate_fixed_batch` run a tableau on a :class:`StepPlan`;
  :meth:`AdaptiveMethod.integrate` runs an error-controlled method within an evaluation allowance.
* :func:`is_stable` and :func:`largest_stable_step` decide a step's linear stability exactly;
  :func:`is_stable_linear` judges a linear system with auxiliary states (:func:`linear_jacobian`).
"""

from app.integrators.base import EvaluationLimitError, Trajectory
from app.integrators.compiled import ACCELERATION_SIGNATURE, Dynamics, compiled_kernels
from app.integrators.fixed_step import (
    BatchFinal,
    RunCancelledError,
    StepPlan,
    cancel_flag,
    count_steps,
    integrate_fixed,
    integrate_fixed_batch,
    plan_steps,
)
from app.integrators.methods import BDF, DOP853, LSODA, METHODS, RADAU, RK45, AdaptiveMethod, Method
from app.integrators.scipy_methods import integrate_restarted
from app.integrators.stability import is_stable, is_stable_linear, largest_stable_step, linear_jacobian, linear_step_matrix, step_matrix
from app.integrators.tableau import EULER, RK4, SEMI_IMPLICIT_EULER, ButcherTableau

__all__ = [
    "ACCELERATION_SIGNATURE",
    "BDF",
    "DOP853",
    "EULER",
    "LSODA",
    "METHODS",
    "RADAU",
    "RK4",
    "RK45",
    "SEMI_IMPLICIT_EULER",
    "AdaptiveMethod",
    "BatchFinal",
    "ButcherTableau",
    "Dynamics",
    "EvaluationLimitError",
    "Method",
    "RunCancelledError",
    "StepPlan",
    "Trajectory",
    "cancel_flag",
    "compiled_kernels",
    "count_steps",
    "integrate_fixed",
    "integrate_fixed_batch",
    "integrate_restarted",
    "is_stable",
    "is_stable_linear",
    "largest_stable_step",
    "linear_jacobian",
    "linear_step_matrix",
    "plan_steps",
    "step_matrix",
]
