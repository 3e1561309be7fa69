"""The root of the project's one exception hierarchy, and its branches, one per HTTP status.

Every error raised on purpose, by the core, a server or the geometry worker, is an
:class:`OroError`. Each class declares its wire ``kind`` (the ``"error"`` of the error body,
:func:`contracts.bodies.body`) and its HTTP ``status``; a subclass inherits both and overrides
``kind``, so the status of any error is ``error.status`` and nothing maps a class to a status
by name. The branches below are the statuses; the specific errors hang under them where they
are raised (the core's in :mod:`oro_server.exceptions`, the worker's in
``geometry.exceptions``, the servers' own in :mod:`api.errors` and :mod:`serving`)::

    OroError                    500  error            (no branch: a failure of the server)
    ├── BadRequest              400  bad_request      the caller sent something wrong
    │   └── JsonTooDeep         400  json_too_deep    a JSON document nested past the limit
    │                                                 (:func:`contracts.limits.json_too_deep`)
    ├── Unauthorized            401  unauthorized     no token, or not the server's
    ├── NotFound                404  not_found        no such model, term, path, ...
    ├── NotAcceptable           406  not_acceptable   no format the ``Accept`` header takes
    ├── Conflict                409  conflict         refused by the state it would change
    ├── TooLarge                413  too_large        a body or message over the size limit
    ├── UnsupportedMediaType    415  unsupported_media_type
    │                                                 a body of a media type the route does not
    │                                                 take (``detail``: the one given, the ones
    │                                                 accepted)
    ├── BadGateway              502  bad_gateway      the server behind this one refused
    └── Unavailable             503  unavailable      not now: past a time limit, no worker
                                                      running, the store failing underneath

Each error carries a human ``message`` and a ``detail`` mapping with machine-readable fields
(the statement, the column, the model, the limit, ...). Messages name what is wrong and where.
This module imports nothing but the standard library.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


class OroError(Exception):
    """Base of every error the project raises on purpose: ``message``, ``detail``, and the
    class's ``kind`` and ``status`` (module docstring)."""

    #: the error body's ``"error"``: what kind of error this is, for a program
    kind: str = "error"
    #: the HTTP status the error is answered with
    status: int = 500

    def __init__(self, message: str, **detail: Any) -> None:
        super().__init__(message)
        self.message = message
        self.detail: Mapping[str, Any] = detail

    def __str__(self) -> str:
        return self.message


class BadRequest(OroError):
    """The caller sent something wrong: a statement that does not parse, a bad argument."""

    kind = "bad_request"
    status = 400


class JsonTooDeep(BadRequest):
    """A JSON document nested deeper than the limit (``detail``: ``max_json_depth``)."""

    kind = "json_too_deep"


class Unauthorized(OroError):
    """The server has a token and the request does not carry it."""

    kind = "unauthorized"
    status = 401


class NotFound(OroError):
    kind = "not_found"
    status = 404


class NotAcceptable(OroError):
    """No format the request's ``Accept`` header takes (``detail``: ``accept``,
    ``available``)."""

    kind = "not_acceptable"
    status = 406


class Conflict(OroError):
    kind = "conflict"
    status = 409


class TooLarge(OroError):
    """A body or message over the size limit (``detail``: ``limit_bytes``, ``size_bytes``)."""

    kind = "too_large"
    status = 413


class UnsupportedMediaType(OroError):
    """A body of a media type the route does not take (``detail``: ``content_type``, the one
    given or ``None``, and ``accepted``)."""

    kind = "unsupported_media_type"
    status = 415


class BadGateway(OroError):
    """The server behind this one (a geometry worker's knowledge server) refused."""

    kind = "bad_gateway"
    status = 502


class Unavailable(OroError):
    """Not now: a query past its time limit, no geometry worker running, the store failing."""

    kind = "unavailable"
    status = 503
