"""Linear stability of a fixed-step tableau, decided exactly.

On the linear test system ``x'' = -s x - d v`` one step of a tableau is a 2x2 matrix ``M(h)``.
Its eigenvalues lie in the closed unit disc iff ``|det M| <= 1`` and ``|tr M| <= 1 + det M``
(the Schur-Cohn conditions for a quadratic). Evaluating ``M`` in exact rationals makes the verdict
exact even where ``det M - 1`` is far below rounding (explicit Euler without damping grows by
``h^2 s`` a step). A linear system with auxiliary states is judged by the spectral radius of its
step matrix, in floating point.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np

from app.integrators.compiled import Dynamics
from app.integrators.tableau import ButcherTableau

BISECTION_ITERATIONS = 60  # halves a step interval down to double-precision resolution
SMALLEST_STEP_HALVINGS = 64  # a step 2**-64 of the requested one is below any useful step
STABILITY_FLOAT_MARGIN = 1e-9  # far above the rounding of a 2x2 step matrix; closer calls go to exact rationals


def step_matrix(
    tableau: ButcherTableau, h: Fraction | float, s: Fraction | float, d: Fraction | float
) -> tuple[tuple[Any, Any], tuple[Any, Any]]:
    """One step of ``tableau`` on ``x'' = -s x - d v`` as the matrix mapping ``[x, v]``: exact for rationals, float for floats."""
    exact = isinstance(h, Fraction)
    a, b, b_position = (tableau.a, tableau.b, tableau.position_weights) if exact else tableau.float_coefficients
    zero: Any = Fraction(0) if exact else 0.0
    columns = []
    for x0, v0 in ((zero + 1, zero), (zero, zero + 1)):
        stage_v: list[Any] = []
        stage_a: list[Any] = []
        for i in range(tableau.stages):
            xi = x0 + h * sum((a[i][j] * stage_v[j] for j in range(i)), zero)
            vi = v0 + h * sum((a[i][j] * stage_a[j] for j in range(i)), zero)
            stage_v.append(vi)
            stage_a.append(-s * xi - d * vi)
        x1 = x0 + h * sum((w * vi for w, vi in zip(b_position, stage_v, strict=True)), zero)
        v1 = v0 + h * sum((w * ai for w, ai in zip(b, stage_a, strict=True)), zero)
        columns.append((x1, v1))
    return (columns[0][0], columns[1][0]), (columns[0][1], columns[1][1])


def is_stable(tableau: ButcherTableau, h: float, s: float, d: float) -> bool:
    """Whether steps of ``h`` keep every solution of ``x'' = -s x - d v`` bounded.

    Decided in floating point where the margin is wide, in exact rationals where it is not.
    """
    (m00, m01), (m10, m11) = step_matrix(tableau, h, s, d)
    det = m00 * m11 - m01 * m10
    trace = m00 + m11
    margin = STABILITY_FLOAT_MARGIN * max(1.0, abs(m00 * m11), abs(m01 * m10), abs(trace))
    if abs(det) <= 1 - margin and abs(trace) <= 1 + det - margin:
        return True
    if abs(det) > 1 + margin or abs(trace) > 1 + det + margin:
        return False
    (m00, m01), (m10, m11) = step_matrix(tableau, Fraction(h), Fraction(s), Fraction(d))
    det = m00 * m11 - m01 * m10
    trace = m00 + m11
    stable: bool = abs(det) <= 1 and abs(trace) <= 1 + det
    return stable


def largest_stable_step(tableau: ButcherTableau, h: float, s: float, d: float) -> float | None:
    """The largest step up to ``h`` found stable on ``x'' = -s x - d v``; None if none is.

    Returns ``h`` itself when it is stable.
    """
    if is_stable(tableau, h, s, d):
        return h
    unstable = h
    for k in range(1, SMALLEST_STEP_HALVINGS + 1):
        trial = h * 2.0**-k
        if is_stable(tableau, trial, s, d):
            stable = trial
            break
        unstable = trial
    else:
        return None
    for _ in range(BISECTION_ITERATIONS):
        middle = 0.5 * (stable + unstable)
        if middle in (stable, unstable):
            break
        if is_stable(tableau, middle, s, d):
            stable = middle
        else:
            unstable = middle
    return stable


def linear_jacobian(dynamics: Dynamics, params: np.ndarray, auxiliary_states: int) -> np.ndarray:
    """``J`` of ``y' = f(y)`` for ``y = [x, v, z]`` at t = 0, probed column by column (exact for an affine system)."""
    size = 2 + auxiliary_states
    p = np.ascontiguousarray(params, dtype=np.float64)

    def f(y: np.ndarray) -> np.ndarray:
        z = np.ascontiguousarray(y[2:])
        out = np.empty(size)
        out[0] = y[1]
        if dynamics.has_memory:
            out[1] = dynamics.compiled(0.0, y[0], y[1], z, p)
            dz = np.empty(auxiliary_states)
            dynamics.compiled_auxiliary(0.0, y[0], y[1], out[1], z, p, dz)
            out[2:] = dz
        else:
            out[1] = dynamics.compiled(0.0, y[0], y[1], p)
        return out

    base = f(np.zeros(size))
    return np.column_stack([f(column) - base for column in np.eye(size)])


def linear_step_matrix(tableau: ButcherTableau, h: float, jacobian: np.ndarray) -> np.ndarray:
    """One step of ``tableau`` on ``y' = J y`` (``y = [x, v, z...]``): ``x`` takes the position weights, the rest the velocity's."""
    a, b, b_position = tableau.float_coefficients
    size = jacobian.shape[0]
    identity = np.eye(size)
    stages: list[np.ndarray] = []
    for i in range(tableau.stages):
        state = identity + h * sum((a[i][j] * stages[j] for j in range(i)), np.zeros((size, size)))
        stages.append(jacobian @ state)
    step = identity.copy()
    for i, stage in enumerate(stages):
        step[0] += h * b_position[i] * stage[0]
        step[1:] += h * b[i] * stage[1:]
    return step


def is_stable_linear(tableau: ButcherTableau, h: float, jacobian: np.ndarray) -> bool:
    """Whether steps of ``h`` keep every solution of ``y' = J y`` bounded (spectral radius of the step matrix at most 1)."""
    radius = float(np.max(np.abs(np.linalg.eigvals(linear_step_matrix(tableau, h, jacobian)))))
    return radius <= 1.0 + STABILITY_FLOAT_MARGIN
