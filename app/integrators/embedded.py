"""Compiled error-controlled Runge-Kutta pairs that reproduce SciPy's ``RK45`` and ``DOP853`` step for step.

The state is ``y = [x, v]`` of ``x'' = a(t, x, v)``, so ``f(t, y) = [v, a(t, x, v)]``. The
algorithm is SciPy's (``scipy/integrate/_ivp/rk.py`` and ``common.py``), written as one
compiled loop driven by an :class:`EmbeddedTableau`:

1. The first step is Hairer, Norsett and Wanner's empirical choice (``select_initial_step``).
2. A step ``h`` computes the stages ``K`` and the propagated solution ``y_new``; the error
   estimate is ``h E.K`` (RK45) or DOP853's blend of a 5th- and a 3rd-order estimate, scaled by
   ``atol + max(|y|, |y_new|) rtol`` and measured in the RMS norm.
3. An error norm below 1 accepts the step and grows ``h`` by ``min(10, 0.9 err^(-1/(q+1)))``
   (not above 1 right after a rejection); otherwise ``h`` shrinks by ``max(0.2, 0.9 err^(-1/(q+1)))``.
4. Output times inside an accepted step are interpolated with the method's dense output
   (RK45's quartic; DOP853's 7th-degree polynomial, which costs three extra stages a step).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt
from numba import types

from app.integrators import dop853_coefficients
from app.integrators.base import EvaluationLimitError, Trajectory
from app.integrators.compiled import ACCELERATION, Dynamics, FloatArray, specialise
from app.integrators.fixed_step import RunCancelledError, cancel_flag

SAFETY = 0.9  # SciPy's safety factor on the optimal step
MIN_FACTOR = 0.2  # SciPy's smallest allowed decrease of a step
MAX_FACTOR = 10.0  # SciPy's largest allowed increase of a step
N_STATE = 2  # y = [x, v]

STATUS_DONE = 0
STATUS_EVALUATION_LIMIT = 1
STATUS_STEP_TOO_SMALL = 2
STATUS_NOT_FINITE = 3
STATUS_CANCELLED = 4
CANCEL_CHECK_STEPS = 256  # accepted steps between looks at the cancel flag (a DOP853 step is about 0.5 us)
DENSE_QUARTIC = 0  # RK45: y = y_old + h Q p(x), Q = K^T P
DENSE_DOP853 = 1  # DOP853: extra stages and the F-polynomial in x and 1 - x


@dataclass(frozen=True)
class EmbeddedTableau:
    """An explicit Runge-Kutta pair with error estimate and dense output, as arrays.

    ``a`` is ``n_stages x n_stages`` (strictly lower), ``b`` and ``c`` have ``n_stages`` entries;
    ``e`` (RK45) has ``n_stages + 1`` (the last multiplies ``f(t + h, y_new)``), or ``e5``/``e3``
    (DOP853). ``dense`` is ``P`` (``(n_stages + 1) x 4``) or DOP853's ``D`` with its extra stages.
    """

    name: str
    order: int
    error_estimator_order: int
    c: np.ndarray
    a: np.ndarray
    b: np.ndarray
    e: np.ndarray
    e3: np.ndarray
    dense_kind: int
    dense: np.ndarray
    a_extra: np.ndarray
    c_extra: np.ndarray

    def __post_init__(self) -> None:
        s = len(self.c)
        if self.a.shape != (s, s) or self.b.shape != (s,) or np.any(np.triu(self.a) != 0):
            raise ValueError(f"{self.name}: a must be a strictly lower n_stages x n_stages matrix and b have n_stages entries")
        if not np.allclose(self.a.sum(axis=1), self.c, rtol=0, atol=1e-14):
            raise ValueError(f"{self.name}: the rows of a must sum to c")
        if abs(self.b.sum() - 1.0) > 1e-14:
            raise ValueError(f"{self.name}: the weights b must sum to 1")
        if abs(self.b @ self.c - 0.5) > 1e-14 or abs(self.b @ self.c**2 - 1.0 / 3.0) > 1e-14:
            raise ValueError(f"{self.name}: b fails the order-2 or order-3 condition")
        if self.e.shape != (s + 1,) or abs(self.e.sum()) > 1e-14:
            raise ValueError(f"{self.name}: the error weights must have n_stages + 1 entries summing to 0")

    @property
    def n_stages(self) -> int:
        """Stages per attempted step (not counting the evaluation at the new point)."""
        return len(self.c)

    @cached_property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """Contiguous arrays for the compiled loop."""
        return tuple(
            np.ascontiguousarray(x, dtype=np.float64)
            for x in (self.c, self.a, self.b, self.e, self.e3, self.dense, self.a_extra, self.c_extra)
        )


def _f(*values: str | int) -> np.ndarray:
    from fractions import Fraction

    return np.array([float(Fraction(v)) for v in values])


DORMAND_PRINCE_54 = EmbeddedTableau(
    name="rk45",
    order=5,
    error_estimator_order=4,
    c=_f(0, "1/5", "3/10", "4/5", "8/9", 1),
    a=np.array(
        [
            _f(0, 0, 0, 0, 0, 0),
            _f("1/5", 0, 0, 0, 0, 0),
            _f("3/40", "9/40", 0, 0, 0, 0),
            _f("44/45", "-56/15", "32/9", 0, 0, 0),
            _f("19372/6561", "-25360/2187", "64448/6561", "-212/729", 0, 0),
            _f("9017/3168", "-355/33", "46732/5247", "49/176", "-5103/18656", 0),
        ]
    ),
    b=_f("35/384", 0, "500/1113", "125/192", "-2187/6784", "11/84"),
    e=_f("-71/57600", 0, "71/16695", "-71/1920", "17253/339200", "-22/525", "1/40"),
    e3=np.zeros(7),
    dense_kind=DENSE_QUARTIC,
    dense=np.array(
        [  # Shampine's quartic with the optimal c_6
            _f(1, "-8048581381/2820520608", "8663915743/2820520608", "-12715105075/11282082432"),
            _f(0, 0, 0, 0),
            _f(0, "131558114200/32700410799", "-68118460800/10900136933", "87487479700/32700410799"),
            _f(0, "-1754552775/470086768", "14199869525/1410260304", "-10690763975/1880347072"),
            _f(0, "127303824393/49829197408", "-318862633887/49829197408", "701980252875/199316789632"),
            _f(0, "-282668133/205662961", "2019193451/616988883", "-1453857185/822651844"),
            _f(0, "40617522/29380423", "-110615467/29380423", "69997945/29380423"),
        ]
    ),
    a_extra=np.zeros((0, 7)),
    c_extra=np.zeros(0),
)

_N = dop853_coefficients.N_STAGES
DORMAND_PRINCE_853 = EmbeddedTableau(
    # Hairer's DOP853 coefficients (app/integrators/dop853_coefficients.py).
    name="dop853",
    order=8,
    error_estimator_order=7,
    c=dop853_coefficients.C[:_N],
    a=dop853_coefficients.A[:_N, :_N],
    b=dop853_coefficients.B,
    e=dop853_coefficients.E5,
    e3=dop853_coefficients.E3,
    dense_kind=DENSE_DOP853,
    dense=dop853_coefficients.D,
    a_extra=dop853_coefficients.A[_N + 1 :],
    c_extra=dop853_coefficients.C[_N + 1 :],
)


LOOP_SIGNATURE = types.Tuple((types.float64, types.float64, types.int64, types.int64, types.int64, types.int64))(
    types.float64[::1],
    types.float64,
    types.float64,
    types.float64,
    types.float64[::1],
    types.float64,
    types.float64,
    types.float64,
    types.int64,
    types.int64,
    types.int64,
    types.float64[::1],
    types.float64[:, ::1],
    types.float64[::1],
    types.float64[::1],
    types.float64[::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[::1],
    types.float64[::1],
    types.float64[::1],
    types.uint8[::1],
)


def embedded_rk_loop(
    params: FloatArray,
    x0: float,
    v0: float,
    t_bound: float,
    t_eval: FloatArray,
    rtol: float,
    atol_x: float,
    atol_v: float,
    error_estimator_order: int,
    dense_kind: int,
    max_evaluations: int,
    c: FloatArray,
    a: FloatArray,
    b: FloatArray,
    e: FloatArray,
    e3: FloatArray,
    dense: FloatArray,
    a_extra: FloatArray,
    c_extra: FloatArray,
    out_x: FloatArray,
    out_v: FloatArray,
    cancel: npt.NDArray[np.uint8],
) -> tuple[float, float, int, int, int, int]:
    """SciPy's adaptive RK loop for ``y = [x, v]`` (a template: see :func:`integrate_embedded`).

    Returns ``(x, v, accepted, rejected, evaluations, status)``.
    """
    n_stages = c.size
    n_extra = c_extra.size
    k = np.zeros((n_stages + 1 + n_extra, 2))
    atol = np.array([atol_x, atol_v])
    y = np.array([x0, v0])
    y_new = np.empty(2)
    f = np.empty(2)
    t = 0.0
    exponent = -1.0 / (error_estimator_order + 1)
    # f(t0, y0) and the initial step (common.select_initial_step)
    k[0, 0] = y[1]
    k[0, 1] = ACCELERATION(t, y[0], y[1], params)
    f[0], f[1] = k[0, 0], k[0, 1]
    evaluations = 1
    d0 = 0.0
    d1 = 0.0
    for i in range(2):
        scale_i = atol[i] + abs(y[i]) * rtol
        d0 += (y[i] / scale_i) ** 2
        d1 += (f[i] / scale_i) ** 2
    d0 = np.sqrt(d0) / np.sqrt(2.0)
    d1 = np.sqrt(d1) / np.sqrt(2.0)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, t_bound)
    k[1, 0] = y[1] + h0 * f[1]
    k[1, 1] = ACCELERATION(h0, y[0] + h0 * f[0], y[1] + h0 * f[1], params)
    evaluations += 1
    d2 = 0.0
    for i in range(2):
        d2 += ((k[1, i] - f[i]) / (atol[i] + abs(y[i]) * rtol)) ** 2
    d2 = np.sqrt(d2) / np.sqrt(2.0) / h0
    h1 = max(1e-6, h0 * 1e-3) if d1 <= 1e-15 and d2 <= 1e-15 else (0.01 / max(d1, d2)) ** (1.0 / (error_estimator_order + 1))
    h_abs = min(100.0 * h0, h1, t_bound)
    accepted = 0
    rejected = 0
    i_eval = 0
    n_eval = t_eval.size
    while t < t_bound:
        if accepted % CANCEL_CHECK_STEPS == 0 and cancel[0]:
            return y[0], y[1], accepted, rejected, evaluations, STATUS_CANCELLED
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        step_rejected = False
        while True:
            if h_abs < min_step:
                return y[0], y[1], accepted, rejected, evaluations, STATUS_STEP_TOO_SMALL
            if evaluations + n_stages > max_evaluations:
                return y[0], y[1], accepted, rejected, evaluations, STATUS_EVALUATION_LIMIT
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            # rk_step: K[0] = f; K[s] = f(t + c_s h, y + h sum_j a_sj K[j]); y_new = y + h sum_j b_j K[j]
            k[0, 0], k[0, 1] = f[0], f[1]
            for s in range(1, n_stages):
                dy0 = 0.0
                dy1 = 0.0
                for j in range(s):
                    dy0 += k[j, 0] * a[s, j]
                    dy1 += k[j, 1] * a[s, j]
                k[s, 0] = y[1] + dy1 * h
                k[s, 1] = ACCELERATION(t + c[s] * h, y[0] + dy0 * h, y[1] + dy1 * h, params)
            for i in range(2):
                acc = 0.0
                for j in range(n_stages):
                    acc += k[j, i] * b[j]
                y_new[i] = y[i] + h * acc
            k[n_stages, 0] = y_new[1]
            k[n_stages, 1] = ACCELERATION(t + h, y_new[0], y_new[1], params)
            evaluations += n_stages
            if not (np.isfinite(y_new[0]) and np.isfinite(y_new[1])):
                return y[0], y[1], accepted, rejected, evaluations, STATUS_NOT_FINITE
            err5 = 0.0
            err3 = 0.0
            for i in range(2):
                scale_i = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                e5_i = 0.0
                e3_i = 0.0
                for j in range(n_stages + 1):
                    e5_i += k[j, i] * e[j]
                    e3_i += k[j, i] * e3[j]
                if dense_kind == DENSE_QUARTIC:
                    e5_i *= h
                err5 += (e5_i / scale_i) ** 2
                err3 += (e3_i / scale_i) ** 2
            if dense_kind == DENSE_QUARTIC:
                error_norm = np.sqrt(err5) / np.sqrt(2.0)
            elif err5 + 0.01 * err3 == 0.0:  # SciPy's zero test, also when 0.01 * err3 underflows
                error_norm = 0.0
            else:
                error_norm = abs(h) * err5 / np.sqrt((err5 + 0.01 * err3) * 2.0)
            if error_norm < 1.0:
                factor = MAX_FACTOR if error_norm == 0.0 else min(MAX_FACTOR, SAFETY * error_norm**exponent)
                if step_rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * error_norm**exponent)
            step_rejected = True
            rejected += 1
        accepted += 1
        # dense output for the output times in (t, t_new]
        if i_eval < n_eval and t_eval[i_eval] <= t_new:
            if dense_kind == DENSE_DOP853:
                for s in range(n_extra):
                    dy0 = 0.0
                    dy1 = 0.0
                    for j in range(n_stages + 1 + s):
                        dy0 += k[j, 0] * a_extra[s, j]
                        dy1 += k[j, 1] * a_extra[s, j]
                    k[n_stages + 1 + s, 0] = y[1] + dy1 * h
                    k[n_stages + 1 + s, 1] = ACCELERATION(t + c_extra[s] * h, y[0] + dy0 * h, y[1] + dy1 * h, params)
                evaluations += n_extra
            while i_eval < n_eval and t_eval[i_eval] <= t_new:
                xs = (t_eval[i_eval] - t) / h
                for i in range(2):
                    if dense_kind == DENSE_QUARTIC:
                        value = 0.0
                        power = 1.0
                        for m in range(dense.shape[1]):
                            q = 0.0
                            for j in range(n_stages + 1):
                                q += k[j, i] * dense[j, m]
                            power *= xs
                            value += q * power
                        result = h * value + y[i]
                    else:
                        delta = y_new[i] - y[i]
                        poly = np.empty(7)
                        poly[0] = delta
                        poly[1] = h * k[0, i] - delta
                        poly[2] = 2.0 * delta - h * (k[n_stages, i] + k[0, i])
                        for m in range(4):
                            q = 0.0
                            for j in range(n_stages + 1 + n_extra):
                                q += dense[m, j] * k[j, i]
                            poly[3 + m] = h * q
                        value = 0.0
                        for m in range(7):
                            value += poly[6 - m]
                            value *= xs if m % 2 == 0 else 1.0 - xs
                        result = value + y[i]
                    if i == 0:
                        out_x[i_eval] = result
                    else:
                        out_v[i_eval] = result
                i_eval += 1
        t = t_new
        y[0], y[1] = y_new[0], y_new[1]
        f[0], f[1] = k[n_stages, 0], k[n_stages, 1]
    return y[0], y[1], accepted, rejected, evaluations, STATUS_DONE


def integrate_embedded(
    name: str,
    tableau: EmbeddedTableau,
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
    """Integrate to ``t_end`` with the compiled pair; ``t_eval`` sampled through its dense output.

    Raises :class:`EvaluationLimitError` once ``max_rhs_evaluations`` would be passed, and
    :class:`RunCancelledError` if ``cancel`` is set while it runs.
    """
    atol_x, atol_v = np.broadcast_to(np.asarray(atol, dtype=np.float64), (2,))
    t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
    out_x = np.full(t_eval.size, np.nan)
    out_v = np.full(t_eval.size, np.nan)
    kernel = specialise(embedded_rk_loop, LOOP_SIGNATURE, dynamics)
    x, v, accepted, rejected, evaluations, status = kernel(
        np.ascontiguousarray(params, dtype=np.float64),
        x0,
        v0,
        t_end,
        t_eval,
        rtol,
        float(atol_x),
        float(atol_v),
        tableau.error_estimator_order,
        tableau.dense_kind,
        max_rhs_evaluations,
        *tableau.arrays,
        out_x,
        out_v,
        cancel_flag() if cancel is None else cancel,
    )
    if status == STATUS_CANCELLED:
        raise RunCancelledError(name)
    if status == STATUS_EVALUATION_LIMIT:
        raise EvaluationLimitError(name, max_rhs_evaluations)
    trajectory = Trajectory(
        method=name,
        x=out_x,
        v=out_v,
        final_t=t_end,
        final_x=x,
        final_v=v,
        steps=accepted,
        rhs_evaluations=evaluations,
        rejected_steps=rejected,
    )
    if status != STATUS_DONE:
        trajectory.final_x = trajectory.final_v = None
        trajectory.diverged_at_step = accepted + 1
    elif t_eval.size and t_eval[-1] == t_end:
        trajectory.x[-1], trajectory.v[-1] = x, v
    return trajectory
