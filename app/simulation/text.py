"""How numbers are written in warnings and refusals."""

from __future__ import annotations

import math

from app.model.drag.base import number

__all__ = ["g", "number", "sci"]


def g(value: float) -> str:
    """Three significant figures."""
    return f"{value:.3g}"


def sci(value: float) -> str:
    """Two significant figures in scientific notation without padding: ``4.5e4``, ``1.0e7``."""
    if not math.isfinite(value):
        return "infinite"
    mantissa, exponent = f"{value:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"
