"""Integrators for second-order systems ``x'' = a(t, x, v)``: tableaus, compiled loops, SciPy's implicit methods.

Nothing here knows of springs, fluids or HTTP; :mod:`app.solver` is the face the other layers use.
"""
