"""How the free motion decays: the regimes of a damped oscillator, decided by the damping ratio zeta."""

from __future__ import annotations

from enum import StrEnum

from app.model.constants import ZETA_CRITICAL_REL_TOL, ZETA_UNDAMPED_TOL


class Regime(StrEnum):
    """Undamped (zeta = 0), underdamped (zeta < 1), critically damped (zeta = 1) or overdamped (zeta > 1)."""

    UNDAMPED = "undamped"
    UNDERDAMPED = "underdamped"
    CRITICALLY_DAMPED = "critically_damped"
    OVERDAMPED = "overdamped"

    @property
    def label(self) -> str:
        """How the regime reads in a sentence."""
        return self.value.replace("_", " ")

    @property
    def description(self) -> str:
        """What the motion does in this regime."""
        return _DESCRIPTIONS[self]

    @property
    def oscillates(self) -> bool:
        """Whether the free motion crosses equilibrium again and again."""
        return self in (Regime.UNDAMPED, Regime.UNDERDAMPED)

    @classmethod
    def of(cls, zeta: float) -> Regime:
        """The regime of damping ratio ``zeta``, with a relative tolerance on zeta = 1."""
        if zeta <= ZETA_UNDAMPED_TOL:
            return cls.UNDAMPED
        if abs(zeta - 1.0) <= ZETA_CRITICAL_REL_TOL:
            return cls.CRITICALLY_DAMPED
        return cls.UNDERDAMPED if zeta < 1.0 else cls.OVERDAMPED


_DESCRIPTIONS = {
    Regime.UNDAMPED: "No damping: the amplitude never decays.",
    Regime.UNDERDAMPED: "zeta < 1: it oscillates at wd = w0 sqrt(1 - zeta^2) inside an envelope e^(-gamma t).",
    Regime.CRITICALLY_DAMPED: "zeta = 1: the fastest return to rest without crossing equilibrium more than once.",
    Regime.OVERDAMPED: "zeta > 1: it creeps back without oscillating, at the slow root's rate.",
}
