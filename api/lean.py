"""A lean route for the hot paths: what FastAPI would do with the request, done directly.

The add and find routes run at perception rate, and FastAPI's general request handling
(its dependency solver, the body read as JSON then validated, the response encoded) costs more
than the knowledge base's own work on a small request. :class:`LeanRoute` is an ``APIRoute``
(the OpenAPI document describes its parameters, body and answer as FastAPI sees them) whose
handler supports only the narrow shape the hot routes have, and refuses any other when the app
is built:

- path parameters annotated ``str`` (taken from the route's match);
- one body parameter, a pydantic model: its JSON bytes validated in one step
  (``model_validate_json``), with FastAPI's rules for the content type, an empty body and a body
  that does not parse, and its errors named ``body.<field>`` as FastAPI names them;
- dependencies ``Annotated[T, Depends(f)]`` where ``f`` takes the ``Request`` only;
- no route or router dependencies but the token check, which a lean route makes itself.

The endpoint returns a ready :class:`~starlette.responses.Response` (see :func:`json_response`).
Errors raised go to the app's exception handlers, as from any route.
"""

from __future__ import annotations

import inspect
import json
from collections.abc import Awaitable, Callable, Coroutine, Mapping, Sequence
from typing import Annotated, Any, Final, TypeVar, get_args, get_origin, get_type_hints

import pydantic_core
from fastapi import Request, Response
from fastapi.exceptions import RequestValidationError
from fastapi.params import Depends
from fastapi.routing import APIRoute
from pydantic import BaseModel, ValidationError
from starlette.exceptions import HTTPException
from starlette.requests import ClientDisconnect

from api.auth import check_token, is_token_check
from api.settings import ServerSettings
from contracts.errors import JsonTooDeep

Dependency = Callable[[Request], Awaitable[Any]]

_JSON: Final = "application/json"

M = TypeVar("M", bound=BaseModel)


def json_response(content: object, status_code: int = 200) -> Response:
    """``content`` (plain data, or pydantic models) as JSON bytes, encoded once, in Rust.

    Always valid JSON: a non-finite float (none reaches here: literals' values are finite or
    their text) would be a string, ``"NaN"`` or ``"Infinity"``, never a bare ``NaN``."""
    data = pydantic_core.to_json(content, inf_nan_mode="strings")
    return Response(data, status_code, media_type=_JSON)


class LeanRoute(APIRoute):
    """An ``APIRoute`` whose request handling is the lean one above (use as ``route_class``)."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        return self.lean_handler()

    def lean_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        """The request handler: the token checked, the endpoint called, its response returned
        (also what :class:`~api.hot_paths.HotPaths` runs, ahead of FastAPI's routing)."""
        others = [d for d in self.dependencies if not is_token_check(d)]
        if others:
            raise TypeError(
                f"lean route {self.path}: route dependencies ({others}) are not run by a lean "
                "route (it checks the token itself)"
            )
        call = _CallPlan.of(self.endpoint, set(self.param_convertors))

        async def handler(request: Request) -> Response:
            settings: ServerSettings = request.app.state.settings
            if settings.token:  # without a token there is nothing to check
                check_token(request)
            response = await call(request)
            if not isinstance(response, Response):
                raise TypeError(f"lean route {self.path}: the endpoint must return a Response")
            return response

        return handler


class _CallPlan:
    """How to call one endpoint from a request: each parameter's source, found once."""

    def __init__(
        self,
        endpoint: Callable[..., Awaitable[Any]],
        path: Sequence[str],
        body: tuple[str, type[BaseModel]] | None,
        dependencies: Mapping[str, Dependency],
    ) -> None:
        self._endpoint = endpoint
        self._path = tuple(path)
        self._body = body
        self._dependencies = tuple(dependencies.items())

    @classmethod
    def of(cls, endpoint: Callable[..., Any], path_params: set[str]) -> _CallPlan:
        name = getattr(endpoint, "__qualname__", repr(endpoint))
        if not inspect.iscoroutinefunction(endpoint):
            raise TypeError(f"lean route endpoint {name} must be async")
        hints = get_type_hints(endpoint, include_extras=True)
        path: list[str] = []
        body: tuple[str, type[BaseModel]] | None = None
        dependencies: dict[str, Dependency] = {}
        for parameter in inspect.signature(endpoint).parameters.values():
            hint = hints.get(parameter.name)
            if parameter.name in path_params and hint is str:
                path.append(parameter.name)
            elif isinstance(hint, type) and issubclass(hint, BaseModel) and body is None:
                body = (parameter.name, hint)
            elif (dependency := _dependency(hint)) is not None:
                dependencies[parameter.name] = dependency
            else:
                raise TypeError(
                    f"lean route endpoint {name}: parameter {parameter.name!r} ({hint!r}) is "
                    "not a str path parameter, the one body model, or Depends(f(request))"
                )
        return cls(endpoint, path, body, dependencies)

    async def __call__(self, request: Request) -> Any:
        arguments: dict[str, Any] = {}
        if self._path:
            given = request.path_params
            for name in self._path:
                arguments[name] = given[name]
        if self._body is not None:
            name, model = self._body
            arguments[name] = parse_body(model, await read_body(request), _content_type(request))
        for name, dependency in self._dependencies:
            arguments[name] = await dependency(request)
        return await self._endpoint(**arguments)


async def read_body(request: Request) -> bytes:
    """The request's body, read whole from its ``receive`` (kept on the request, so that its
    ``body()`` gives it again); a client gone meanwhile is Starlette's ``ClientDisconnect``."""
    chunks: list[bytes] = []
    receive = request.receive
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            raise ClientDisconnect()
        chunks.append(message.get("body", b""))
        if not message.get("more_body", False):
            break
    body = chunks[0] if len(chunks) == 1 else b"".join(chunks)
    request._body = body  # what Request.body() reads first
    return body


def _content_type(request: Request) -> str | None:
    for name, value in request.scope["headers"]:
        if name == b"content-type":
            text: str = value.decode("latin-1")
            return text
    return None


def _dependency(hint: object) -> Dependency | None:
    if get_origin(hint) is not Annotated:
        return None
    marks = [m for m in get_args(hint)[1:] if isinstance(m, Depends)]
    if len(marks) != 1 or marks[0].dependency is None:
        return None
    dependency = marks[0].dependency
    parameters = list(inspect.signature(dependency).parameters.values())
    if not inspect.iscoroutinefunction(dependency) or len(parameters) != 1:
        return None
    if get_type_hints(dependency).get(parameters[0].name) is not Request:
        return None
    return dependency


def parse_body(model: type[M], raw: bytes, content_type: str | None) -> M:
    """``raw`` validated as ``model``, with the outcome FastAPI gives a JSON body.

    The bytes go to pydantic's JSON validator in one step; only when they fail there are they
    parsed and validated again FastAPI's way (``json.loads``, then the model), which names the
    problems as FastAPI names them (and takes a BOM or UTF-16 as it does). FastAPI's rules: an
    empty body is a missing body; a body whose content type is not JSON (``application/json``
    or ``application/*+json``) is validated as bytes (so it is refused); a body that does not
    parse is a ``json_invalid`` error at its position; bytes that are not text are a 400. Every
    error's location starts with ``body``. A body nested too deep for ``json.loads`` is 400
    ``json_too_deep``. Under the app, :class:`~serving.body_limit.BodyLimit` refuses first what
    is no JSON by its media type (415), what is not text (naming the encoding and the byte) and
    what nests too deep (naming the limit), as for every route.
    """
    if not raw:
        raise _invalid([{"type": "missing", "loc": (), "msg": "Field required", "input": None}])
    if not _is_json(content_type):
        return _validated(model, raw)
    try:
        return model.model_validate_json(raw)
    except ValidationError:
        pass  # named below, as FastAPI names it
    try:
        data = json.loads(raw)
    except json.JSONDecodeError as error:
        raise RequestValidationError(
            [
                {
                    "type": "json_invalid",
                    "loc": ("body", error.pos),
                    "msg": "JSON decode error",
                    "input": {},
                    "ctx": {"error": error.msg},
                }
            ]
        ) from error
    except UnicodeDecodeError as error:
        raise HTTPException(400, "There was an error parsing the body") from error
    except RecursionError as error:  # the app's BodyLimit bounds the depth before: not there
        raise JsonTooDeep("the JSON body nests too deep to be parsed") from error
    return _validated(model, data)


def _validated(model: type[M], data: object) -> M:
    try:
        return model.model_validate(data, from_attributes=True)
    except ValidationError as error:
        raise _invalid(error.errors()) from None


def _invalid(errors: Sequence[Mapping[str, Any]]) -> RequestValidationError:
    return RequestValidationError([{**e, "loc": ("body", *e["loc"])} for e in errors])


def _is_json(content_type: str | None) -> bool:
    if not content_type:
        return False
    media = content_type.split(";", 1)[0].strip().lower()
    if media == _JSON:
        return True
    main, slash, sub = media.partition("/")
    return main == "application" and bool(slash) and sub.endswith("+json")
