"""viscospring: a sphere on a spring in a viscous fluid, solved several ways side by side."""

__version__ = "0.2.0"
