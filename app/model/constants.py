"""Physical constants and thresholds of the model, each with its source or reason."""

from __future__ import annotations

STANDARD_GRAVITY_M_PER_S2 = 9.80665  # CGPM 1901 conventional value
GRAVITY_PRESETS_M_PER_S2 = {  # surface gravity, NASA planetary fact sheets
    "earth": ("Earth", STANDARD_GRAVITY_M_PER_S2),
    "moon": ("Moon", 1.62),
    "mars": ("Mars", 3.721),
    "jupiter": ("Jupiter", 24.79),
}
DRAG_CRISIS_REYNOLDS = 2e5  # a sphere's boundary layer turns turbulent; C_d falls about fourfold (Achenbach 1972)
ZETA_CRITICAL_REL_TOL = 1e-6  # |zeta - 1| below this is critical: inputs are not known better
ZETA_UNDAMPED_TOL = 1e-12  # a damping ratio below this does nothing over any allowed run
UNSTEADY_EFFECT_THRESHOLD = 0.1  # r/delta above this changes the Stokes drag by more than 10 % (Landau & Lifshitz 24.5)
