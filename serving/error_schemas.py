"""The error body's schemas, as the API description shows them (:mod:`serving.responses`).

The body itself is built by :func:`contracts.error_body.body`; these models describe it.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class _Response(BaseModel):
    model_config = ConfigDict(frozen=True)


class Error(_Response):
    """Every error the server answers (but a request's schema, :class:`SchemaError`): its kind,
    a message naming what is wrong and where, and the same in machine-readable fields."""

    error: str = Field(
        description="the kind of error: `parse_error`, `unknown_model`, `too_large`, ..."
    )
    message: str = Field(description="what is wrong and where, for a person")
    detail: dict[str, Any] = Field(
        description="what is wrong, as fields: the statement, the column, the model, the limit"
    )


class SchemaProblem(_Response):
    field: str = Field(description="where, dotted: `body.add.0`, `query.direct`")
    problem: str


class SchemaError(_Response):
    """A request that does not fit its schema (422): each problem names its field."""

    error: Literal["schema"]
    message: str
    detail: list[SchemaProblem]
