"""The studio's error answers: one JSON shape, {"detail": {"message", "field"}}, never a trace.

`StudioError` carries an HTTP status; `InputError` (a bad scenario, parameter or model spec)
becomes 422 naming its field; a malformed request body becomes 422 naming the body field (400
for a body that is not even text, or nested too deep to parse); an unknown address 404 and a
method it does not take 405, in the same shape; anything unexpected becomes 500 with one
line, the traceback going to the server's log only.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Callable
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException

from gamellm.errors import InputError

log = logging.getLogger("gamellm.studio")
_FIELD = re.compile(r"^([A-Za-z_][\w\-]*(?:\[\d+\])*(?:\.[\w\-]+(?:\[\d+\])*)*): ")


class StudioError(Exception):
    """An answer other than 200: status, one-line message, and the field it is about."""

    def __init__(self, status: int, message: str, field: str | None = None, **extra: Any) -> None:
        super().__init__(message)
        self.status, self.message, self.field = status, message, field
        self.extra = extra  # more for the page, e.g. the YAML line of a scenario error


def not_found(what: str) -> StudioError:
    return StudioError(404, f"{what}: not found")


def field_of(message: str) -> str | None:
    """The field a one-line error names at its start ("players[1].x0: expected ..."), if any."""
    match = _FIELD.match(message)
    return match.group(1) if match else None


def error_body(message: str, field: str | None = None, **extra: Any) -> dict[str, Any]:
    return {"detail": {"message": message, "field": field, **extra}}


def _validation_message(exc: RequestValidationError) -> tuple[str, str | None]:
    errors = exc.errors()
    if not errors:
        return "the request body is not valid", None
    first = errors[0]
    loc = [str(part) for part in first.get("loc", ()) if part != "body"]
    kind = str(first.get("type", ""))
    if kind == "json_invalid":
        return "body: not valid JSON", "body"
    field = ".".join(loc) or "body"
    if kind == "extra_forbidden":
        return f"{field}: unknown field", field
    text = str(first.get("msg", "invalid value"))
    return f"{field}: {text[0].lower() + text[1:] if text else text}", field


def install(app: FastAPI, redact: Callable[[str], str] = lambda text: text) -> None:
    """Register the handlers on `app`; `redact` takes server paths out of the messages."""

    @app.exception_handler(StudioError)
    async def _studio(request: Request, exc: StudioError) -> JSONResponse:
        body = error_body(redact(exc.message), exc.field, **exc.extra)
        return JSONResponse(body, status_code=exc.status)

    @app.exception_handler(InputError)
    async def _input(request: Request, exc: InputError) -> JSONResponse:
        message = redact(" ".join(str(exc).split()))
        return JSONResponse(error_body(message, field_of(message)), status_code=422)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException) -> JSONResponse:
        if exc.status_code == 400:
            message, field = "body: not valid JSON (not UTF-8 text, or nested too deep)", "body"
        elif exc.status_code == 404:
            message, field = f"{request.url.path}: not found", None
        elif exc.status_code == 405:
            message, field = f"{request.method} {request.url.path}: method not allowed", None
        else:
            message, field = " ".join(str(exc.detail).split()), None
        return JSONResponse(
            error_body(redact(message), field), status_code=exc.status_code, headers=exc.headers
        )

    @app.exception_handler(RequestValidationError)
    async def _body(request: Request, exc: RequestValidationError) -> JSONResponse:
        message, field = _validation_message(exc)
        return JSONResponse(error_body(redact(message), field), status_code=422)

    @app.exception_handler(Exception)
    async def _bug(request: Request, exc: Exception) -> JSONResponse:
        log.exception("studio: unexpected error on %s %s", request.method, request.url.path)
        message = f"internal error ({type(exc).__name__}); the server log has the details"
        return JSONResponse(error_body(message), status_code=500)
