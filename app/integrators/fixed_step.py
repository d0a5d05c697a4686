"""Fixed-step integration of ``x'' = a(t, x, v)`` with any :class:`~app.integrators.tableau.ButcherTableau`.

Compiled loops, each a template specialised per problem (:func:`app.integrators.compiled.specialise`):
one run sampled on an output grid inside the loop, the same for a system with memory (auxiliary states
``z`` stepped with the velocity's weights), and a batch of independent cases (one row of parameters
each) that keeps only their final states and peak speeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numba as nb
import numpy as np
import numpy.typing as npt
from numba import types

from app.integrators.base import Trajectory
from app.integrators.compiled import ACCELERATION, AUXILIARY, Dynamics, FloatArray, specialise
from app.integrators.tableau import ButcherTableau

# A decaying state's magnitude below this is set to zero, every CANCEL_CHECK_STEPS steps: far below any physical length
# or speed (the Planck length is 1e-35 m), and far enough above the subnormal numbers (below 1e-308, whose arithmetic is
# about 30x slower) that a decaying state does not reach them between two checks.
NEGLIGIBLE_STATE = 1e-250


@nb.njit(cache=True, nogil=True, inline="always")
def negligible_to_zero(value: float) -> float:
    """``value``, or 0 where its magnitude is below :data:`NEGLIGIBLE_STATE` (a decayed state, before it turns subnormal)."""
    return 0.0 if abs(value) < NEGLIGIBLE_STATE else value


BATCH_LAST_STEP_REL_TOL = 1e-12  # a final partial step shorter than this fraction of h is rounding, not a step
CANCEL_CHECK_STEPS = 4096  # steps between looks at the cancel flag: about 0.1 ms of rk4, one cache line read


class RunCancelledError(RuntimeError):
    """The run was stopped from outside (its client went away) before it ended."""


def cancel_flag() -> np.ndarray:
    """A flag a compiled loop looks at while it runs: set ``flag[0] = 1`` from another thread to stop it."""
    return np.zeros(1, dtype=np.uint8)


@dataclass(frozen=True)
class StepPlan:
    """A fixed-step schedule over ``[0, t_end]``: ``n_full`` steps of ``h``, then one of ``h_last`` if it is > 0.

    The output keeps every ``stride``-th step and always the last one.
    """

    t_end: float
    h: float
    n_full: int
    h_last: float
    stride: int

    @property
    def n_steps(self) -> int:
        """Steps taken in all."""
        return self.n_full + (1 if self.h_last > 0.0 else 0)

    @property
    def n_samples(self) -> int:
        """Samples kept, 0 and ``t_end`` included."""
        return self.n_steps // self.stride + (1 if self.n_steps % self.stride == 0 else 2)

    @cached_property
    def sample_times(self) -> np.ndarray:
        """Times of the kept samples [s]; the last is exactly ``t_end``."""
        steps = np.arange(self.n_samples - 1, dtype=np.float64) * self.stride
        return np.append(steps * self.h, self.t_end)

    def refined_times(self, refine: int) -> np.ndarray:
        """The kept samples with each interval between them cut into ``refine`` equal parts [s].

        Sample ``k`` of :attr:`sample_times` is sample ``k * refine`` of the result, so a method stepped on
        this plan lines up with a dense method sampled on the finer grid.
        """
        kept = self.sample_times
        if refine == 1:
            return kept
        parts = np.arange(refine, dtype=np.float64) / refine
        inner = kept[:-1, None] + np.diff(kept)[:, None] * parts[None, :]
        return np.append(inner.ravel(), kept[-1])


def count_steps(t_end: float, h: float, whole_rel_tol: float) -> tuple[int, float]:
    """``(n_full, h_last)``: full steps of ``h`` and a final shorter step (0 when ``t_end/h`` is whole)."""
    ratio = t_end / h
    nearest = round(ratio)
    if nearest >= 1 and abs(ratio - nearest) <= whole_rel_tol * ratio:
        return nearest, 0.0
    n_full = math.floor(ratio)
    return n_full, t_end - n_full * h


def plan_steps(t_end: float, h: float, max_points: int, whole_rel_tol: float) -> StepPlan:
    """Schedule fixed steps of ``h`` ending exactly at ``t_end``, keeping at most ``max_points + 1`` samples."""
    n_full, h_last = count_steps(t_end, h, whole_rel_tol)
    n_steps = n_full + (1 if h_last > 0.0 else 0)
    stride = max(1, -(-n_steps // max_points))
    return StepPlan(t_end=t_end, h=h, n_full=n_full, h_last=h_last, stride=stride)


_TABLEAU_TYPES = (types.float64[:, ::1], types.float64[::1], types.float64[::1], types.float64[::1], types.boolean[::1])

LOOP_SIGNATURE = types.Tuple((types.float64, types.float64, types.int64))(
    types.float64[::1],
    types.float64,
    types.float64,
    types.float64,
    types.int64,
    types.float64,
    types.int64,
    types.float64,
    *_TABLEAU_TYPES,
    types.float64[::1],
    types.float64[::1],
    types.uint8[::1],
)


def fixed_step_loop(
    params: FloatArray,
    x0: float,
    v0: float,
    h: float,
    n_full: int,
    h_last: float,
    stride: int,
    blowup: float,
    a: FloatArray,
    b: FloatArray,
    b_pos: FloatArray,
    c: FloatArray,
    evaluated: npt.NDArray[np.bool_],
    out_x: FloatArray,
    out_v: FloatArray,
    cancel: npt.NDArray[np.uint8],
) -> tuple[float, float, int]:
    """Run the tableau; keep every ``stride``-th state in ``out_x``/``out_v``.

    Returns ``(x, v, diverged_at_step)``: 0 when the run ended, -1 when ``cancel[0]`` was set (checked
    every :data:`CANCEL_CHECK_STEPS` steps).
    """
    s = b.size
    stage_v = np.empty(s)
    stage_a = np.zeros(s)
    n_steps = n_full + (1 if h_last > 0.0 else 0)
    x = x0
    v = v0
    out_x[0] = x
    out_v[0] = v
    for n in range(n_steps):
        if n % CANCEL_CHECK_STEPS == 0:
            if cancel[0]:
                return x, v, -1
            x = negligible_to_zero(x)
            v = negligible_to_zero(v)
        t = n * h
        step = h if n < n_full else h_last
        for i in range(s):
            xi = x
            vi = v
            for j in range(i):
                xi += step * a[i, j] * stage_v[j]
                vi += step * a[i, j] * stage_a[j]
            stage_v[i] = vi
            if evaluated[i]:
                stage_a[i] = ACCELERATION(t + c[i] * step, xi, vi, params)
        dx = 0.0
        dv = 0.0
        for i in range(s):
            dx += b_pos[i] * stage_v[i]
            dv += b[i] * stage_a[i]
        x += step * dx
        v += step * dv
        if not (abs(x) <= blowup and abs(v) <= blowup):
            return x, v, n + 1
        if (n + 1) % stride == 0:
            out_x[(n + 1) // stride] = x
            out_v[(n + 1) // stride] = v
    out_x[out_x.size - 1] = x
    out_v[out_v.size - 1] = v
    return x, v, 0


MEMORY_LOOP_SIGNATURE = types.Tuple((types.float64, types.float64, types.int64))(
    types.float64[::1],
    types.float64,
    types.float64,
    types.float64[::1],
    types.float64,
    types.int64,
    types.float64,
    types.int64,
    types.float64,
    *_TABLEAU_TYPES,
    types.float64[::1],
    types.float64[::1],
    types.uint8[::1],
)


def fixed_step_memory_loop(
    params: FloatArray,
    x0: float,
    v0: float,
    z0: FloatArray,
    h: float,
    n_full: int,
    h_last: float,
    stride: int,
    blowup: float,
    a: FloatArray,
    b: FloatArray,
    b_pos: FloatArray,
    c: FloatArray,
    evaluated: npt.NDArray[np.bool_],
    out_x: FloatArray,
    out_v: FloatArray,
    cancel: npt.NDArray[np.uint8],
) -> tuple[float, float, int]:
    """:func:`fixed_step_loop` for ``[x, v, z]``: ``x' = v``, ``v' = a(t, x, v, z)``, ``z' = auxiliary(t, x, v, a, z)``.

    ``x`` takes the position weights, ``v`` and ``z`` the velocity's (so a partitioned tableau stays one).
    Returns ``(x, v, diverged_at_step)`` as :func:`fixed_step_loop` does; ``z0`` is left as it was.
    """
    s = b.size
    m = z0.size
    stage_v = np.empty(s)
    stage_a = np.zeros(s)
    stage_dz = np.zeros((s, m))
    zi = np.empty(m)
    z = z0.copy()
    n_steps = n_full + (1 if h_last > 0.0 else 0)
    x = x0
    v = v0
    out_x[0] = x
    out_v[0] = v
    for n in range(n_steps):
        if n % CANCEL_CHECK_STEPS == 0:
            if cancel[0]:
                return x, v, -1
            x = negligible_to_zero(x)
            v = negligible_to_zero(v)
            for q in range(m):
                z[q] = negligible_to_zero(z[q])
        t = n * h
        step = h if n < n_full else h_last
        for i in range(s):
            xi = x
            vi = v
            for q in range(m):
                zi[q] = z[q]
            for j in range(i):
                xi += step * a[i, j] * stage_v[j]
                vi += step * a[i, j] * stage_a[j]
                for q in range(m):
                    zi[q] += step * a[i, j] * stage_dz[j, q]
            stage_v[i] = vi
            if evaluated[i]:
                stage_a[i] = ACCELERATION(t + c[i] * step, xi, vi, zi, params)
                AUXILIARY(t + c[i] * step, xi, vi, stage_a[i], zi, params, stage_dz[i])
        dx = 0.0
        dv = 0.0
        for i in range(s):
            dx += b_pos[i] * stage_v[i]
            dv += b[i] * stage_a[i]
            for q in range(m):
                z[q] += step * b[i] * stage_dz[i, q]
        x += step * dx
        v += step * dv
        if not (abs(x) <= blowup and abs(v) <= blowup):
            return x, v, n + 1
        if (n + 1) % stride == 0:
            out_x[(n + 1) // stride] = x
            out_v[(n + 1) // stride] = v
    out_x[out_x.size - 1] = x
    out_v[out_v.size - 1] = v
    return x, v, 0


BATCH_SIGNATURE = types.void(
    types.float64[:, ::1],
    types.float64[::1],
    types.float64[::1],
    types.float64,
    types.float64[::1],
    types.float64,
    *_TABLEAU_TYPES,
    types.float64[::1],
    types.float64,
    types.float64[:, ::1],
    types.uint8[::1],
)


def fixed_step_batch(
    params: FloatArray,
    x0: FloatArray,
    v0: FloatArray,
    t_end: float,
    h: FloatArray,
    blowup: float,
    a: FloatArray,
    b: FloatArray,
    b_pos: FloatArray,
    c: FloatArray,
    evaluated: npt.NDArray[np.bool_],
    centre: FloatArray,
    fraction: float,
    out: FloatArray,
    cancel: npt.NDArray[np.uint8],
) -> None:
    """Integrate case ``i`` (parameters ``params[i]``) with steps ``h[i]`` to ``t_end``, watching ``x`` about ``centre[i]``.

    ``out[i] = [x, v, peak |v|, diverged step or 0, settling time, overshoot]``: the time after which
    ``|x - centre| <= fraction * max |x - centre|`` for good (its last crossing, interpolated linearly within the step;
    ``inf`` if still outside at the end), and the largest ``x - centre`` on the side opposite the first excursion.
    """
    s = b.size
    stage_v = np.empty(s)
    stage_a = np.zeros(s)
    for case in range(x0.size):
        if cancel[0]:
            return
        p = params[case]
        step_full = h[case]
        n_full = int(t_end / step_full)
        last = t_end - n_full * step_full
        n_steps = n_full + (1 if last > BATCH_LAST_STEP_REL_TOL * step_full else 0)
        x = x0[case]
        v = v0[case]
        peak = abs(v)
        diverged = 0.0
        middle = centre[case]
        deviation = x - middle
        side = 1.0 if deviation > 0.0 else (-1.0 if deviation < 0.0 else (1.0 if v >= 0.0 else -1.0))
        widest = abs(deviation)
        outside = widest > 0.0
        before = widest - fraction * widest
        settled = 0.0
        swing = 0.0
        for n in range(n_steps):
            if n % CANCEL_CHECK_STEPS == 0:
                x = negligible_to_zero(x)
                v = negligible_to_zero(v)
            t = n * step_full
            step = step_full if n < n_full else last
            for i in range(s):
                xi = x
                vi = v
                for j in range(i):
                    xi += step * a[i, j] * stage_v[j]
                    vi += step * a[i, j] * stage_a[j]
                stage_v[i] = vi
                if evaluated[i]:
                    stage_a[i] = ACCELERATION(t + c[i] * step, xi, vi, p)
            dx = 0.0
            dv = 0.0
            for i in range(s):
                dx += b_pos[i] * stage_v[i]
                dv += b[i] * stage_a[i]
            x += step * dx
            v += step * dv
            peak = max(peak, abs(v))
            if not (abs(x) <= blowup and abs(v) <= blowup):
                diverged = n + 1.0
                break
            deviation = x - middle
            size = abs(deviation)
            widest = max(widest, size)
            margin = size - fraction * widest
            if margin > 0.0:
                outside = True
            elif outside:
                settled = t + step * (before / (before - margin) if before > margin else 1.0)
                outside = False
            before = margin
            swing = max(swing, -side * deviation)
        out[case, 0] = x
        out[case, 1] = v
        out[case, 2] = peak
        out[case, 3] = diverged
        out[case, 4] = np.inf if outside else settled
        out[case, 5] = swing


def integrate_fixed(
    tableau: ButcherTableau,
    dynamics: Dynamics,
    params: np.ndarray,
    x0: float,
    v0: float,
    plan: StepPlan,
    blowup: float,
    cancel: np.ndarray | None = None,
    z0: np.ndarray | None = None,
) -> Trajectory:
    """Integrate with a fixed-step tableau on ``plan``; |x| or |v| above ``blowup`` counts as divergence.

    A system with memory starts its auxiliary states at ``z0``. Raises :class:`RunCancelledError` if
    ``cancel`` (see :func:`cancel_flag`) is set while it runs.
    """
    out_x = np.full(plan.n_samples, np.nan)
    out_v = np.full(plan.n_samples, np.nan)
    start: tuple[object, ...] = (x0, v0)
    if dynamics.has_memory:
        if z0 is None:
            raise TypeError(f"{dynamics.key} has auxiliary states: give their initial values z0")
        kernel = specialise(fixed_step_memory_loop, MEMORY_LOOP_SIGNATURE, dynamics)
        start = (x0, v0, np.ascontiguousarray(z0, dtype=np.float64))
    else:
        kernel = specialise(fixed_step_loop, LOOP_SIGNATURE, dynamics)
    x, v, diverged = kernel(
        np.ascontiguousarray(params, dtype=np.float64),
        *start,
        plan.h,
        plan.n_full,
        plan.h_last,
        plan.stride,
        blowup,
        *tableau.arrays,
        out_x,
        out_v,
        cancel_flag() if cancel is None else cancel,
    )
    if diverged < 0:
        raise RunCancelledError(tableau.name)
    steps = diverged or plan.n_steps
    trajectory = Trajectory(
        method=tableau.name,
        x=out_x,
        v=out_v,
        final_t=plan.t_end,
        final_x=x,
        final_v=v,
        steps=steps,
        rhs_evaluations=steps * tableau.evaluations_per_step,
    )
    if diverged:
        trajectory.final_x = trajectory.final_v = None
        trajectory.diverged_at_step = diverged
        trajectory.diverged_at_t = min(diverged * plan.h, plan.t_end)
    return trajectory


@dataclass(frozen=True)
class BatchFinal:
    """Final states [m, m/s] and peak speeds [m/s] of many independent cases run side by side; NaN where a case diverged."""

    x: np.ndarray
    v: np.ndarray
    peak_speed: np.ndarray
    settling_time: np.ndarray
    """When ``|x - centre|`` stayed within ``fraction`` of its largest [s]; inf: not within the run (NaN: diverged)."""
    overshoot: np.ndarray
    """The largest swing past ``centre`` opposite the first excursion [m] (sampled at the steps)."""


def integrate_fixed_batch(
    tableau: ButcherTableau,
    dynamics: Dynamics,
    params: np.ndarray,
    x0: np.ndarray,
    v0: np.ndarray,
    t_end: float,
    h: np.ndarray,
    blowup: float,
    cancel: np.ndarray | None = None,
    centre: np.ndarray | None = None,
    fraction: float = 0.02,
) -> BatchFinal:
    """Integrate each row of ``params`` from ``(x0[i], v0[i])`` with its own step ``h[i]`` to ``t_end``, in one compiled call,
    watching each ``x`` about ``centre[i]`` (default 0) for its settling time and overshoot.

    Raises :class:`RunCancelledError` if ``cancel`` is set while it runs.
    """
    flag = cancel_flag() if cancel is None else cancel
    out = np.zeros((len(x0), 6))
    middle = np.zeros(len(x0)) if centre is None else np.ascontiguousarray(centre, dtype=np.float64)
    kernel = specialise(fixed_step_batch, BATCH_SIGNATURE, dynamics)
    kernel(
        np.ascontiguousarray(params, dtype=np.float64),
        np.ascontiguousarray(x0, dtype=np.float64),
        np.ascontiguousarray(v0, dtype=np.float64),
        t_end,
        np.ascontiguousarray(h, dtype=np.float64),
        blowup,
        *tableau.arrays,
        middle,
        float(fraction),
        out,
        flag,
    )
    if flag[0]:
        raise RunCancelledError("batch")
    diverged = out[:, 3] > 0
    kept = [np.where(diverged, np.nan, out[:, k]) for k in (0, 1, 4, 5)]
    return BatchFinal(kept[0], kept[1], out[:, 2], kept[2], kept[3])
