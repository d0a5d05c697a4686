"""SciPy's methods on ``y = [x, v]`` (or ``[x, v, z]`` for a system with memory), bounded in evaluations.

Radau IIA, BDF and LSODA always run here; the explicit pairs (RK45, DOP853) run here for systems with
memory, whose auxiliary states the compiled pairs do not carry.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from app.integrators.base import EvaluationLimitError, Trajectory
from app.integrators.compiled import Dynamics
from app.integrators.fixed_step import RunCancelledError, cancel_flag


def integrate_scipy(
    name: str,
    scipy_name: str,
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
) -> Trajectory:
    """Integrate with :func:`scipy.integrate.solve_ivp` (``f(t, y) = [v, a(t, x, v)]``); ``t_eval`` from its dense output.

    A system with memory integrates ``[x, v, z]`` from ``[x0, v0, z0]`` (``z`` at the velocity's
    absolute tolerance). Raises :class:`EvaluationLimitError` once ``max_rhs_evaluations`` is passed; a
    failure of the method itself (e.g. LSODA on an extremely stiff system) is reported in the trajectory,
    not raised. Raises :class:`RunCancelledError` if ``cancel`` is set while it runs.
    """
    acceleration = dynamics.compiled
    p = np.ascontiguousarray(params, dtype=np.float64)
    flag = cancel_flag() if cancel is None else cancel
    count = 0

    def check() -> None:
        nonlocal count
        count += 1
        if count > max_rhs_evaluations:
            raise EvaluationLimitError(name, max_rhs_evaluations)
        if flag[0]:
            raise RunCancelledError(name)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        check()
        return np.array([y[1], acceleration(t, y[0], y[1], p)])

    y0 = [x0, v0]
    tolerance: float | np.ndarray = atol
    if dynamics.has_memory:
        if z0 is None:
            raise TypeError(f"{dynamics.key} has auxiliary states: give their initial values z0")
        auxiliary = dynamics.compiled_auxiliary
        m = len(z0)

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            check()
            z = np.ascontiguousarray(y[2:])
            out = np.empty(m + 2)
            out[0] = y[1]
            out[1] = acceleration(t, y[0], y[1], z, p)
            dz = np.empty(m)
            auxiliary(t, y[0], y[1], out[1], z, p, dz)
            out[2:] = dz
            return out

        y0 = [x0, v0, *np.asarray(z0, dtype=np.float64)]
        pair = np.broadcast_to(np.asarray(atol, dtype=np.float64), (2,))
        tolerance = np.concatenate([pair, np.full(m, pair[1])])

    sol = solve_ivp(rhs, (0.0, t_end), y0, method=scipy_name, rtol=rtol, atol=tolerance, dense_output=True)
    if not sol.success:
        return Trajectory(
            method=name,
            x=np.full(t_eval.size, np.nan),
            v=np.full(t_eval.size, np.nan),
            final_t=t_end,
            final_x=None,
            final_v=None,
            steps=len(sol.t) - 1,
            rhs_evaluations=count,
            diverged_at_step=len(sol.t),
            diverged_at_t=float(sol.t[-1]),
            failure=str(sol.message),
        )
    samples = sol.sol(t_eval)
    if t_eval[-1] == t_end:
        samples[:, -1] = sol.y[:, -1]
    return Trajectory(
        method=name,
        x=np.ascontiguousarray(samples[0]),
        v=np.ascontiguousarray(samples[1]),
        final_t=t_end,
        final_x=float(sol.y[0, -1]),
        final_v=float(sol.y[1, -1]),
        steps=len(sol.t) - 1,
        rhs_evaluations=count,
    )
