"""Linear stability of a fixed-step tableau, decided exactly.

On the linear test system ``x'' = -s x - d v`` one step of a tableau is a 2x2 matrix ``M(h)``.
Its eigenvalues lie in the closed unit disc iff ``|det M| <= 1`` and ``|tr M| <= 1 + det M``
(the Schur-Cohn conditions for a quadratic). Evaluating ``M`` in exact rationals makes the verdict
exact even where ``det M - 1`` is far below rounding (explicit Euler without damping grows by
``h^2 s`` a step).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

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
    return abs(det) <= 1 and abs(trace) <= 1 + det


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
