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

SPEED_SEARCH_SAMPLES = 513  # samples per grid when bracketing the peak speed; refined afterwards
SPEED_SEARCH_DECADES = 9  # the log-spaced grid reaches 1e-9 of the window, below any time scale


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


def peak_speeds(duration_s: float, x0: npt.ArrayLike, v0: npt.ArrayLike, gamma: npt.ArrayLike, w0: npt.ArrayLike) -> np.ndarray:
    """Largest ``|v(t)|`` [m/s] over ``[0, duration_s]`` of the free motion of each system (1-D arrays).

    The speed's envelope only decays, so the peak is at t = 0 or at the first extremum: within half
    a damped period, or at the one extremum of a non-oscillating motion. A linear and a log-spaced
    grid over that window bracket it; a parabola through the best sample and its neighbours gives a
    better time, where the exact speed is evaluated too.
    """
    x0, v0, gamma, w0 = (np.atleast_1d(np.asarray(a, dtype=np.float64)) for a in (x0, v0, gamma, w0))
    q = (w0 - gamma) * (w0 + gamma)
    wd = np.sqrt(np.maximum(q, 0.0))
    with np.errstate(divide="ignore"):
        window = np.where(wd > 0.0, np.minimum(duration_s, math.pi / np.where(wd > 0.0, wd, 1.0)), duration_s)
    unit = np.union1d(np.linspace(0.0, 1.0, SPEED_SEARCH_SAMPLES), np.geomspace(10.0**-SPEED_SEARCH_DECADES, 1.0, SPEED_SEARCH_SAMPLES))
    columns = (x0[:, None], v0[:, None], gamma[:, None], w0[:, None])
    t = window[:, None] * unit[None, :]
    speed = np.abs(free_motion(t, *columns)[1])
    rows = np.arange(x0.size)
    i = np.clip(np.argmax(speed, axis=1), 1, unit.size - 2)
    t0, t1, t2 = t[rows, i - 1], t[rows, i], t[rows, i + 1]
    y0, y1, y2 = speed[rows, i - 1], speed[rows, i], speed[rows, i + 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = (t0 - t1) * (t0 - t2) * (t1 - t2)
        a = (t2 * (y1 - y0) + t1 * (y0 - y2) + t0 * (y2 - y1)) / denominator
        b = (t2 * t2 * (y0 - y1) + t1 * t1 * (y2 - y0) + t0 * t0 * (y1 - y2)) / denominator
        vertex = np.clip(np.where(a < 0.0, -b / (2.0 * a), t1), t0, t2)
    vertex = np.where(np.isfinite(vertex), vertex, t1)
    at_vertex = np.abs(free_motion(vertex[:, None], *columns)[1][:, 0])
    return np.maximum(speed.max(axis=1), np.where(np.isfinite(at_vertex), at_vertex, 0.0))
