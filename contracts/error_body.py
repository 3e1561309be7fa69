"""The error body every server of the project answers: ``{"error", "message", "detail"}``.

``error`` is the error's kind (:attr:`contracts.errors.OroError.kind`), ``message`` says what
is wrong and where, for a person, and ``detail`` says the same in machine-readable fields. The
body is always encodable as JSON in UTF-8 (:func:`body`). Pure functions of the standard library:
the HTTP servers, the websockets and the query processes build their answers with them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from contracts.errors import OroError


def body(kind: str, message: str, detail: Any) -> dict[str, Any]:
    """The error body: ``{"error", "message", "detail"}``, always encodable as JSON in UTF-8.

    An error may echo what it refuses (a statement, a model name, a frame's field), and that may
    hold what neither JSON nor UTF-8 can carry: a non-finite float becomes its text (``"nan"``,
    ``"inf"``), a lone surrogate (no character: JSON's ``"\\ud800"`` gives one) its escape, as
    ``\\ud800`` written out, in every string of the body, keys included."""
    return {"error": kind, "message": wire_text(message), "detail": wire_safe(detail)}


def body_of(error: OroError) -> dict[str, Any]:
    """The error body of ``error``: its kind, its message and its detail (:func:`body`)."""
    return body(error.kind, error.message, dict(error.detail))


def wire_text(value: str) -> str:
    """``value``, with a lone surrogate written out as its escape (``\\ud800``)."""
    if value.isascii():
        return value
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        return value.encode("utf-8", "backslashreplace").decode("utf-8")
    return value


def wire_safe(value: Any) -> Any:
    """``value`` with what JSON in UTF-8 cannot carry written out (see :func:`body`)."""
    if isinstance(value, str):
        return wire_text(value)
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if isinstance(value, dict):
        return {wire_safe(k): wire_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [wire_safe(v) for v in value]
    return value


def schema_body(errors: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The 422 body for pydantic's validation errors: each problem's field (its path, dotted)
    and what is wrong with it (also what a websocket answers a message of the wrong shape)."""
    problems = [
        {"field": ".".join(str(p) for p in e.get("loc", ())), "problem": e.get("msg", "")}
        for e in errors
    ]
    message = "; ".join(f"{p['field']}: {p['problem']}" for p in problems)
    return body("schema", f"invalid request: {message}", problems)
