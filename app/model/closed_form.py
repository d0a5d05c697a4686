"""The closed-form motion of a damped linear oscillator, every regime, broadcast over arrays of systems.

``x'' + 2 gamma x' + w0^2 x = 0`` with ``x(0) = x0``, ``x'(0) = v0`` (x measured from equilibrium):
``x = x0 E + (v0 + gamma x0) F`` and ``v = v0 E - (gamma v0 + w0^2 x0) F`` with ``E = e^{-gamma t} C``,
``F = e^{-gamma t} S``, ``C' = -(w0^2 - gamma^2) S``, ``S' = C`` (any text on linear ODEs, e.g. Boyce
and DiPrima, *Elementary Differential Equations*, section 3.7). Nothing cancels as zeta -> 1: below
critical ``S = t sinc(wd t)``; above it the slow exponential is factored out and ``expm1`` takes the
difference of the two exponentials.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

NEGLIGIBLE_PHASE = 1e-8  # wd t below this is indistinguishable from the critically damped limit


def _expm1_ratio(z: np.ndarray) -> np.ndarray:
    """``(1 - e^{-z}) / z``, equal to 1 at z = 0 and accurate near it."""
    safe = np.where(z > 0.0, z, 1.0)
    return np.where(z > 0.0, -np.expm1(-safe) / safe, 1.0)


def _under_kernels(t: np.ndarray, gamma: np.ndarray, wd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``E, F`` at or below critical damping: ``e^{-gamma t} cos(wd t)`` and ``e^{-gamma t} t sinc(wd t)``."""
    envelope = np.exp(-gamma * t)
    return envelope * np.cos(wd * t), envelope * t * np.sinc(wd * t / math.pi)


def _over_kernels(t: np.ndarray, gamma: np.ndarray, w0: np.ndarray, wp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``E, F`` above critical damping, the slow exponential factored out (``wp = sqrt(gamma^2 - w0^2)``)."""
    rate = gamma + wp
    slow = np.exp(-(w0 * w0) / np.where(rate == 0.0, 1.0, rate) * t)
    return 0.5 * slow * (1.0 + np.exp(-2.0 * wp * t)), slow * t * _expm1_ratio(2.0 * wp * t)


def free_motion(
    t: npt.ArrayLike, x0: npt.ArrayLike, v0: npt.ArrayLike, gamma: npt.ArrayLike, w0: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Closed form ``(x [m], v [m/s])`` of ``x'' + 2 gamma x' + w0^2 x = 0`` at times ``t`` [s], broadcast over arrays."""
    t, x0, v0, gamma, w0 = (np.asarray(a, dtype=np.float64) for a in (t, x0, v0, gamma, w0))
    q = (w0 - gamma) * (w0 + gamma)
    wd = np.sqrt(np.maximum(q, 0.0))
    wp = np.sqrt(np.maximum(-q, 0.0))
    under = q >= 0.0
    if np.ndim(under) == 0:  # one system: evaluate only its own branch
        e, f = _under_kernels(t, gamma, wd) if under else _over_kernels(t, gamma, w0, wp)
    else:  # each system takes one branch; the other's overflow or 0/0 is discarded by the np.where below
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            e_under, f_under = _under_kernels(t, gamma, wd)
            e_over, f_over = _over_kernels(t, gamma, w0, wp)
        e, f = np.where(under, e_under, e_over), np.where(under, f_under, f_over)
    return x0 * e + (v0 + gamma * x0) * f, v0 * e - (gamma * v0 + w0 * w0 * x0) * f


def speed_extremum_time(x0: npt.ArrayLike, v0: npt.ArrayLike, gamma: npt.ArrayLike, w0: npt.ArrayLike) -> np.ndarray:
    """The first time ``t > 0`` at which ``v'(t) = 0`` [s] (``inf`` if there is none), for each system.

    ``v' = -alpha E + beta F`` with ``alpha = 2 gamma v0 + w0^2 x0`` and ``beta = (2 gamma^2 - w0^2) v0 + gamma w0^2 x0``
    (differentiate the closed form with ``E' = -gamma E - q F``, ``F' = E - gamma F``, ``q = w0^2 - gamma^2``), so the
    extremum solves ``S(t) / C(t) = alpha / beta``: ``tan(wd t) / wd`` below critical damping, ``t`` at it and
    ``tanh(wp t) / wp`` above, each inverted in a form that is smooth through zeta = 1.
    """
    x0, v0, gamma, w0 = (np.asarray(a, dtype=np.float64) for a in (x0, v0, gamma, w0))
    q = (w0 - gamma) * (w0 + gamma)
    wd = np.sqrt(np.maximum(q, 0.0))
    wp = np.sqrt(np.maximum(-q, 0.0))
    alpha = 2.0 * gamma * v0 + w0 * w0 * x0
    beta = (2.0 * gamma * gamma - w0 * w0) * v0 + gamma * w0 * w0 * x0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        theta = np.mod(np.arctan2(alpha * wd, beta), math.pi)
        theta = np.where(theta == 0.0, math.pi, theta)
        safe_wd = np.where(wd > 0.0, wd, 1.0)
        under = np.where(theta < math.pi, theta / safe_wd, math.pi / safe_wd)
        # theta / wd -> alpha / beta as wd -> 0 when alpha / beta > 0: take that limit where wd is negligible
        ratio = alpha / beta
        tiny = wd * np.abs(ratio) < NEGLIGIBLE_PHASE
        under = np.where(tiny & (ratio > 0.0), ratio, under)
        z = wp * ratio
        safe_z = np.where((z > 0.0) & (z < 1.0), z, 0.5)
        over = np.where((ratio > 0.0) & (z < 1.0), ratio * np.where(z > 0.0, np.arctanh(safe_z) / safe_z, 1.0), np.inf)
    time = np.where(q > 0.0, under, over)
    return np.where(np.isfinite(time) & (time > 0.0), time, np.inf)


def peak_speeds(duration_s: float, x0: npt.ArrayLike, v0: npt.ArrayLike, gamma: npt.ArrayLike, w0: npt.ArrayLike) -> np.ndarray:
    """Largest ``|v(t)|`` [m/s] over ``[0, duration_s]`` of the free motion of each system (1-D arrays).

    The speed's envelope only decays, so the peak is at t = 0, at the first extremum of v (if it comes before
    ``duration_s``) or, if none does, at the end: the closed form at those three times, exactly.
    """
    x0, v0, gamma, w0 = (np.atleast_1d(np.asarray(a, dtype=np.float64)) for a in (x0, v0, gamma, w0))
    first = np.minimum(speed_extremum_time(x0, v0, gamma, w0), duration_s)
    times = np.stack([np.zeros_like(first), first, np.full_like(first, duration_s)], axis=1)
    speeds = np.abs(free_motion(times, x0[:, None], v0[:, None], gamma[:, None], w0[:, None])[1])
    peaks: np.ndarray = np.nanmax(speeds, axis=1)
    return peaks
