"""Explicit Runge-Kutta methods for ``x' = v, v' = a(t, x, v)`` as Butcher tableaus in exact rationals.

Each tableau checks its own order conditions when it is built (J. C. Butcher, *Numerical Methods
for Ordinary Differential Equations*, 3rd ed., Wiley 2016, section 31: the eight conditions up
to order 4). One compiled stepper (:mod:`app.integrators.fixed_step`) drives all of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import ClassVar, Literal

import numpy as np


def _fractions(values: tuple[str | int, ...]) -> tuple[Fraction, ...]:
    return tuple(Fraction(v) for v in values)


def _order_conditions(a: tuple[tuple[Fraction, ...], ...], c: tuple[Fraction, ...]) -> list[tuple[int, list[Fraction], Fraction]]:
    """The order conditions up to order 4 as (order, stage vector phi, 1/gamma): sum(w * phi) == 1/gamma."""
    s = len(c)

    def times_a(u: list[Fraction]) -> list[Fraction]:
        return [sum((a[i][j] * u[j] for j in range(s)), Fraction(0)) for i in range(s)]

    ones = [Fraction(1)] * s
    cc = list(c)
    c2 = [ci * ci for ci in c]
    ac = times_a(cc)
    return [
        (1, ones, Fraction(1)),
        (2, cc, Fraction(1, 2)),
        (3, c2, Fraction(1, 3)),
        (3, ac, Fraction(1, 6)),
        (4, [ci**3 for ci in c], Fraction(1, 4)),
        (4, [ci * aci for ci, aci in zip(c, ac, strict=True)], Fraction(1, 8)),
        (4, times_a(c2), Fraction(1, 12)),
        (4, times_a(ac), Fraction(1, 24)),
    ]


@dataclass(frozen=True)
class ButcherTableau:
    """An explicit Runge-Kutta method for ``x' = v, v' = a(t, x, v)``, as exact rationals.

    Stage ``i`` is ``X_i = x + h sum_j a_ij V_j``, ``V_i = v + h sum_j a_ij K_j``,
    ``K_i = a(t + c_i h, X_i, V_i)``; the step is ``x += h sum_i b_position_i V_i``,
    ``v += h sum_i b_i K_i``. With ``b_position`` equal to ``b`` this is the classic
    method applied to ``y = [x, v]``; a different ``b_position`` makes a partitioned
    method (semi-implicit Euler). The tableau checks itself on construction.
    """

    name: str
    order: int
    c: tuple[Fraction, ...]
    a: tuple[tuple[Fraction, ...], ...]
    b: tuple[Fraction, ...]
    b_position: tuple[Fraction, ...] | None = None
    label: str = ""
    description: str = ""

    kind: ClassVar[Literal["fixed_step"]] = "fixed_step"
    implicit: ClassVar[bool] = False
    adaptive: ClassVar[bool] = False

    def __post_init__(self) -> None:
        s = len(self.c)
        if s == 0 or len(self.b) != s or len(self.a) != s or any(len(row) != s for row in self.a):
            raise ValueError(f"{self.name}: c, b and every row of a must have one entry per stage")
        if self.b_position is not None and len(self.b_position) != s:
            raise ValueError(f"{self.name}: b_position must have one entry per stage")
        for i, row in enumerate(self.a):
            if any(row[j] != 0 for j in range(i, s)):
                raise ValueError(f"{self.name}: a must be strictly lower triangular for an explicit method")
            if sum(row, Fraction(0)) != self.c[i]:
                raise ValueError(f"{self.name}: row {i} of a must sum to c[{i}]")
        if not 1 <= self.order <= 4:
            raise ValueError(f"{self.name}: order conditions are checked for orders 1 to 4")
        for label, weights in (("b", self.b), ("b_position", self.position_weights)):
            for order, phi, target in _order_conditions(self.a, self.c):
                value = sum((w * p for w, p in zip(weights, phi, strict=True)), Fraction(0))
                if order <= self.order and value != target:
                    raise ValueError(f"{self.name}: {label} fails an order-{order} condition ({value} != {target})")

    @property
    def stages(self) -> int:
        """Number of stages ``s``."""
        return len(self.c)

    @property
    def position_weights(self) -> tuple[Fraction, ...]:
        """Weights of the stage velocities in the position update."""
        return self.b if self.b_position is None else self.b_position

    @cached_property
    def evaluated(self) -> tuple[bool, ...]:
        """Whether stage ``i``'s acceleration is used; unused ones are never computed."""
        s = self.stages
        return tuple(self.b[i] != 0 or any(self.a[j][i] != 0 for j in range(i + 1, s)) for i in range(s))

    @property
    def evaluations_per_step(self) -> int:
        """Acceleration evaluations one step costs."""
        return sum(self.evaluated)

    @cached_property
    def float_coefficients(self) -> tuple[tuple[tuple[float, ...], ...], tuple[float, ...], tuple[float, ...]]:
        """``(a, b, b_position)`` as floats, for quick floating-point checks."""
        return (
            tuple(tuple(float(x) for x in row) for row in self.a),
            tuple(float(x) for x in self.b),
            tuple(float(x) for x in self.position_weights),
        )

    @cached_property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(a, b, b_position, c, evaluated)`` as contiguous arrays for the compiled stepper."""
        return (
            np.array([[float(x) for x in row] for row in self.a], dtype=np.float64),
            np.array([float(x) for x in self.b], dtype=np.float64),
            np.array([float(x) for x in self.position_weights], dtype=np.float64),
            np.array([float(x) for x in self.c], dtype=np.float64),
            np.array(self.evaluated, dtype=np.bool_),
        )


def _tableau(
    name: str,
    order: int,
    c: tuple[str | int, ...],
    a: tuple[tuple[str | int, ...], ...],
    b: tuple[str | int, ...],
    b_position: tuple[str | int, ...] | None = None,
    label: str = "",
    description: str = "",
) -> ButcherTableau:
    return ButcherTableau(
        name=name,
        label=label,
        order=order,
        c=_fractions(c),
        a=tuple(_fractions(row) for row in a),
        b=_fractions(b),
        b_position=None if b_position is None else _fractions(b_position),
        description=description,
    )


EULER = _tableau(
    "euler",
    1,
    c=(0,),
    a=((0,),),
    b=(1,),
    label="Explicit Euler",
    description="Explicit (forward) Euler: v += h a(x, v), x += h v with the old v. First order; "
    "its amplitude grows unless the step is below 2*zeta/w0.",
)
SEMI_IMPLICIT_EULER = _tableau(
    "semi_implicit_euler",
    1,
    c=(0, 1),
    a=((0, 0), (1, 0)),
    b=(1, 0),
    b_position=(0, 1),
    label="Semi-implicit Euler",
    description="Semi-implicit (symplectic) Euler: v += h a(x, v), then x += h v with the new v. "
    "First order, one evaluation a step, energy stays bounded without damping.",
)
RK4 = _tableau(
    "rk4",
    4,
    c=(0, "1/2", "1/2", 1),
    a=((0, 0, 0, 0), ("1/2", 0, 0, 0), (0, "1/2", 0, 0), (0, 0, 1, 0)),
    b=("1/6", "1/3", "1/3", "1/6"),
    label="Classic Runge-Kutta (RK4)",
    description="Classic fourth-order Runge-Kutta, four evaluations a step.",
)
