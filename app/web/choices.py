"""Request fields whose choices come from a registry (drag laws, methods), read when validating and when documenting.

A registry choice (``Annotated[str, NAME, RegistryChoice(...)]``) is a string that must be one of
``names()`` at validation time; its JSON schema lists the names as an ``enum`` whenever a schema is
generated, so a law registered before an app is built appears in that app's OpenAPI document and page
with no other edit.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Annotated, Any

from pydantic import GetCoreSchemaHandler, GetJsonSchemaHandler, StringConstraints
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import PydanticCustomError, core_schema

MAX_NAME_LENGTH = 64  # longer than any registered name; a longer string is refused before any lookup
IDENTIFIER_PATTERN = r"^[a-z0-9_]+$"  # how every name of a registry or of the fluid table is spelled


class RegistryChoice:
    """Pydantic metadata: the value must be in ``names()``; the refusal says where the choices are listed."""

    def __init__(self, names: Callable[[], Iterable[str]], what: str, listed_at: str) -> None:
        self.names = names
        self.what = what
        self.listed_at = listed_at

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> core_schema.CoreSchema:
        def check(value: str) -> str:
            if value not in tuple(self.names()):
                raise PydanticCustomError(
                    "choice", "unknown {what}; allowed: the names listed at {listed_at}", {"what": self.what, "listed_at": self.listed_at}
                )
            return value

        return core_schema.no_info_after_validator_function(check, handler(source))

    def __get_pydantic_json_schema__(self, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler) -> JsonSchemaValue:
        json_schema = handler(schema)
        json_schema.pop("pattern", None)
        json_schema["enum"] = list(self.names())
        return json_schema


NAME = StringConstraints(max_length=MAX_NAME_LENGTH, pattern=IDENTIFIER_PATTERN)
"""How every name of a registry or of the fluid table is spelled; with a :class:`RegistryChoice`, a registry's field."""

Identifier = Annotated[str, NAME]
"""A name spelled as registries and the fluid table spell them (lower case, digits, underscores)."""
