"""A run, its warnings, the studies and the work budgets: the physical model solved by the integrators.

This layer joins :mod:`app.model` (what is solved) and :mod:`app.solver` (how), bounds the work
before it starts and says in plain sentences what a user should know about an answer. It knows
nothing of HTTP; refusals are :class:`app.simulation.errors.RefusedError`, naming a request field.
"""
