"""Published property correlations for the fluids CoolProp does not model, in the protocol of
:class:`app.model.properties.PropertyModel`.

* :class:`GlycerolWaterModel`: glycerol and its aqueous solutions over 0-100 deg C and the whole mass-fraction
  range; viscosity from N.-S. Cheng, Ind. Eng. Chem. Res. 47, 3285-3288 (2008), density from A. Volk and
  C. J. Kahler, Exp. Fluids 59, 75 (2018).
* :class:`CorrelationModel`: a fluid of fixed composition whose viscosity and density follow a named form
  (:data:`VISCOSITY_FORMS`, :data:`DENSITY_FORMS`) with coefficients fitted by the source the table cites.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from app.model.properties import KELVIN_OFFSET, Phase

MPA_S = 1e-3  # Cheng's viscosities are in mPa s

GLYCEROL_WATER_RANGE_C = (0.0, 100.0)  # the range of Cheng's fit (and of the data of Segur and Oberstar it reproduces)
GLYCEROL_WATER_FRACTIONS = (0.0, 1.0)
# Cheng states no figure; against the data of Segur and Oberstar (1951) the fit is within 2 % at most points and
# 4 % for anhydrous glycerol at 25 deg C: the bound stated here is 5 %. Volk and Kahler state 0.07 % at 15-30 deg C
# and expect their model to hold over 0-100 deg C: 0.1 % here.
GLYCEROL_WATER_VISCOSITY_UNCERTAINTY = 0.05
GLYCEROL_WATER_DENSITY_UNCERTAINTY = 0.001
CHENG = "N.-S. Cheng, Ind. Eng. Chem. Res. 47, 3285-3288 (2008)"
VOLK_KAHLER = "A. Volk and C. J. Kahler, Exp. Fluids 59, 75 (2018)"


def water_viscosity_cheng_pa_s(temperature_c: float) -> float:
    """Water's viscosity in Cheng's fit: ``mu_w = 1.790 exp((-1230 - T) T / (36100 + 360 T))`` mPa s, T in deg C."""
    t = temperature_c
    return 1.790 * math.exp((-1230.0 - t) * t / (36100.0 + 360.0 * t)) * MPA_S


def glycerol_viscosity_cheng_pa_s(temperature_c: float) -> float:
    """Glycerol's viscosity in Cheng's fit: ``mu_g = 12100 exp((-1233 + T) T / (9900 + 70 T))`` mPa s, T in deg C."""
    t = temperature_c
    return 12100.0 * math.exp((-1233.0 + t) * t / (9900.0 + 70.0 * t)) * MPA_S


def glycerol_water_viscosity_pa_s(temperature_c: float, mass_fraction: float) -> float:
    """Cheng's mixing rule ``mu = mu_w^alpha mu_g^(1 - alpha)`` with
    ``alpha = 1 - c + a b c (1 - c) / (a c + b (1 - c))``, ``a = 0.705 - 0.0017 T``, ``b = (4.9 + 0.036 T) a^2.5``
    (c: glycerol mass fraction, T in deg C)."""
    t, c = temperature_c, mass_fraction
    a = 0.705 - 0.0017 * t
    b = (4.9 + 0.036 * t) * a**2.5
    alpha = 1.0 - c + a * b * c * (1.0 - c) / (a * c + b * (1.0 - c))
    viscosity: float = water_viscosity_cheng_pa_s(t) ** alpha * glycerol_viscosity_cheng_pa_s(t) ** (1.0 - alpha)
    return viscosity


def glycerol_water_density_kg_m3(temperature_c: float, mass_fraction: float) -> float:
    """Volk and Kahler's density: the ideal mixture of ``rho_g = 1273 - 0.612 T`` and
    ``rho_w = 1000 (1 - |(T - 3.98) / 615|^1.71)``, contracted by ``1 + kappa sin(c^1.31 pi)^0.81`` with
    ``kappa = 1.78e-6 T^2 - 1.82e-4 T + 1.41e-2`` (T in deg C, densities in kg/m^3)."""
    t, c = temperature_c, mass_fraction
    rho_g = 1273.0 - 0.612 * t
    rho_w = 1000.0 * (1.0 - abs((t - 3.98) / 615.0) ** 1.71)
    kappa = 1.78e-6 * t * t - 1.82e-4 * t + 1.41e-2
    ideal = rho_g * rho_w / (rho_w * c + rho_g * (1.0 - c))
    density: float = (1.0 + kappa * math.sin(c**1.31 * math.pi) ** 0.81) * ideal
    return density


@dataclass(frozen=True)
class GlycerolWaterModel:
    """Glycerol-water at one atmosphere (Cheng 2008; Volk and Kahler 2018). ``fixed_fraction``: a fluid of that
    composition (pure glycerol: 1), which then refuses a mass fraction; None: the mixture, any fraction."""

    fixed_fraction: float | None = None
    phase: Phase = "liquid"
    viscosity_uncertainty: float = GLYCEROL_WATER_VISCOSITY_UNCERTAINTY
    density_uncertainty: float = GLYCEROL_WATER_DENSITY_UNCERTAINTY

    @property
    def kind(self) -> str:
        return "glycerol_water"

    @property
    def source(self) -> str:
        return f"viscosity: {CHENG}; density: {VOLK_KAHLER}"

    @property
    def fraction_range(self) -> tuple[float, float] | None:
        return None if self.fixed_fraction is not None else GLYCEROL_WATER_FRACTIONS

    def temperature_range_c(self, mass_fraction: float | None) -> tuple[float, float]:  # noqa: ARG002 (the protocol's)
        return GLYCEROL_WATER_RANGE_C

    def range_reason(self) -> str:
        return "the range of the correlations and their data: liquid, 0 to 100 deg C"

    def properties(self, temperature_c: float, mass_fraction: float | None) -> tuple[float, float]:
        c = self.fixed_fraction if self.fixed_fraction is not None else mass_fraction
        assert c is not None, "a mixture's properties depend on its mass fraction"
        return glycerol_water_viscosity_pa_s(temperature_c, c), glycerol_water_density_kg_m3(temperature_c, c)


# --- Fluids of fixed composition: a named form and the source's coefficients ----------------------------


LN10 = math.log(10.0)


def _viswanath_natarajan_3(c: Sequence[float], t_k: float) -> float:
    """Viswanath and Natarajan's three-term form: ``log10(eta / mPa s) = A + B / (C - T)``, T in K (a Vogel form)."""
    return math.exp((c[0] + c[1] / (c[2] - t_k)) * LN10) * 1e-3


def _andrade_mpa_s(c: Sequence[float], t_k: float) -> float:
    """Andrade: ``ln(eta / mPa s) = A + B / T``, T in K."""
    return math.exp(c[0] + c[1] / t_k) * 1e-3


def _vogel(c: Sequence[float], t_k: float) -> float:
    """Vogel-Fulcher-Tammann: ``ln(eta / Pa s) = A + B / (T - C)``, T in K."""
    return math.exp(c[0] + c[1] / (t_k - c[2]))


def _power(c: Sequence[float], t_k: float) -> float:
    """Viswanath and Natarajan's two-term exponential form: ``eta = A T^B`` [Pa s], T in K."""
    viscosity: float = c[0] * t_k ** c[1]
    return viscosity


def _dippr101(c: Sequence[float], t_k: float) -> float:
    """DIPPR equation 101: ``eta = exp(A + B / T + C ln T + D T^E)`` [Pa s], T in K."""
    return math.exp(c[0] + c[1] / t_k + c[2] * math.log(t_k) + c[3] * t_k ** c[4])


def _linear_density(c: Sequence[float], t_k: float) -> float:
    """Linear in temperature: ``rho = A + B t`` [kg/m^3], t in deg C (B = 0: a density held constant)."""
    return c[0] + c[1] * (t_k - KELVIN_OFFSET)


def _dippr105(c: Sequence[float], t_k: float) -> float:
    """DIPPR equation 105: ``rho = M A / B^(1 + (1 - T / C)^D)`` [kg/m^3], A in kmol/m^3, T in K, M in kg/kmol."""
    density: float = c[4] * c[0] / c[1] ** (1.0 + (1.0 - t_k / c[2]) ** c[3])
    return density


Form = Callable[[Sequence[float], float], float]
VISCOSITY_FORMS: dict[str, tuple[Form, int]] = {
    "viswanath_natarajan_3": (_viswanath_natarajan_3, 3),
    "andrade_mpa_s": (_andrade_mpa_s, 2),
    "vogel": (_vogel, 3),
    "power": (_power, 2),
    "dippr101": (_dippr101, 5),
}
DENSITY_FORMS: dict[str, tuple[Form, int]] = {"linear": (_linear_density, 2), "dippr105": (_dippr105, 5)}


@dataclass(frozen=True)
class CorrelationModel:
    """A fluid of fixed composition: viscosity and density as named forms of temperature, each with its source."""

    viscosity_form: str
    viscosity_coefficients: tuple[float, ...]
    viscosity_reference: str
    density_form: str
    density_coefficients: tuple[float, ...]
    density_reference: str
    range_c: tuple[float, float]
    viscosity_uncertainty: float
    density_uncertainty: float
    phase: Phase = "liquid"
    fraction_range: None = None

    def __post_init__(self) -> None:
        for name, forms, form, coefficients in (
            ("viscosity", VISCOSITY_FORMS, self.viscosity_form, self.viscosity_coefficients),
            ("density", DENSITY_FORMS, self.density_form, self.density_coefficients),
        ):
            if form not in forms:
                raise ValueError(f"unknown {name} form {form!r}; known: {', '.join(forms)}")
            if len(coefficients) != forms[form][1]:
                raise ValueError(f"the {name} form {form!r} takes {forms[form][1]} coefficients, not {len(coefficients)}")

    @property
    def kind(self) -> str:
        return "correlation"

    @property
    def source(self) -> str:
        viscosity = f"{self.viscosity_form} form, {self.viscosity_reference}"
        return f"viscosity: {viscosity}; density: {self.density_form} form, {self.density_reference}"

    def temperature_range_c(self, mass_fraction: float | None = None) -> tuple[float, float]:  # noqa: ARG002 (the protocol's)
        return self.range_c

    def range_reason(self) -> str:
        return "the temperatures the correlation's data cover, liquid at one atmosphere"

    def properties(self, temperature_c: float, mass_fraction: float | None = None) -> tuple[float, float]:  # noqa: ARG002
        t_k = temperature_c + KELVIN_OFFSET
        viscosity = VISCOSITY_FORMS[self.viscosity_form][0](self.viscosity_coefficients, t_k)
        density = DENSITY_FORMS[self.density_form][0](self.density_coefficients, t_k)
        return viscosity, density
