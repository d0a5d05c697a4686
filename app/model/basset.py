"""The linear Basset-Boussinesq-Oseen motion of a sphere on a spring in a fluid at rest, solved exactly.

With ``y = x - x_eq`` (metres from equilibrium), the equation of motion is

    M y'' + c y' + (b / sqrt(pi)) * integral_{0-}^t y''(s) / sqrt(t - s) ds + k y = 0

with ``M = m + rho_f V / 2`` (the potential-flow added mass), ``c = 6 pi eta r`` (Stokes drag) and
``b = 6 pi r^2 sqrt(eta rho_f)``, so that ``b / sqrt(pi) = 6 r^2 sqrt(pi eta rho_f)`` is the Basset
coefficient (A. B. Basset, *A Treatise on Hydrodynamics*, vol. 2, Deighton Bell 1888, ch. 22;
J. Boussinesq, C. R. Acad. Sci. Paris 100, 935 (1885); M. R. Maxey and J. J. Riley, Phys. Fluids 26,
883 (1983)). The fluid is at rest at t = 0: a sphere released with ``v0`` has been set moving
impulsively, so the integral starts at ``0-`` and takes the jump of ``y'`` from 0 to ``v0`` with it
(Maxey and Riley's initial term ``(b / sqrt(pi)) v0 / sqrt(t)``).

In the Laplace domain, with ``z = sqrt(s)`` (principal branch),

    Y(s) = ((M z^2 + b z + c) y0 + M v0) / P(z),   P(z) = M z^4 + b z^3 + c z^2 + k,

a rational function of ``z`` with four simple roots ``z_j``: ``Y = sum_j R_j / (z - z_j)``, ``R_j = N(z_j) / P'(z_j)``.
Each term inverts in closed form (M. Abramowitz and I. A. Stegun, *Handbook of Mathematical Functions*,
1964, 29.3.43), ``L^-1[1 / (sqrt(s) - a)] = 1/sqrt(pi t) + a e^{a^2 t} erfc(-a sqrt(t))``, and
``e^{a^2 t} erfc(-a sqrt(t)) = w(-i a sqrt(t))`` with the Faddeeva function ``w`` (ibid. 7.1.3; evaluated by
``scipy.special.wofz``, S. G. Johnson's Faddeeva package). Since ``sum_j R_j = 0``,

    y(t) = sum_j R_j z_j w(-i z_j sqrt(t)),   y'(t) = sum_j R_j z_j^3 w(-i z_j sqrt(t))

(``sum_j R_j z_j^2 = 0`` removes the ``1/sqrt(t)`` term of the derivative). Roots with ``Re z_j > 0`` are the
poles of the principal sheet, the oscillation; the others, through ``w``, give the algebraic ``t^(-3/2)``
tail. The roots and residues are found in 40-digit arithmetic (mpmath), so nearly repeated roots (Stokes
drag near critical damping with a weak history force) keep their accuracy.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import mpmath
import numpy as np
import numpy.typing as npt
from scipy.special import wofz

ROOT_DIGITS = 40  # digits of the roots and residues: a near-double root's residues (~1/separation) cancel to this
ROOT_EXTRA_PRECISION = 60  # bits mpmath's polyroots adds while iterating (it then keeps ROOT_DIGITS)
ROOT_MAX_STEPS = 200  # Durand-Kerner iterations allowed (about 20 suffice for simple roots)
# mpmath 1.4 added polyroots' ``asc`` and deprecates its default, descending coefficients, with a DeprecationWarning
# (an error under the suite's filterwarnings); 1.3 has no ``asc`` and takes them descending only. Both run the same
# Durand-Kerner iteration on the same monic polynomial, so either call gives the same roots to the last bit.
POLYROOTS_TAKES_ASC = "asc" in inspect.signature(mpmath.polyroots).parameters


def quartic_roots(m: float, b: float, c: float, k: float) -> list[Any]:
    """The four roots of ``m z^4 + b z^3 + c z^2 + k`` as mpmath numbers, at the caller's working precision."""
    if POLYROOTS_TAKES_ASC:
        return list(mpmath.polyroots([k, 0, c, b, m], maxsteps=ROOT_MAX_STEPS, extraprec=ROOT_EXTRA_PRECISION, asc=True))
    return list(mpmath.polyroots([m, b, c, 0, k], maxsteps=ROOT_MAX_STEPS, extraprec=ROOT_EXTRA_PRECISION))


@dataclass(frozen=True)
class BassetOscillator:
    """``M y'' + c y' + (b/sqrt(pi)) int y''(s)/sqrt(t-s) ds + k y = 0``: inertia M [kg], c [kg/s], b [kg/s^(1/2)], k [N/m]."""

    inertia_kg: float
    damping_kg_per_s: float
    history_kg_per_sqrt_s: float
    stiffness_n_per_m: float

    @cached_property
    def _roots_and_residues(self) -> tuple[npt.NDArray[np.complex128], npt.NDArray[np.complex128], npt.NDArray[np.complex128]]:
        """``(z_j, R_j per unit y0, R_j per unit v0)``: the roots of ``P`` and the residues of ``Y`` at them."""
        m, b, c, k = self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s, self.stiffness_n_per_m
        with mpmath.workdps(ROOT_DIGITS):
            roots = quartic_roots(m, b, c, k)
            slopes = [((4 * m * z + 3 * b) * z + 2 * c) * z for z in roots]
            per_y0 = [((m * z + b) * z + c) / dp for z, dp in zip(roots, slopes, strict=True)]
            per_v0 = [m / dp for dp in slopes]
            as_complex = [np.array([complex(v) for v in values]) for values in (roots, per_y0, per_v0)]
        return as_complex[0], as_complex[1], as_complex[2]

    @property
    def roots(self) -> npt.NDArray[np.complex128]:
        """The four roots ``z`` of ``P(z) = M z^4 + b z^3 + c z^2 + k`` (``z = sqrt(s)``)."""
        return self._roots_and_residues[0]

    @cached_property
    def poles_per_s(self) -> npt.NDArray[np.complex128]:
        """The poles ``s_j = z_j^2`` of the motion's transform on the principal sheet (``Re z_j > 0``), slowest decay first.

        A complex pair is an oscillation ``e^{Re s t} cos(Im s t + phase)``; a real pole a plain exponential.
        """
        z = self.roots[self.roots.real > 0.0]
        s = z * z
        return s[np.argsort(-s.real)]

    def motion(self, t: np.ndarray | float, y0: float, v0: float) -> tuple[np.ndarray, np.ndarray]:
        """``(y(t) [m], y'(t) [m/s])`` from ``y(0) = y0``, ``y'(0+) = v0``; t = 0 gives the initial values."""
        t = np.asarray(t, dtype=np.float64)
        z, per_y0, per_v0 = self._roots_and_residues
        residues = per_y0 * y0 + per_v0 * v0
        w = wofz(-1j * np.multiply.outer(np.sqrt(t.reshape(-1)), z))
        y = np.ascontiguousarray((w @ (residues * z)).real)
        v = np.ascontiguousarray((w @ (residues * z**3)).real)
        at_start = t.reshape(-1) == 0.0
        y[at_start], v[at_start] = y0, v0
        return y.reshape(t.shape), v.reshape(t.shape)

    def peak_speed(self, t_end_s: float, y0: float, v0: float, samples: int) -> float:
        """Largest ``|y'|`` over ``[0, t_end_s]`` on ``samples`` equally spaced times."""
        _, v = self.motion(np.linspace(0.0, t_end_s, samples), y0, v0)
        return float(np.max(np.abs(v)))

    @cached_property
    def dominant_pair(self) -> complex | None:
        """The slowest-decaying complex pole (upper half plane) [1/s], or None when no pole pair exists: no oscillation."""
        s = self.poles_per_s
        pairs = s[s.imag > 0.0]
        return None if pairs.size == 0 else complex(pairs[np.argmax(pairs.real)])
