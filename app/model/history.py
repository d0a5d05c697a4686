"""The Basset history kernel ``1/sqrt(u)`` as a sum of decaying exponentials, for integrators that carry modes.

``u^(-1/2) = (1/sqrt(pi)) integral_0^inf a^(-1/2) e^(-a u) da``; with ``a = e^s`` the integrand is smooth and
decays doubly exponentially at both ends, so the trapezoidal rule in ``s`` converges geometrically
(S. Jiang, J. Zhang, Q. Zhang and Z. Zhang, Commun. Comput. Phys. 21, 650 (2017); G. Beylkin and
L. Monzon, Appl. Comput. Harmon. Anal. 28, 131 (2010)). Over the rates ``a_min <= a <= a_top`` it gives

    u^(-1/2) ~ w_0 + sum_j w_j e^(-a_j u),   w_j = spacing e^(s_j/2) / sqrt(pi),

where ``w_0 = (2/sqrt(pi)) sqrt(a_min)`` stands for the rates below ``a_min`` (``e^(-a u) ~ 1`` for every
``u`` of the run). The rates above ``a_top`` make the kernel's singular core ``u <~ 1/a_top``; a history
force ``int K(t-s) dv(s)`` feels it as ``v'(t) int_0^inf (K(u) - K_modes(u)) du``: an extra inertia
(:meth:`HistoryModes.near_field_s`). Each mode is one state ``g_j(t) = int e^(-a_j (t-s)) dv(s)``
obeying ``g_j' = v' - a_j g_j``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

MODE_SPACING = 0.7  # trapezoid spacing in ln a: kernel error below 7e-5 relative on [10/a_top, T] (tests/test_history.py)
LOWEST_RATE_PER_HORIZON = 1e-4  # a_min = 1e-4 / T: e^(-a_min T) differs from 1 by 1e-4 of a term already ~1e-2 of the kernel
NEAR_FIELD_HORIZONS = 30.0  # the core's integral runs to 30 / a_top, where the modes reproduce the kernel to 1e-12 of its integral
MIN_TOP_RATE_HORIZONS = 1.0  # a_top >= 1 / T: the modes still span four decades below it (a slower a_top left none, and a negative core)


@dataclass(frozen=True)
class HistoryModes:
    """``u^(-1/2)`` on ``[1/a_top, horizon]`` as ``w_0 + sum_j w_j e^(-a_j u)``: rates [1/s], weights [s^(-1/2)]."""

    fastest_rate_per_s: float
    horizon_s: float
    spacing: float = MODE_SPACING

    @property
    def top_rate_per_s(self) -> float:
        """``a_top`` [1/s]: the rate asked for, but at least :data:`MIN_TOP_RATE_HORIZONS` over the horizon."""
        return max(self.fastest_rate_per_s, MIN_TOP_RATE_HORIZONS / self.horizon_s)

    @cached_property
    def _nodes(self) -> tuple[np.ndarray, np.ndarray, float]:
        top = math.log(self.top_rate_per_s) - 0.5 * self.spacing
        bottom = math.log(LOWEST_RATE_PER_HORIZON / self.horizon_s)
        count = max(1, math.ceil((top - bottom) / self.spacing))
        s = top - self.spacing * np.arange(count)
        weights = self.spacing * np.exp(0.5 * s) / math.sqrt(math.pi)
        constant = 2.0 / math.sqrt(math.pi) * math.exp(0.5 * (s[-1] - 0.5 * self.spacing))
        return np.exp(s), weights, constant

    @property
    def rates_per_s(self) -> np.ndarray:
        """The modes' decay rates ``a_j`` [1/s], fastest first."""
        return self._nodes[0]

    @property
    def weights(self) -> np.ndarray:
        """``w_j`` [s^(-1/2)]."""
        return self._nodes[1]

    @property
    def constant_per_sqrt_s(self) -> float:
        """``w_0`` [s^(-1/2)]: the rates below the slowest mode, constant over the run."""
        return self._nodes[2]

    def kernel(self, u: np.ndarray) -> np.ndarray:
        """The modes' approximation of ``u^(-1/2)`` at lags ``u`` [s]."""
        u = np.asarray(u, dtype=np.float64)
        approximation: np.ndarray = self.constant_per_sqrt_s + np.exp(-np.multiply.outer(u, self.rates_per_s)) @ self.weights
        return approximation

    @cached_property
    def near_field_s(self) -> float:
        """``int_0^U (u^(-1/2) - K_modes(u)) du`` [s^(1/2)], ``U = 30 / a_top``: the core the modes leave out.

        A history force ``beta int K(t-s) dv(s)`` gains ``beta * near_field_s * v'(t)``: an added inertia.
        """
        horizon = NEAR_FIELD_HORIZONS / self.top_rate_per_s
        a = self.rates_per_s
        modes = float(np.sum(self.weights * -np.expm1(-a * horizon) / a))
        return max(2.0 * math.sqrt(horizon) - self.constant_per_sqrt_s * horizon - modes, 0.0)
