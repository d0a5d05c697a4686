"""Fluid properties at a temperature: CoolProp's reference correlations, or the table's one point.

A fluid of the table carries a property model (``model`` in ``app/fluids.json``):

* ``coolprop``: viscosity and density at one atmosphere from CoolProp's low-level ``AbstractState``
  (I. H. Bell, J. Wronski, S. Quoilin and V. Lemort, Ind. Eng. Chem. Res. 53, 2498 (2014)), the
  equation of state and viscosity correlation CoolProp holds for the fluid (its BibTeX keys are part of
  the model's source). Valid in the phase the table names at one atmosphere: a liquid from CoolProp's
  lowest temperature (the triple point) to the boiling point, a gas from the boiling (or, for carbon
  dioxide, the sublimation) point to CoolProp's highest temperature.
* ``fixed_point``: the table's value at its own temperature only, until the fluid has a model.

CoolProp is imported on the first lookup, not with this module (it costs about 0.7 s); lookups are
cached in a bounded LRU, and one lock serialises the ``AbstractState`` objects (they are not thread-safe).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import Any

ONE_ATMOSPHERE_PA = 101_325.0
KELVIN_OFFSET = 273.15
RANGE_ROUNDING_SLACK = 1e-6  # of the last stated digit: float noise in a converted temperature is not a digit
RANGE_DIGITS = 1e4  # ranges are stated to 0.1 mK, rounded inward so that both ends stay in the phase
PROPERTY_CACHE_ENTRIES = 4096  # distinct (fluid, temperature) lookups kept: about 1 MB; float keys must not grow without bound
MAX_TEMPERATURE_C = 1000.0  # a gas's model is offered up to here: far beyond a lab, within every CoolProp correlation used
CO2_SUBLIMATION_C = -78.464  # CO2 at one atmosphere is a gas above its sublimation point (Span and Wagner 1996)
# A bound applied to every CoolProp viscosity correlation used here, in the liquid or the dilute gas at one atmosphere;
# each correlation's own paper (its key is in the source) states its uncertainty region by region.
COOLPROP_VISCOSITY_UNCERTAINTY = 0.03
COOLPROP_DENSITY_UNCERTAINTY = 0.002
COOLPROP_REFERENCE = "CoolProp 7 (I. H. Bell et al., Ind. Eng. Chem. Res. 53, 2498 (2014)) at 101.325 kPa"

_lock = threading.RLock()  # re-entered: a lookup reads the (cached) range under the same lock
_states: dict[str, Any] = {}


class TemperatureRangeError(ValueError):
    """A temperature outside a fluid's model, with the range that is allowed and why."""

    def __init__(self, fluid_id: str, low_c: float, high_c: float, why: str) -> None:
        super().__init__(f"{fluid_id}: allowed {low_c:.6g} <= temperature_c <= {high_c:.6g} ({why})")
        self.low_c, self.high_c, self.why = low_c, high_c, why


def _coolprop() -> Any:
    """CoolProp's high-level module, imported on first use (0.7 s)."""
    import importlib

    return importlib.import_module("CoolProp.CoolProp")


def _state(fluid: str) -> Any:
    state = _states.get(fluid)
    if state is None:
        from CoolProp import AbstractState

        state = _states[fluid] = AbstractState("HEOS", fluid)
    return state


@dataclass(frozen=True)
class CoolPropModel:
    """A CoolProp fluid in one phase at one atmosphere."""

    fluid: str
    phase: str  # "liquid" or "gas"

    @property
    def kind(self) -> str:
        return "coolprop"

    @property
    def source(self) -> str:
        """CoolProp and the keys of the correlations it uses for this fluid."""
        return _sources(self.fluid)

    @property
    def range_c(self) -> tuple[float, float]:
        """``(lowest, highest)`` temperature [deg C] of this phase at one atmosphere within CoolProp's range."""
        return _range(self.fluid, self.phase)

    def properties(self, temperature_c: float) -> tuple[float, float]:
        """``(viscosity [Pa s], density [kg/m^3])`` at ``temperature_c``; refuses a temperature outside :attr:`range_c`."""
        low, high = self.range_c
        if not low <= temperature_c <= high:
            boundary = "boiling point" if self.phase == "liquid" else "condensation point"
            why = f"{self.phase} at one atmosphere: from {'its triple point' if self.phase == 'liquid' else 'its ' + boundary}"
            why += f" to {'its boiling point' if self.phase == 'liquid' else f'{MAX_TEMPERATURE_C:g} deg C'}"
            raise TemperatureRangeError(self.fluid, low, high, why)
        return _lookup(self.fluid, self.phase, float(temperature_c))


@dataclass(frozen=True)
class IncompressibleModel:
    """A CoolProp incompressible liquid: a solution at a fixed mass fraction, from a fit to its reference's data."""

    fluid: str  # CoolProp's incompressible name, e.g. "MITSW"
    mass_fraction: float
    highest_c: float  # the table's upper limit (the fit knows no phase: it stays below the boiling point)
    reference: str

    @property
    def kind(self) -> str:
        return "coolprop_incompressible"

    @property
    def phase(self) -> str:
        return "liquid"

    @property
    def source(self) -> str:
        return f"{COOLPROP_REFERENCE}: incompressible model {self.fluid} at mass fraction {self.mass_fraction:g}, after {self.reference}"

    @property
    def range_c(self) -> tuple[float, float]:
        low, high = _incompressible_range(self.fluid, self.mass_fraction)
        return low, min(high, self.highest_c)

    def properties(self, temperature_c: float) -> tuple[float, float]:
        """``(viscosity [Pa s], density [kg/m^3])`` at ``temperature_c``; refuses a temperature outside :attr:`range_c`."""
        low, high = self.range_c
        if not low <= temperature_c <= high:
            raise TemperatureRangeError(self.fluid, low, high, "the fit's range, liquid and below the boiling point at one atmosphere")
        return _incompressible_lookup(self.fluid, self.mass_fraction, float(temperature_c))


def _incompressible_state(fluid: str, mass_fraction: float) -> Any:
    key = f"INCOMP::{fluid}[{mass_fraction!r}]"
    state = _states.get(key)
    if state is None:
        from CoolProp import AbstractState

        state = _states[key] = AbstractState("INCOMP", fluid)
        state.set_mass_fractions([mass_fraction])
    return state


@cache  # one entry per (fluid, fraction) of the table
def _incompressible_range(fluid: str, mass_fraction: float) -> tuple[float, float]:
    with _lock:
        state = _incompressible_state(fluid, mass_fraction)
        return state.Tmin() - KELVIN_OFFSET, state.Tmax() - KELVIN_OFFSET


@lru_cache(maxsize=PROPERTY_CACHE_ENTRIES)
def _incompressible_lookup(fluid: str, mass_fraction: float, temperature_c: float) -> tuple[float, float]:
    cp = _coolprop()
    with _lock:
        state = _incompressible_state(fluid, mass_fraction)
        state.update(cp.PT_INPUTS, ONE_ATMOSPHERE_PA, temperature_c + KELVIN_OFFSET)
        return float(state.viscosity()), float(state.rhomass())


@cache  # one entry per CoolProp fluid name (a handful)
def _sources(fluid: str) -> str:
    with _lock:
        state = _state(fluid)
        keys = [state.fluid_param_string(f"BibTeX-{what}") for what in ("EOS", "VISCOSITY")]
    return f"{COOLPROP_REFERENCE}: equation of state {keys[0]}, viscosity {keys[1]}"


@cache  # one entry per (fluid, phase)
def _range(fluid: str, phase: str) -> tuple[float, float]:
    cp = _coolprop()
    with _lock:
        state = _state(fluid)
        t_min, t_max = state.Tmin() - KELVIN_OFFSET, min(state.Tmax() - KELVIN_OFFSET, MAX_TEMPERATURE_C)
        if fluid == "CarbonDioxide":
            boundary = CO2_SUBLIMATION_C  # below the triple-point pressure: no liquid, no boiling point
        else:
            state.update(cp.PQ_INPUTS, ONE_ATMOSPHERE_PA, 0.0)
            boundary = state.T() - KELVIN_OFFSET
    low, high = (t_min, boundary) if phase == "liquid" else (boundary, t_max)
    slack = RANGE_ROUNDING_SLACK  # CoolProp's 273.16 K comes back as 0.010000000000048 deg C: that is 0.01
    return math.ceil(low * RANGE_DIGITS - slack) / RANGE_DIGITS, math.floor(high * RANGE_DIGITS + slack) / RANGE_DIGITS


@lru_cache(maxsize=PROPERTY_CACHE_ENTRIES)
def _lookup(fluid: str, phase: str, temperature_c: float) -> tuple[float, float]:
    cp = _coolprop()
    with _lock:
        state = _state(fluid)
        boiling = None if fluid == "CarbonDioxide" else _range(fluid, "liquid")[1]
        if boiling is not None and math.isclose(temperature_c, boiling, abs_tol=1e-9):
            state.update(cp.PQ_INPUTS, ONE_ATMOSPHERE_PA, 0.0 if phase == "liquid" else 1.0)  # the saturated phase itself
        else:
            state.update(cp.PT_INPUTS, ONE_ATMOSPHERE_PA, temperature_c + KELVIN_OFFSET)
        return float(state.viscosity()), float(state.rhomass())


def property_cache_entries() -> int:
    """How many temperature lookups the LRUs hold now (neither holds more than :data:`PROPERTY_CACHE_ENTRIES`)."""
    return max(_lookup.cache_info().currsize, _incompressible_lookup.cache_info().currsize)
