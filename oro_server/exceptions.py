"""The knowledge core's errors: its branch of the project's one exception hierarchy.

The root, :class:`~contracts.errors.OroError`, and its branches, one per HTTP status, live in
:mod:`contracts.errors` (each class carries its HTTP ``status`` and its wire ``kind``); the
core's own errors hang under them, and every wire layer (REST, the ORO socket protocol) answers
them at their class's status; nothing else catches broadly.

    OroError                       (contracts.errors)
    ├── BadRequest                 the caller sent something wrong (HTTP 400)
    │   ├── ParseError             a statement or pattern does not parse: names the statement and
    │   │   │                      the column (a lone surrogate, not a character, is one)
    │   │   └── UnknownPrefix      a prefixed name whose prefix is not declared
    │   ├── InvalidStatement       parses, but cannot be stored (a variable in an added statement,
    │   │   │                      a literal as a subject, a statement over the length limit)
    │   │   └── IllTypedLiteral    a literal whose text is not a value of its XSD datatype
    │   │                          (``"maybe"^^xsd:boolean``): names the statement and datatype
    │   ├── FilterError            a FILTER constraint of a find is malformed
    │   ├── InvalidArgument        another argument is out of range (a negative lifespan, an
    │   │   │                      unknown trigger, an empty pattern list)
    │   │   └── InvalidModelName   a name outside the model-name grammar
    │   │                          (:data:`oro_server.models.MODEL_NAME_RULE`), given as a model
    │   │                          or made an agent by a statement (which it then names)
    │   └── OntologyError          an ontology file cannot be read or parsed
    ├── NotFound                   (HTTP 404)
    │   ├── UnknownModel           no model by that name
    │   └── UnknownTerm            the term appears nowhere in the model
    ├── Conflict                   (HTTP 409)
    │   ├── InconsistentChange     a change was refused because it makes a model inconsistent
    │   └── ModelExists            creating a model that already exists, when asked to refuse
    └── Unavailable                (HTTP 503)
        ├── QueryTimeout           a query ran past the time it was given
        └── StorageError           the durable store failed underneath (disk full, corrupt data)

Each error carries a human message and a ``detail`` mapping with machine-readable fields (the
statement, the column, the model, ...). Messages name what is wrong and where.
"""

from __future__ import annotations

from contracts.errors import BadRequest, Conflict, NotFound, Unavailable


class ParseError(BadRequest):
    """A statement or pattern does not follow ORO's short syntax."""

    kind = "parse_error"

    def __init__(self, statement: str, column: int, reason: str) -> None:
        pointer = f"{statement}\n{' ' * (column - 1)}^"
        super().__init__(
            f"cannot parse statement {statement!r} at column {column}: {reason}\n{pointer}",
            statement=statement,
            column=column,
            reason=reason,
        )
        self.statement = statement
        self.column = column
        self.reason = reason


class UnknownPrefix(ParseError):
    kind = "unknown_prefix"


class InvalidStatement(BadRequest):
    kind = "invalid_statement"


class IllTypedLiteral(InvalidStatement):
    """A literal of an XSD datatype whose lexical form is not one of that datatype's values."""

    kind = "ill_typed_literal"


class FilterError(BadRequest):
    kind = "filter_error"


class InvalidArgument(BadRequest):
    kind = "invalid_argument"


class InvalidModelName(InvalidArgument):
    """A model name that breaks the model-name grammar; ``detail``: ``model``, ``rule``."""

    kind = "invalid_model_name"


class UnknownModel(NotFound):
    kind = "unknown_model"

    def __init__(self, model: str) -> None:
        super().__init__(f"no model named {model!r}", model=model)
        self.model = model


class UnknownTerm(NotFound):
    kind = "unknown_term"


class InconsistentChange(Conflict):
    kind = "inconsistent"


class ModelExists(Conflict):
    kind = "model_exists"


class QueryTimeout(Unavailable):
    kind = "timeout"


class OntologyError(BadRequest):
    kind = "ontology_error"


class StorageError(Unavailable):
    kind = "storage_error"
