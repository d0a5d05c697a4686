"""Walls and containers: how a boundary near the sphere raises its creeping-flow (Stokes) drag.

Each kind is one entry of :data:`CONTAINERS`: a factor ``K >= 1`` on ``6 pi eta r`` as a function of the
sphere's radius ``r`` and the container's size, with its reference and where it holds. All three are
creeping-flow results (Re << 1) for a sphere that translates without rotating.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

CONTACT_GAP_FRACTION = 0.1  # a gap below 0.1 r: lubrication and surface roughness govern, the formulas' smooth sphere fails
# Faxen's series and Goldman, Cox and Brenner's asymptote meet at gap = 0.0344 r (K = 2.82): the wall's
# factor is continuous, within 6 % of O'Neill's exact solution everywhere and 1 % beyond h = 2 r (tested).
WALL_CONTACT_SWITCH = 0.034382188652420806
HABERMAN_SAYRE_MAX_RATIO = 0.8  # r/R where Haberman and Sayre's formula has been compared with measurements


class Container(ABC):
    """A boundary of the fluid: its name, what its size means, and the factor it puts on Stokes drag."""

    name: ClassVar[str]
    label: ClassVar[str]
    size_field: ClassVar[str | None]
    """The request field that gives the container's size [m]; None for the unbounded fluid."""
    size_description: ClassVar[str]
    reference: ClassVar[str]

    @abstractmethod
    def correction(self, radius_m: float, size_m: float) -> float:
        """``K``: the drag is ``K x 6 pi eta r v`` (1 in an unbounded fluid)."""

    def gap_m(self, radius_m: float, size_m: float) -> float:
        """The narrowest fluid gap between sphere and boundary [m] (infinite when unbounded)."""
        return size_m - radius_m

    def out_of_range(self, radius_m: float, size_m: float) -> str | None:
        """Why the factor is unreliable for this size, or None."""
        if self.gap_m(radius_m, size_m) < CONTACT_GAP_FRACTION * radius_m:
            return (
                f"the gap to the {self.label.lower()} is under {CONTACT_GAP_FRACTION:g} of the radius, where lubrication and "
                "surface roughness govern"
            )
        return None


class Unbounded(Container):
    """No boundary near the sphere."""

    name = "none"
    label = "Unbounded fluid"
    size_field = None
    size_description = ""
    reference = ""

    def correction(self, radius_m: float, size_m: float) -> float:  # noqa: ARG002
        return 1.0

    def gap_m(self, radius_m: float, size_m: float) -> float:  # noqa: ARG002
        return math.inf


class PlaneWall(Container):
    """A plane wall at distance ``h`` from the sphere's centre, the motion parallel to it.

    Far from it Faxen's series in ``kappa = r/h`` (H. Faxen, Ann. Phys. 373, 89 (1922); J. Happel and
    H. Brenner, *Low Reynolds Number Hydrodynamics*, Prentice-Hall 1965, eq. 7-4.39),
    ``K = 1 / (1 - 9/16 kappa + 1/8 kappa^3 - 45/256 kappa^4 - 1/16 kappa^5)``; near contact Goldman, Cox and
    Brenner's asymptote in the gap ``delta = h - r``, ``K = -(8/15) ln(delta/r) + 0.9588`` (A. J. Goldman,
    R. G. Cox and H. Brenner, Chem. Eng. Sci. 22, 637 (1967)).
    """

    name = "wall"
    label = "Plane wall"
    size_field = "wall_distance_m"
    size_description = "distance from the sphere's centre to the wall"
    reference = (
        "H. Faxen, Ann. Phys. 373, 89 (1922), as in J. Happel and H. Brenner, Low Reynolds Number Hydrodynamics (1965), eq. 7-4.39; "
        "near contact A. J. Goldman, R. G. Cox and H. Brenner, Chem. Eng. Sci. 22, 637 (1967)"
    )

    def correction(self, radius_m: float, size_m: float) -> float:
        gap = (size_m - radius_m) / radius_m
        if gap < WALL_CONTACT_SWITCH:
            return -8.0 / 15.0 * math.log(gap) + 0.9588
        kappa = radius_m / size_m
        return 1.0 / (1.0 - 9.0 / 16.0 * kappa + kappa**3 / 8.0 - 45.0 / 256.0 * kappa**4 - kappa**5 / 16.0)


class CylindricalTank(Container):
    """A sphere on the axis of a cylinder of inner radius ``R``, moving along the axis.

    ``K = (1 - 0.75857 lambda^5) / (1 - 2.1050 lambda + 2.0865 lambda^3 - 1.7068 lambda^5 + 0.72603 lambda^6)``,
    ``lambda = r/R`` (W. L. Haberman and R. M. Sayre, David Taylor Model Basin Report 1143 (1958)).
    """

    name = "cylinder"
    label = "Cylindrical tank"
    size_field = "container_radius_m"
    size_description = "inner radius of the tank, the sphere on its axis"
    reference = "W. L. Haberman and R. M. Sayre, David Taylor Model Basin Report 1143 (1958)"

    def correction(self, radius_m: float, size_m: float) -> float:
        lam = radius_m / size_m
        return (1.0 - 0.75857 * lam**5) / (1.0 - 2.1050 * lam + 2.0865 * lam**3 - 1.7068 * lam**5 + 0.72603 * lam**6)

    def out_of_range(self, radius_m: float, size_m: float) -> str | None:
        near = super().out_of_range(radius_m, size_m)
        if near is None and radius_m / size_m > HABERMAN_SAYRE_MAX_RATIO:
            return f"the sphere fills more than {HABERMAN_SAYRE_MAX_RATIO:g} of the tank's radius, beyond where the formula was tested"
        return near


CONTAINERS: dict[str, Container] = {c.name: c for c in (Unbounded(), PlaneWall(), CylindricalTank())}
"""Every kind of boundary by name: the source of the API's ``container`` choices."""


@dataclass(frozen=True)
class Placement:
    """A container and its size [m] (None for the unbounded fluid)."""

    container: Container
    size_m: float | None = None

    def correction(self, radius_m: float) -> float:
        """The factor on Stokes drag for a sphere of ``radius_m``."""
        return 1.0 if self.size_m is None else self.container.correction(radius_m, self.size_m)

    def gap_m(self, radius_m: float) -> float:
        """The narrowest gap [m] (infinite when unbounded)."""
        return math.inf if self.size_m is None else self.container.gap_m(radius_m, self.size_m)

    def out_of_range(self, radius_m: float) -> str | None:
        """Why the factor is unreliable here, or None."""
        return None if self.size_m is None else self.container.out_of_range(radius_m, self.size_m)


UNBOUNDED = Placement(CONTAINERS["none"])
