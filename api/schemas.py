"""The request and response bodies of the REST API (see ``docs/http-api.md``).

Requests are strict (a string is not a number, one string is not a list) and refuse unknown
fields, so a misspelled field is a 422 that names it. Lists are capped: a body is also capped in
bytes (:mod:`serving.body_limit`), but a cap per list says *which* list is too long. What a
statement or a pattern means is not checked here: the core parses them and names the one that is
wrong (400).

Terms in responses are short names (``W_BOX``, ``rdf:type``) and literals JSON values.
"""

from __future__ import annotations

from typing import Annotated, Final, Literal

from pydantic import BaseModel, ConfigDict, Field

from api.terms import JSONValue
from contracts.enums import ChangeKind, LookupKind, Memory

#: The most statements one change (``add``, ``remove`` or ``update``) or one check may hold.
MAX_STATEMENTS: Final = 10_000
#: The most patterns, selected variables or filters one find may hold.
MAX_PATTERNS: Final = 256
#: The most candidates one ``discriminate`` may compare.
MAX_CANDIDATES: Final = 1_000

Statements = Annotated[
    list[str],
    Field(max_length=MAX_STATEMENTS, description="statements in ORO's short syntax"),
]
Patterns = Annotated[
    list[str],
    Field(
        max_length=MAX_PATTERNS,
        description="patterns in ORO's short syntax (`?x` variables, `*` wildcards)",
    ),
]
Binding = dict[str, JSONValue]


class _Request(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class _Response(BaseModel):
    model_config = ConfigDict(frozen=True)


# --- requests ---------------------------------------------------------------------------------


class StatementsRequest(_Request):
    """One atomic change: removals, then additions and updates, in every target model."""

    add: Statements = Field(default_factory=list)
    remove: Annotated[
        list[str],
        Field(max_length=MAX_STATEMENTS, description="statements or patterns (`*`, `?x`)"),
    ] = Field(default_factory=list)
    update: Annotated[
        list[str],
        Field(
            max_length=MAX_STATEMENTS,
            description="statements whose functional property replaces the current value",
        ),
    ] = Field(default_factory=list)
    lifespan: float | None = Field(
        None, description="seconds the added statements live (wins over `memory`)"
    )
    memory: Annotated[Memory | None, Field(strict=False)] = Field(
        None, description="memory profile of the added statements (`longterm`: forever)"
    )
    refuse_inconsistent: bool = Field(
        False, description="refuse the whole change (409) if it makes a model inconsistent"
    )


class ModelEdit(_Request):
    """What one model gets in a multi-model revision."""

    add: Statements = Field(default_factory=list)
    remove: Annotated[list[str], Field(max_length=MAX_STATEMENTS)] = Field(default_factory=list)
    update: Annotated[list[str], Field(max_length=MAX_STATEMENTS)] = Field(default_factory=list)


class RevisionRequest(_Request):
    """A different edit for each model, applied as one atomic revision."""

    changes: Annotated[dict[str, ModelEdit], Field(min_length=1, max_length=1_000)]
    refuse_inconsistent: bool = False


class FindRequest(_Request):
    patterns: Patterns
    vars: Annotated[list[str], Field(max_length=MAX_PATTERNS)] | None = Field(
        None, description="variables to return (default: every named variable)"
    )
    filters: Annotated[list[str], Field(max_length=MAX_PATTERNS)] = Field(
        default_factory=list, description="SPARQL FILTER expressions (`?x != :W_BOX`)"
    )


class CheckRequest(_Request):
    statements: Annotated[
        list[str],
        Field(max_length=MAX_STATEMENTS, description="statements or patterns that must all hold"),
    ]


class DiscriminateRequest(_Request):
    candidates: Annotated[list[str], Field(max_length=MAX_CANDIDATES)]


class HistoryFindRequest(FindRequest):
    time: float = Field(allow_inf_nan=False, description="epoch seconds")


# --- responses --------------------------------------------------------------------------------


class Health(_Response):
    status: Literal["ok"] = "ok"
    models: int
    revision: int
    version: str


class ModelList(_Response):
    models: list[str]
    #: each model's chain of agents (``myself``: ``[]``, ``PATRICK~BOB``: ``["PATRICK", "BOB"]``)
    chains: dict[str, list[str]] = {}


class ModelCreated(_Response):
    model: str
    created: bool


class ModelDeleted(_Response):
    model: str
    deleted: bool


class ModelChanges(_Response):
    added: list[str]
    removed: list[str]
    inferred_added: list[str]
    inferred_removed: list[str]


class RevisionResult(_Response):
    revision: int
    created_models: list[str]
    changes: dict[str, ModelChanges]


class FindResult(_Response):
    results: list[Binding]


class CheckResult(_Response):
    holds: bool


class About(_Response):
    term: str
    statements: list[str]


class LookupMatch(_Response):
    id: str
    kind: LookupKind
    label: str


class LookupResult(_Response):
    results: list[LookupMatch]


class Label(_Response):
    term: str
    label: str


class ClassesOf(_Response):
    term: str
    classes: list[str]


class InstancesOf(_Response):
    model_config = ConfigDict(frozen=True, validate_by_name=True, validate_by_alias=True)

    class_: str = Field(alias="class")
    instances: list[JSONValue]


class Hierarchy(_Response):
    model_config = ConfigDict(frozen=True, validate_by_name=True, validate_by_alias=True)

    class_: str = Field(alias="class")
    classes: list[str]


class Similarity(_Response):
    property: str
    value: JSONValue


class Similarities(_Response):
    similarities: list[Similarity]


class Difference(_Response):
    property: str
    values: dict[str, list[JSONValue]]


class Differences(_Response):
    differences: list[Difference]


class Discrimination(_Response):
    complete: list[str]
    partial: list[str]
    values: dict[str, dict[str, list[JSONValue]]]


class InconsistencyOut(_Response):
    rule: str
    message: str
    statements: list[str]


class Consistency(_Response):
    consistent: bool
    inconsistencies: list[InconsistencyOut]


class Facts(_Response):
    statements: list[str]


class HistoryEntry(_Response):
    revision: int
    time: float
    change: ChangeKind
    statement: str
    expires_at: float | None


class History(_Response):
    entries: list[HistoryEntry]


class HistoryFindResult(_Response):
    time: float
    results: list[Binding]


# --- several finds at one revision (``POST /finds``) --------------------------------------------

#: The most finds one ``POST /finds`` may hold.
MAX_FINDS: Final = 256


class FindItem(FindRequest):
    """One find of a batch: a find's body, and the model it asks."""

    model: str = Field(description="the model asked (`myself`, `PATRICK`, `PATRICK~BOB`)")


class FindsRequest(_Request):
    """Several finds, over any models, answered together at one revision."""

    finds: Annotated[list[FindItem], Field(min_length=1, max_length=MAX_FINDS)]


class FindsResult(_Response):
    #: the revision every answer is at: the server's last, with nothing written in between
    revision: int
    #: each find's answer, in the order asked: what its ``/models/{model}/find`` answers
    results: list[FindResult]
