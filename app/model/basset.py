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

    Y(s) = ((M z^2 + b z + c) y0 + M v0) / P(z),   P(z) = M z^4 + b z^3 + c z^2 + k.

``y(t)`` is the sum of the residues at the poles ``s_j = z_j^2`` for the roots ``z_j`` of ``P`` with
``Re z_j > 0`` (those on the principal sheet), ``2 z_j N(z_j) / P'(z_j) e^{s_j t}``, plus the integral
along the branch cut on the negative real axis,

    y_cut(t) = (2 / pi) integral_0^inf q Im[Y(z = -i q)] e^{-q^2 t} dq,

which carries the slow algebraic tail (``t^(-3/2)`` for large t). The integral is evaluated by
adaptive Gauss-Kronrod quadrature in ``ln q`` on the integrand's own scales, once for every sample
time together.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

GK_NODES = np.array(
    [
        -0.991455371120812639206854697526329,
        -0.949107912342758524526189684047851,
        -0.864864423359769072789712788640926,
        -0.741531185599394439863864773280788,
        -0.586087235467691130294144845693013,
        -0.405845151377397166906606412076961,
        -0.207784955007898467600689403773245,
        0.0,
        0.207784955007898467600689403773245,
        0.405845151377397166906606412076961,
        0.586087235467691130294144845693013,
        0.741531185599394439863864773280788,
        0.864864423359769072789712788640926,
        0.949107912342758524526189684047851,
        0.991455371120812639206854697526329,
    ]
)
"""The 15 nodes of the Gauss-Kronrod (7, 15) pair on [-1, 1] (R. Piessens et al., QUADPACK, Springer 1983)."""
GK_WEIGHTS = np.array(
    [
        0.022935322010529224963732008058970,
        0.063092092629978553290700663189204,
        0.104790010322250183839876322541518,
        0.140653259715525918745189590510238,
        0.169004726639267902826583426598550,
        0.190350578064785409913256402421014,
        0.204432940075298892414161999234649,
        0.209482141084727828012999174891714,
        0.204432940075298892414161999234649,
        0.190350578064785409913256402421014,
        0.169004726639267902826583426598550,
        0.140653259715525918745189590510238,
        0.104790010322250183839876322541518,
        0.063092092629978553290700663189204,
        0.022935322010529224963732008058970,
    ]
)
GAUSS_WEIGHTS = np.array(
    [
        0.129484966168869693270611432679082,
        0.279705391489276667901467771423780,
        0.381830050505118944950369775488975,
        0.417959183673469387755102040816327,
        0.381830050505118944950369775488975,
        0.279705391489276667901467771423780,
        0.129484966168869693270611432679082,
    ]
)
"""The embedded 7-point Gauss rule, on GK_NODES[1::2]."""

CUT_DECADES_BELOW = 8.0  # the cut's integrand is ~q^2 near 0: starting 8 decades below the slowest scale loses < 1e-24
CUT_DECADES_ABOVE = 12.0  # ... and the velocity's ~q^-2 at infinity: 12 decades above the fastest scale lose < 1e-12 at t = 0+
CUT_MAX_PANEL = 0.5  # widest panel in ln q where e^{-q^2 t} turns from 1 to 0 for a requested t (15 nodes resolve it)
CUT_MAX_TAIL_PANEL = 4.0  # ... and outside that band, where the integrand is a power law times 1 (or times nothing)
CUT_BAND_LOW = 0.05  # q^2 t below 0.0025 for every t: e^{-q^2 t} is 1 - q^2 t there, smooth
CUT_BAND_HIGH = 8.0  # q^2 t above 64 for every t: e^{-q^2 t} is below 1e-27 there
CUT_REL_TOL = 1e-12  # each panel's Gauss-Kronrod error estimate, relative to the largest panel's integral
CUT_MAX_PANELS = 4000  # a bound on the refinement (a few hundred suffice: tested down to zeta = 1e-4 and 1e4)
CUT_TIME_BLOCK = 2048  # sample times per block of the cut's sum: at most 2048 x CUT_MAX_PANELS x 15 values at once
PEAK_CUT_SAMPLES = 400  # log-spaced times of the cut's part in a peak search: interpolation error below 1e-4 of it
ROOT_NEWTON_STEPS = 3  # polishing of each quartic root from numpy's companion-matrix eigenvalues


@dataclass(frozen=True)
class BassetOscillator:
    """``M y'' + c y' + (b/sqrt(pi)) int y''(s)/sqrt(t-s) ds + k y = 0``: inertia M [kg], c [kg/s], b [kg/s^(1/2)], k [N/m]."""

    inertia_kg: float
    damping_kg_per_s: float
    history_kg_per_sqrt_s: float
    stiffness_n_per_m: float

    # --- the characteristic function ----------------------------------------------------------
    def _p(self, z: np.ndarray) -> np.ndarray:
        m, b, c, k = self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s, self.stiffness_n_per_m
        return ((m * z + b) * z + c) * z * z + k

    def _dp(self, z: np.ndarray) -> np.ndarray:
        m, b, c = self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s
        return ((4.0 * m * z + 3.0 * b) * z + 2.0 * c) * z

    @cached_property
    def roots(self) -> np.ndarray:
        """The four roots ``z`` of ``P(z) = M z^4 + b z^3 + c z^2 + k`` (``z = sqrt(s)``), polished by Newton's method."""
        z = np.roots([self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s, 0.0, self.stiffness_n_per_m]).astype(complex)
        for _ in range(ROOT_NEWTON_STEPS):
            step = self._p(z) / self._dp(z)
            z = np.where(np.isfinite(step), z - step, z)
        return z

    @cached_property
    def poles_per_s(self) -> np.ndarray:
        """The poles ``s_j = z_j^2`` of the motion's transform on the principal sheet (``Re z_j > 0``), slowest decay first.

        A complex pair is an oscillation ``e^{Re s t} cos(Im s t + phase)``; a real pole a plain exponential.
        """
        z = self.roots[self.roots.real > 0.0]
        s = z * z
        return s[np.argsort(-s.real)]

    @cached_property
    def _pole_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s_j, a_j, d_j)``: the residue of ``Y(s) e^{st}`` at ``s_j`` is ``(a_j y0 + d_j v0) e^{s_j t}``."""
        z = self.roots[self.roots.real > 0.0]
        m, b, c = self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s
        factor = 2.0 * z / self._dp(z)
        return z * z, factor * ((m * z + b) * z + c), factor * m

    # --- the branch cut -------------------------------------------------------------------------
    def _cut_density(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(A(q), D(q))`` with ``(2/pi) q Im Y(-i q) = A y0 + D v0``: the cut's integrand per unit of each initial value.

        ``Im[N conj P]`` cancels in closed form (``-b k q`` for ``y0``, ``-M b q^3`` for ``v0``), so
        ``A = -(2/pi) b k q^2 / |P|^2`` and ``D = -(2/pi) M b q^4 / |P|^2`` carry no rounding from cancellation.
        """
        m, b, c, k = self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s, self.stiffness_n_per_m
        q2 = q * q
        modulus2 = ((m * q2 - c) * q2 + k) ** 2 + b * b * q2 * q2 * q2
        common = -2.0 / math.pi * b * q2 / modulus2
        return common * k, common * m * q2

    @cached_property
    def _scales(self) -> np.ndarray:
        """The ``q`` at which the cut's integrand changes: the moduli of all four roots, and the system's own rates."""
        m, b, c, k = self.inertia_kg, self.history_kg_per_sqrt_s, self.damping_kg_per_s, self.stiffness_n_per_m
        candidates = [*np.abs(self.roots), (k / m) ** 0.25, math.sqrt(c / m) if c > 0 else 0.0, b / m, (k / c) ** 0.5 if c > 0 else 0.0]
        return np.array([q for q in candidates if q > 0.0 and math.isfinite(q)])

    def cut_nodes(self, t_first_s: float, t_last_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q_i, w_i A(q_i), w_i D(q_i))``: the cut integral's quadrature for times in ``[t_first_s, t_last_s]`` (both > 0).

        Panels in ``u = ln q``, split at every scale of the integrand; where ``e^{-q^2 t}`` turns from 1
        to 0 for some requested t they are at most :data:`CUT_MAX_PANEL` wide. A panel whose Kronrod and
        Gauss results differ (for ``A``, ``D`` or the velocity's ``q^2 A``, ``q^2 D``) by more than
        :data:`CUT_REL_TOL` of that function's largest panel is halved.
        """
        scales = np.log(self._scales)
        band = (math.log(CUT_BAND_LOW / math.sqrt(t_last_s)), math.log(CUT_BAND_HIGH / math.sqrt(t_first_s)))
        low = min(scales.min(), band[0]) - CUT_DECADES_BELOW * math.log(10.0)
        high = max(scales.max(), band[1]) + CUT_DECADES_ABOVE * math.log(10.0)
        edges = np.unique(np.concatenate([[low, high, *band], scales]))
        pending = []
        for a, b in itertools.pairwise(edges):
            inside = a < band[1] and b > band[0]
            pending += _split(a, b, CUT_MAX_PANEL if inside else CUT_MAX_TAIL_PANEL)
        nodes: list[np.ndarray] = []
        tolerance: np.ndarray | None = None
        count = len(pending)
        while pending:
            left, right = np.array(pending).T
            half, mid = 0.5 * (right - left), 0.5 * (left + right)
            q = np.exp(mid[:, None] + half[:, None] * GK_NODES[None, :])
            dens_a, dens_d = self._cut_density(q)
            fa, fd = dens_a * half[:, None] * q, dens_d * half[:, None] * q  # dq = q du, du = half d(node)
            parts = np.stack([fa, fd, fa * q * q, fd * q * q])  # [function, panel, node]
            kronrod = parts @ GK_WEIGHTS
            error = np.abs(kronrod - parts[:, :, 1::2] @ GAUSS_WEIGHTS)
            if tolerance is None:
                tolerance = CUT_REL_TOL * np.maximum(np.max(np.abs(kronrod), axis=1), np.finfo(float).tiny)
            bad = np.any(error > tolerance[:, None], axis=0)
            good = ~bad
            nodes.append(np.stack([q[good], fa[good] * GK_WEIGHTS, fd[good] * GK_WEIGHTS]).reshape(3, -1))
            pending = [(left[i], mid[i]) for i in np.flatnonzero(bad)] + [(mid[i], right[i]) for i in np.flatnonzero(bad)]
            count += len(pending)
            if count > CUT_MAX_PANELS:
                raise ArithmeticError("the branch-cut quadrature did not converge")
        q_all, wa, wd = np.concatenate(nodes, axis=1)
        return q_all, wa, wd

    # --- the motion ---------------------------------------------------------------------------------
    def motion(self, t: np.ndarray | float, y0: float, v0: float) -> tuple[np.ndarray, np.ndarray]:
        """``(y(t) [m], y'(t) [m/s])`` from ``y(0) = y0``, ``y'(0+) = v0`` (poles plus branch cut); t = 0 gives the initial values."""
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        y, v = self._poles_part(flat, y0, v0)
        positive = np.flatnonzero(flat > 0.0)
        if positive.size:
            q, wa, wd = self.cut_nodes(float(flat[positive].min()), float(flat[positive].max()))
            weight = wa * y0 + wd * v0
            for start in range(0, positive.size, CUT_TIME_BLOCK):  # bounds the (times x nodes) matrix in memory
                rows = positive[start : start + CUT_TIME_BLOCK]
                decay = np.exp(-np.outer(flat[rows], q * q))
                y[rows] += decay @ weight
                v[rows] -= decay @ (q * q * weight)
        y[flat == 0.0] = y0
        v[flat == 0.0] = v0
        return y.reshape(t.shape), v.reshape(t.shape)

    def _poles_part(self, t: np.ndarray, y0: float, v0: float) -> tuple[np.ndarray, np.ndarray]:
        """The residues' sum ``(y, y')`` at times ``t`` (a damped oscillation per pole pair)."""
        s, a, d = self._pole_terms
        amplitude = a * y0 + d * v0
        grow = np.exp(np.outer(t, s))
        return np.ascontiguousarray((grow @ amplitude).real), np.ascontiguousarray((grow @ (s * amplitude)).real)

    def peak_speed(self, t_end_s: float, y0: float, v0: float, samples: int) -> float:
        """Largest ``|y'|`` over ``[0, t_end_s]`` on ``samples`` equally spaced times.

        The poles' part is evaluated at every time, the smooth branch-cut part on :data:`PEAK_CUT_SAMPLES`
        times spaced evenly in ``ln t`` and interpolated there (it varies on the scale of ``t`` itself).
        """
        t = np.linspace(0.0, t_end_s, samples)
        _, v = self._poles_part(t, y0, v0)
        v[0] = v0
        if t_end_s > 0.0 and samples > 1:
            coarse = np.geomspace(t[1], t_end_s, PEAK_CUT_SAMPLES)
            q, wa, wd = self.cut_nodes(float(coarse[0]), t_end_s)
            cut = -(np.exp(-np.outer(coarse, q * q)) @ (q * q * (wa * y0 + wd * v0)))
            v[1:] += np.interp(np.log(t[1:]), np.log(coarse), cut)
        return float(np.max(np.abs(v)))

    @cached_property
    def dominant_pair(self) -> complex | None:
        """The slowest-decaying complex pole (upper half plane) [1/s], or None when no pole pair exists: no oscillation."""
        s = self.poles_per_s
        pairs = s[s.imag > 0.0]
        return None if pairs.size == 0 else complex(pairs[np.argmax(pairs.real)])


def _split(a: float, b: float, width: float) -> list[tuple[float, float]]:
    n = max(1, math.ceil((b - a) / width))
    edges = np.linspace(a, b, n + 1)
    return list(itertools.pairwise(edges))
