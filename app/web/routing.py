"""The routes' JSON decoding: pydantic's parser, which reads NaN, Infinity and 1e400 as numbers so that the
request model refuses them *by field* ("mass_kg: Input should be a finite number"), and which turns any
undecodable body (not UTF-8, not JSON, an integer of thousands of digits) into a 422 located at the body.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import Request, Response
from fastapi.routing import APIRoute
from pydantic_core import from_json


class JsonRequest(Request):
    """A request whose ``json()`` is pydantic's parser, its failures raised as :class:`json.JSONDecodeError`."""

    async def json(self) -> Any:
        """The body as JSON data; non-finite numbers are kept for the model to refuse."""
        if not hasattr(self, "_json"):
            body = await self.body()
            try:
                self._json = from_json(body, allow_inf_nan=True)
            except ValueError as exc:  # also UnicodeDecodeError, and numbers out of any range
                raise json.JSONDecodeError(str(exc).split(" at line ")[0], "", 0) from None
        return self._json


class JsonRoute(APIRoute):
    """An :class:`APIRoute` that hands its handler a :class:`JsonRequest`."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        """FastAPI's handler, given the request as a :class:`JsonRequest`."""
        handler = super().get_route_handler()

        async def route(request: Request) -> Response:
            return await handler(JsonRequest(request.scope, request.receive))

        return route
