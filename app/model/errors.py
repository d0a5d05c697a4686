"""Domain errors of the physical model; the web layer maps them to request fields."""

from __future__ import annotations


class ModelError(ValueError):
    """The model cannot give what was asked: ``quantity`` names the model input or output concerned."""

    def __init__(self, quantity: str, message: str) -> None:
        super().__init__(message)
        self.quantity = quantity
        self.message = message


class NoClosedFormError(ModelError):
    """The motion under this drag law has no closed-form solution."""

    def __init__(self, law: str) -> None:
        super().__init__("exact", f"drag={law} has no closed form")
        self.law = law
