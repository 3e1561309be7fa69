"""The request body limits: a larger body gets 413 before it is read whole; on a route that takes
JSON, a body of another media type 415; a JSON body that is no text in its encoding, or nested
deeper than the depth limit, 400 before any parser sees it.

:class:`BodyLimit` checks, in this order, once for every route (FastAPI's and the hot ones):

* the size: over ``max_bytes``, 413 ``too_large``;
* the media type: a body sent to a route that takes JSON (:func:`takes_json_body`) must be
  ``application/json`` or ``application/*+json``; any other, or none (no ``Content-Type``
  header: ``curl -d`` sends a form type, and FastAPI reads such a body as bytes, not JSON), is
  415 ``unsupported_media_type``, naming the type given and the types accepted
  (:func:`media_type_error`);
* the encoding: a JSON body must be text in the encoding JSON's first bytes show (UTF-8, with
  or without a BOM; UTF-16 or UTF-32 with theirs), else 400 ``invalid_encoding``, naming the
  encoding, the byte offset and what is wrong there (:func:`encoding_error`);
* the depth (:func:`contracts.limits.json_too_deep`), 400 ``json_too_deep``.
"""

from __future__ import annotations

import json
import re
from typing import Any, Final

from fastapi import params
from fastapi.routing import APIRoute, iter_route_contexts
from starlette.routing import BaseRoute
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from contracts.error_body import body_of
from contracts.errors import BadRequest, OroError, TooLarge, UnsupportedMediaType
from contracts.limits import json_too_deep

#: the media types a JSON body may be sent as (a ``charset`` parameter or none)
JSON_MEDIA_TYPES: Final = ("application/json", "application/*+json")
#: JSON's encodings (as :func:`json.detect_encoding` names them), as an error names them
_ENCODING_NAMES: Final = {
    "utf-8": "UTF-8",
    "utf-8-sig": "UTF-8",
    "utf-16": "UTF-16",
    "utf-16-le": "UTF-16LE",
    "utf-16-be": "UTF-16BE",
    "utf-32": "UTF-32",
    "utf-32-le": "UTF-32LE",
    "utf-32-be": "UTF-32BE",
}


class InvalidEncoding(BadRequest):
    """A JSON body that is no text in its encoding (``detail``: ``encoding``, ``byte_offset``,
    ``reason``)."""

    kind = "invalid_encoding"


def encoding_error(document: bytes) -> InvalidEncoding | None:
    """The 400 ``invalid_encoding`` for a JSON ``document`` that is no text in its encoding
    (UTF-8, or the UTF-16 or UTF-32 its first bytes show, as :func:`json.loads` reads it): a
    byte that starts no character (``\\xff``), a sequence cut short, an overlong form, a
    surrogate written in UTF-8, a code point past U+10FFFF. ``detail`` names the ``encoding``,
    the ``byte_offset`` (from the body's first byte) and the ``reason``. ``None`` for text."""
    if document.isascii():
        return None
    encoding = json.detect_encoding(document)
    # a UTF-8 BOM is UTF-8 itself: decoded with it, offsets count from the body's first byte
    codec = "utf-8" if encoding == "utf-8-sig" else encoding
    try:
        document.decode(codec)
    except UnicodeDecodeError as error:
        name = _ENCODING_NAMES.get(encoding, encoding)
        found = document[error.start : min(error.end, error.start + 4)]
        return InvalidEncoding(
            f"the JSON body is not valid {name}: byte offset {error.start} ({found.hex(' ')}): "
            f"{error.reason} (a JSON body must be UTF-8, or UTF-16 or UTF-32 with a BOM)",
            encoding=name,
            byte_offset=error.start,
            reason=error.reason,
        )
    return None


def media_type_error(content_type: bytes | None) -> UnsupportedMediaType:
    """The 415 ``unsupported_media_type`` for a body of ``content_type`` (``None``: the request
    had no ``Content-Type``) sent to a route that takes JSON."""
    given = content_type.decode("latin-1") if content_type else None
    sent = f"Content-Type {given!r}" if given else "no Content-Type"
    return UnsupportedMediaType(
        f"this route takes a JSON body, sent as {' or '.join(JSON_MEDIA_TYPES)}; the request "
        f"has {sent}",
        content_type=given,
        accepted=list(JSON_MEDIA_TYPES),
    )


def is_json_media_type(content_type: bytes | None) -> bool:
    """Whether a body of this content type is JSON: ``application/json`` or
    ``application/*+json``, whatever the parameters (as FastAPI reads it as JSON)."""
    if not content_type:
        return False
    media = content_type.split(b";", 1)[0].strip().lower()
    main, slash, sub = media.partition(b"/")
    return main == b"application" and bool(slash) and (sub == b"json" or sub.endswith(b"+json"))


def takes_json_body(route: BaseRoute) -> bool:
    """Whether ``route`` reads its body as JSON: a FastAPI route with a body parameter that is
    no form field or file (a route reading the raw request, as SPARQL's, has none)."""
    return isinstance(route, APIRoute) and _reads_json(route.body_field)


def _reads_json(body_field: Any) -> bool:
    return body_field is not None and not isinstance(body_field.field_info, params.Form)


def route_path(scope: Scope) -> str:
    """The path a route matches: the request's, without the app's root path (as Starlette)."""
    path: str = scope["path"]
    root: str = scope.get("root_path", "")
    if root and path.startswith(root) and path != root and path[len(root)] == "/":
        return path[len(root) :]
    return path


#: a route by what a request must match: its path's pattern and its methods
_RouteKey = tuple["re.Pattern[str]", frozenset[str]]


def json_routes(app: object) -> list[_RouteKey]:
    """The routes of ``app`` that take JSON, as FastAPI routes them (those of the routers it
    includes, with their prefixes): each one's path pattern and methods."""
    router = getattr(app, "router", None)
    return [
        (route.path_regex, frozenset(route.methods or ()))
        for route in iter_route_contexts(getattr(router, "routes", ()))
        if isinstance(route.original_route, APIRoute)
        and _reads_json(getattr(route, "body_field", None))
    ]


class BodyLimit:
    """ASGI middleware: refuse bodies over ``max_bytes`` (by Content-Length, or as they stream)
    with 413; a body of another media type than JSON, to a route of the app that takes JSON,
    with 415; a JSON body that is no text with 400; and (``max_json_depth``) one nested deeper
    than that with 400 (module docstring). The routes are the app's that the request went to
    (the scope's ``app``), so it is mounted on the app itself."""

    def __init__(self, app: ASGIApp, max_bytes: int, max_json_depth: int | None = None) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.max_json_depth = max_json_depth
        #: the app's routes that take JSON, found at the first body of another type (an app
        #: builds its middleware at its first request, when its routes are all there)
        self._json_routes: list[_RouteKey] | None = None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        content_type: bytes | None = None
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = 0
                if declared > self.max_bytes:
                    await self._refuse(send, declared)
                    return
            elif name == b"content-type":
                content_type = value
        # Read the body before the app does (it is at most max_bytes, so buffering it costs no
        # more than the app reading it), then replay it. Raising from inside the app's receive
        # would not do: FastAPI turns any error while it reads a body into a 400.
        chunks: list[bytes] = []
        received = 0
        pending: Message | None = None
        while True:
            message = await receive()
            if message["type"] != "http.request":
                pending = message  # the client went away: let the app see it
                break
            chunk = message.get("body", b"")
            received += len(chunk)
            if received > self.max_bytes:
                await self._refuse(send, received)
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        whole = chunks[0] if len(chunks) == 1 else b"".join(chunks)
        refused = self._refusal(scope, whole, content_type) if whole else None
        if refused is not None:
            await _answer(send, refused.status, body_of(refused))
            return
        replayed = False

        async def replay() -> Message:
            nonlocal replayed, pending
            if not replayed:
                replayed = True
                if pending is None:
                    return {"type": "http.request", "body": whole, "more_body": False}
            if pending is not None:
                message, pending = pending, None
                return message
            return await receive()

        await self.app(scope, replay, send)

    def _refusal(self, scope: Scope, whole: bytes, content_type: bytes | None) -> OroError | None:
        """The error a non-empty body gets before any route sees it, or ``None``."""
        if not is_json_media_type(content_type):
            return media_type_error(content_type) if self._for_json_route(scope) else None
        refused: OroError | None = encoding_error(whole)
        if refused is None and self.max_json_depth is not None:
            refused = json_too_deep(whole, self.max_json_depth)
        return refused

    def _for_json_route(self, scope: Scope) -> bool:
        """Whether the request of ``scope`` is for one of its app's routes that take JSON."""
        if self._json_routes is None:
            self._json_routes = json_routes(scope.get("app"))
        path, method = route_path(scope), scope["method"]
        return any(
            method in methods and pattern.match(path) for pattern, methods in self._json_routes
        )

    async def _refuse(self, send: Send, size: int) -> None:
        refused = TooLarge(
            f"the request body ({size} bytes) is over the {self.max_bytes} byte limit",
            limit_bytes=self.max_bytes,
            size_bytes=size,
        )
        await _answer(send, refused.status, body_of(refused))


async def _answer(send: Send, status: int, content: dict[str, object]) -> None:
    """An error answered from the middleware (no route has run)."""
    payload = json.dumps(content).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(payload)).encode()),
            ],
        }
    )
    await send({"type": "http.response.body", "body": payload})
