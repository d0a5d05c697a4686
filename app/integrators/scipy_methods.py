"""SciPy's methods on ``y = [x, v]`` (or ``[x, v, z]`` for a system with memory), bounded in evaluations.

Radau IIA, BDF and LSODA always run here; the explicit pairs (RK45, DOP853) run here for systems with
memory, whose auxiliary states the compiled pairs do not carry.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from app.integrators.base import EvaluationLimitError, Trajectory
from app.integrators.compiled import Dynamics
from app.integrators.fixed_step import RunCancelledError, cancel_flag


class CountedRhs:
    """``f(t, y)`` for SciPy from a compiled problem, counting evaluations against an allowance and watching ``cancel``.

    ``y = [x, v]``, or ``[x, v, z_1 .. z_m]`` with ``auxiliary_states = m`` for a system with memory.
    """

    def __init__(
        self,
        name: str,
        dynamics: Dynamics,
        params: np.ndarray,
        max_rhs_evaluations: int,
        cancel: np.ndarray | None,
        auxiliary_states: int | None = None,
    ) -> None:
        self.name, self.limit, self.count = name, max_rhs_evaluations, 0
        self.acceleration = dynamics.compiled
        self.auxiliary = dynamics.compiled_auxiliary if dynamics.has_memory else None
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.flag = cancel_flag() if cancel is None else cancel
        self.auxiliary_states = auxiliary_states or 0

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        self.count += 1
        if self.count > self.limit:
            raise EvaluationLimitError(self.name, self.limit)
        if self.flag[0]:
            raise RunCancelledError(self.name)
        if self.auxiliary is None:
            return np.array([y[1], self.acceleration(t, y[0], y[1], self.params)])
        z = np.ascontiguousarray(y[2:])
        out = np.empty(self.auxiliary_states + 2)
        out[0] = y[1]
        out[1] = self.acceleration(t, y[0], y[1], z, self.params)
        dz = np.empty(self.auxiliary_states)
        self.auxiliary(t, y[0], y[1], out[1], z, self.params, dz)
        out[2:] = dz
        return out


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
    rhs = CountedRhs(name, dynamics, params, max_rhs_evaluations, cancel, None if z0 is None else len(z0))
    y0 = [x0, v0]
    tolerance: float | np.ndarray = atol
    if dynamics.has_memory:
        if z0 is None:
            raise TypeError(f"{dynamics.key} has auxiliary states: give their initial values z0")
        y0 = [x0, v0, *np.asarray(z0, dtype=np.float64)]
        pair = np.broadcast_to(np.asarray(atol, dtype=np.float64), (2,))
        tolerance = np.concatenate([pair, np.full(len(z0), pair[1])])

    sol = solve_ivp(rhs, (0.0, t_end), y0, method=scipy_name, rtol=rtol, atol=tolerance, dense_output=True)
    if not sol.success:
        return _failed(name, t_eval, t_end, len(sol.t) - 1, rhs.count, sol)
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
        rhs_evaluations=rhs.count,
    )


def _failed(name: str, t_eval: np.ndarray, t_end: float, steps: int, evaluations: int, sol: Any) -> Trajectory:
    """The trajectory of a SciPy run that gave up: no values, and the method's own words for why."""
    return Trajectory(
        method=name,
        x=np.full(t_eval.size, np.nan),
        v=np.full(t_eval.size, np.nan),
        final_t=t_end,
        final_x=None,
        final_v=None,
        steps=steps,
        rhs_evaluations=evaluations,
        diverged_at_step=steps + 1,
        diverged_at_t=float(sol.t[-1]),
        failure=str(sol.message),
    )


def _crossing(kink: float, direction: float) -> Callable[[float, np.ndarray], float]:
    """A terminal event of SciPy's: ``v - kink`` changes sign (only in ``direction`` if not 0)."""

    def event(t: float, y: np.ndarray) -> float:  # noqa: ARG001
        return float(y[1] - kink)

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = direction  # type: ignore[attr-defined]
    return event


def _kink_events(kinks: list[float], v: float, a: float) -> tuple[list[Callable[[float, np.ndarray], float]], list[float]]:
    """Events for every kink; one the state starts on is watched only for the crossing back (none if ``a = 0`` holds it)."""
    events, watched = [], []
    for kink in kinks:
        direction = 0.0
        if v == kink:
            direction = -float(np.sign(a))
            if direction == 0.0:
                continue
        events.append(_crossing(kink, direction))
        watched.append(kink)
    return events, watched


MAX_RESTARTS = 100_000  # a bound on the segments of one restarted run (two per kink per period: far more than any allowed run)
RESTART_MIN_GAP_S = 1e-13  # two restarts closer than this (relative to t_end) mean the kink holds the state: stop watching it


def integrate_restarted(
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
    kinks_m_per_s: tuple[float, ...],
    cancel: np.ndarray | None = None,
) -> Trajectory:
    """:func:`integrate_scipy` restarted wherever ``v`` crosses one of ``kinks_m_per_s``, so no step straddles a kink.

    Where the right-hand side is not smooth in ``v`` (``|v| v`` at 0, a switch of formula at a speed) an
    error-controlled step across the kink carries an error its estimate does not see; stopping exactly there
    (SciPy's event location) and starting afresh keeps every step inside a smooth piece (E. Hairer, S. P.
    Norsett and G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer 1993, section II.6).
    ``kinks_m_per_s`` are signed velocities; the samples on ``t_eval`` come from each segment's dense output.
    """
    rhs = CountedRhs(name, dynamics, params, max_rhs_evaluations, cancel)
    acceleration, p = rhs.acceleration, rhs.params
    x = np.full(t_eval.size, np.nan)
    v = np.full(t_eval.size, np.nan)
    t0, y0 = 0.0, np.array([x0, v0], dtype=np.float64)
    steps = 0
    ignored: set[float] = set()
    for _ in range(MAX_RESTARTS):
        start_rate = float(acceleration(t0, y0[0], y0[1], p))
        events, watched = _kink_events([k for k in kinks_m_per_s if k not in ignored], float(y0[1]), start_rate)
        sol = solve_ivp(rhs, (t0, t_end), y0, method=scipy_name, rtol=rtol, atol=atol, dense_output=True, events=events or None)
        if sol.status == -1:
            return _failed(name, t_eval, t_end, steps + len(sol.t) - 1, rhs.count, sol)
        steps += len(sol.t) - 1
        t1 = float(sol.t[-1])
        inside = (t_eval >= t0) & (t_eval <= t1)
        if np.any(inside):
            samples = sol.sol(t_eval[inside])
            x[inside], v[inside] = samples[0], samples[1]
        y1 = sol.y[:, -1].copy()
        if sol.status == 0 or t1 >= t_end:
            x[t_eval == t_end], v[t_eval == t_end] = y1[0], y1[1]
            return Trajectory(name, x, v, t_end, float(y1[0]), float(y1[1]), steps, rhs.count)
        hit = [kink for kink, times in zip(watched, sol.t_events or [], strict=True) if len(times)]
        if t1 - t0 < RESTART_MIN_GAP_S * t_end:
            ignored.update(hit)
        for kink in hit:
            y1[1] = kink  # the event's root, exactly
        t0, y0 = t1, y1
    raise EvaluationLimitError(name, max_rhs_evaluations)
