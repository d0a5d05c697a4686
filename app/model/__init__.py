"""The physical model: the sphere on its spring, the drag laws, the fluids, the closed-form motion.

Nothing here knows of the service's limits or of HTTP; impossible requests raise
:class:`app.model.errors.ModelError`, which the layers above map to request fields.
"""
