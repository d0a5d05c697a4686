"""Every method a run may name: the integrators of the registry and the two truths they are measured against.

``exact`` is the drag law's closed form; ``reference`` is DOP853 at ``rtol = 1e-12`` (Radau where the
system is too stiff for an explicit method), the truth where there is no closed form; for a force with
kinks in v it is restarted at every kink, at ``rtol = 5e-14``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from app import solver

EXACT = "exact"
REFERENCE = "reference"
TRUTHS = (EXACT, REFERENCE)
REFERENCE_RTOL = 1e-12  # the reference is 10^6 times tighter than the default tolerance
REFERENCE_ATOL_FRACTION = 1e-12  # absolute tolerance relative to the amplitude (and w0 times it for v)
# A force with kinks in v gets a reference restarted at each kink (no step straddles one), which converges
# further: at rtol 5e-14 and atol 1e-15 of the amplitude it follows a kinked law's piecewise closed form to
# 5e-14 of the amplitude (tests/test_reference.py); tighter, DOP853's own rounding governs.
RESTARTED_REFERENCE_RTOL = 5e-14
RESTARTED_REFERENCE_ATOL_FRACTION = 1e-15

MethodKind = Literal["fixed_step", "adaptive", "closed_form", "reference"]
METHOD_KINDS: dict[MethodKind, str] = {
    "fixed_step": "fixed step",
    "adaptive": "adaptive",
    "closed_form": "closed form",
    "reference": "reference",
}
"""Each kind of method and how it reads."""


@dataclass(frozen=True)
class MethodInfo:
    """What the API and the page say about a method."""

    name: str
    label: str
    kind: MethodKind
    implicit: bool
    order: int | None
    evaluations_per_step: int | None
    description: str


def method_names() -> tuple[str, ...]:
    """The names a request may give, integrators in registry order, then the truths."""
    return (*solver.METHODS, *TRUTHS)


def integrator_names() -> tuple[str, ...]:
    """The integrators alone (what a study can run)."""
    return tuple(solver.METHODS)


def method_catalog() -> list[MethodInfo]:
    """Every method with its kind, order, cost and purpose."""
    catalog = [
        MethodInfo(m.name, m.label, m.kind, m.implicit, m.order, m.evaluations_per_step or None, m.description)
        for m in solver.METHODS.values()
    ]
    catalog.append(
        MethodInfo(
            EXACT,
            "Exact",
            "closed_form",
            False,
            None,
            0,
            "The closed-form solution (drag laws that have one): the truth every method is measured against.",
        )
    )
    catalog.append(
        MethodInfo(
            REFERENCE,
            "Reference",
            "reference",
            False,
            None,
            None,
            f"DOP853 at rtol {REFERENCE_RTOL:g}: the truth where no closed form exists (nonlinear drag).",
        )
    )
    return catalog
