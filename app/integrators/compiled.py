"""How a problem reaches the integrators, and how their loops are compiled for it.

A second-order system ``x'' = a(t, x, v; p)`` (state ``y = [x, v]``: metres, metres per second,
seconds for ``t``) enters as :class:`Dynamics`: a key and a plain Python function
``a(t_s, x_m, v_m_per_s, params) -> a_m_per_s2`` that numba can compile, with a ``float64``
parameter array whose layout only the problem knows.

A system with memory adds auxiliary first-order states ``z`` (a history force written as a sum of
decaying modes): then ``a(t, x, v, z, params)`` and ``auxiliary(t, x, v, a, z, params, dz)``, which
writes ``dz/dt`` into ``dz``, so the state is ``[x, v, z_1 .. z_m]``. The integrators know only that
shape, never what the states mean.

Every integrator loop is written once, as a *template* that calls the module-level name
``ACCELERATION``. :func:`specialise` compiles a copy of the template in which that name is the
problem's own compiled acceleration, so numba sees a direct call and inlines it (a first-class
function pointer cannot be inlined: measured 30 ns against 23 ns a classic RK4 step here). Numba's
on-disk cache files a kernel under its qualified name; each copy is named after the template, the
problem's key and a digest of the acceleration's bytecode, so two problems never share a cache
entry (the cache would otherwise hand the second problem the first one's code) and an edited
acceleration is compiled afresh. Nothing is compiled at import: the first call compiles, or loads
from the cache.
"""

from __future__ import annotations

import hashlib
import logging
import marshal
import pickle
import tempfile
import threading
import types as pytypes
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Protocol

import numba as nb
import numpy as np
import numpy.typing as npt
from numba import config, types

ACCELERATION_SIGNATURE = types.float64(types.float64, types.float64, types.float64, types.float64[::1])
"""``a(t_s, x_m, v_m_per_s, params) -> a_m_per_s2``: how a memoryless problem enters."""
MEMORY_ACCELERATION_SIGNATURE = types.float64(types.float64, types.float64, types.float64, types.float64[::1], types.float64[::1])
"""``a(t_s, x_m, v_m_per_s, z, params) -> a_m_per_s2``: the acceleration of a system with auxiliary states ``z``."""
AUXILIARY_SIGNATURE = types.void(
    types.float64, types.float64, types.float64, types.float64, types.float64[::1], types.float64[::1], types.float64[::1]
)
"""``auxiliary(t_s, x_m, v_m_per_s, a_m_per_s2, z, params, dz)``: writes ``dz/dt`` of the auxiliary states into ``dz``."""

DIGEST_CHARS = 12  # 48 bits of SHA-256: no two accelerations of one installation collide

CACHE_DAMAGE = (EOFError, pickle.UnpicklingError, OSError)  # what a truncated or unreadable cache file raises on load
NO_LOCATOR = "no locator available"  # numba's words when no cache directory is writable
log = logging.getLogger("viscospring.kernels")

AccelerationFunction = Callable[..., float]
AuxiliaryFunction = Callable[..., None]
Kernel = Any
"""A numba dispatcher: called like the Python function it compiles; numba gives it no static type."""
FloatArray = npt.NDArray[np.float64]
"""A ``float64`` array as a kernel template takes it (its numba signature gives the dimensions and the layout)."""


class FloatVector(Protocol):
    """A ``float64[::1]`` as an acceleration reads and writes it: its size and its elements, floats.

    An ``NDArray[np.float64]`` is one; numpy's stubs type its elements as ``Any``, which this says more precisely.
    """

    @property
    def size(self) -> int: ...

    def __getitem__(self, index: int, /) -> float: ...

    def __setitem__(self, index: int, value: float, /) -> None: ...


@dataclass(frozen=True, eq=False)
class Dynamics:
    """``x'' = a(t, x, v; p)`` as the integrators see it: a name for its compiled kernels and the acceleration.

    With ``auxiliary`` the system has memory: ``x'' = a(t, x, v, z; p)`` and ``z' = auxiliary(t, x, v, a, z; p)``.
    ``key`` must be unique among problems and a valid Python identifier part (it names cache files).
    """

    key: str
    acceleration: AccelerationFunction
    auxiliary: AuxiliaryFunction | None = None

    @property
    def has_memory(self) -> bool:
        """Whether the system carries auxiliary states (and its acceleration reads them)."""
        return self.auxiliary is not None

    def __post_init__(self) -> None:
        if not self.key.isidentifier():
            raise ValueError(f"Dynamics key {self.key!r} must be an identifier: it names compiled kernels")

    @cached_property
    def digest(self) -> str:
        """A digest of the acceleration's bytecode, constants and the module-level numbers it reads.

        Numba freezes a global number into the compiled code, and the template's cache entry does not know
        the acceleration's module: a changed function, or a changed constant it reads, gets new kernels.
        """
        digest = hashlib.sha256()
        for function in (self.acceleration, self.auxiliary):
            if function is None:
                continue
            code, scope = function.__code__, function.__globals__
            frozen = sorted((name, repr(scope[name])) for name in code.co_names if isinstance(scope.get(name), int | float | bool | str))
            digest.update(marshal.dumps(code) + repr(frozen).encode())
        return digest.hexdigest()[:DIGEST_CHARS]

    @cached_property
    def compiled(self) -> Kernel:
        """The acceleration compiled for its signature (or loaded from numba's cache)."""
        return jit(self.acceleration, MEMORY_ACCELERATION_SIGNATURE if self.has_memory else ACCELERATION_SIGNATURE)

    @cached_property
    def compiled_auxiliary(self) -> Kernel:
        """The auxiliary states' derivative compiled for :data:`AUXILIARY_SIGNATURE`; only for a system with memory."""
        if self.auxiliary is None:
            raise TypeError(f"{self.key} has no auxiliary states")
        return jit(self.auxiliary, AUXILIARY_SIGNATURE)


def _fresh_cache_directory(reason: str) -> None:
    """Send numba's cache to a new private directory (one line in the log says why); what was there is left alone."""
    fresh = tempfile.mkdtemp(prefix="viscospring-numba-")
    where = getattr(config, "CACHE_DIR", "") or "beside the sources"  # numba's config module is untyped: set at its import
    log.warning("numba's kernel cache %s (%s); compiling into %s instead", where, reason, fresh)
    setattr(config, "CACHE_DIR", fresh)  # noqa: B010


def jit(function: Callable[..., Any], signature: Any) -> Kernel:
    """``function`` compiled for ``signature`` with the on-disk cache and the GIL released.

    A damaged cache file (truncated, unreadable) or a cache directory that cannot be written does
    not stop the service: numba is pointed at a fresh directory and the kernel compiled again.
    """
    try:
        return nb.njit(signature, cache=True, nogil=True)(function)
    except CACHE_DAMAGE as exc:
        _fresh_cache_directory(f"is damaged: {type(exc).__name__}: {exc}")
    except RuntimeError as exc:
        if NO_LOCATOR not in str(exc):
            raise
        _fresh_cache_directory("cannot be written")
    return nb.njit(signature, cache=True, nogil=True)(function)


def _unbound_acceleration(t: float, x: float, v: float, params: np.ndarray) -> float:
    raise NotImplementedError("a template runs only in a copy made by specialise()")


def _unbound_auxiliary(t: float, x: float, v: float, a: float, z: np.ndarray, params: np.ndarray, dz: np.ndarray) -> None:
    raise NotImplementedError("a template runs only in a copy made by specialise()")


ACCELERATION: AccelerationFunction = _unbound_acceleration
"""The name every template calls; :func:`specialise` binds it to a problem's acceleration."""
AUXILIARY: AuxiliaryFunction = _unbound_auxiliary
"""The name the templates for systems with memory call for ``dz/dt``; bound by :func:`specialise` too."""

_kernels: dict[tuple[str, str, str], Kernel] = {}
_lock = threading.Lock()


def specialise(template: Callable[..., Any], signature: Any, dynamics: Dynamics) -> Kernel:
    """``template`` compiled for ``signature`` with ``ACCELERATION`` bound to ``dynamics``; built once per process."""
    key = (template.__qualname__, dynamics.key, dynamics.digest)
    kernel = _kernels.get(key)
    if kernel is not None:
        return kernel
    with _lock:  # two request threads must not compile the same kernel twice
        kernel = _kernels.get(key)
        if kernel is None:
            name = f"{template.__name__}__{dynamics.key}__{dynamics.digest}"
            namespace = dict(template.__globals__)
            namespace["ACCELERATION"] = dynamics.compiled
            if dynamics.has_memory:
                namespace["AUXILIARY"] = dynamics.compiled_auxiliary
            copy = pytypes.FunctionType(template.__code__, namespace, name, template.__defaults__, template.__closure__)
            copy.__qualname__ = name
            copy.__doc__ = template.__doc__
            kernel = jit(copy, signature)
            _kernels[key] = kernel
    return kernel


def compiled_kernels() -> list[str]:
    """Names of the kernels built so far in this process (for the warm-up's report)."""
    return [f"{template}[{key}]" for template, key, _ in _kernels]
