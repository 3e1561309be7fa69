"""Terms on the wire: short names for resources (``B_BOX``, ``rdf:type``), JSON values for
literals (``true``, ``42``, ``"white"``)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

from contracts.errors import OroError
from oro_server.models import check_model_name
from oro_server.namespaces import python_value, short_name
from oro_server.types import Term, Triple

if TYPE_CHECKING:
    from oro_server.kb import KnowledgeBase

JSONValue = str | int | float | bool


#: how many terms' wire values :func:`value` remembers before it starts again
_VALUES_KEPT = 65_536
_VALUES: dict[Term, JSONValue] = {}


def value(term: Term) -> JSONValue:
    """``term`` on the wire (:func:`~oro_server.namespaces.python_value`), remembered: every
    model's events after a frame bring the same terms."""
    found = _VALUES.get(term)
    if found is None:
        if len(_VALUES) >= _VALUES_KEPT:
            _VALUES.clear()
        found = _VALUES[term] = python_value(term)
    return found


def statement(triple: Triple) -> str:
    """A triple in ORO's short syntax, parseable back (literals in Turtle form)."""
    return " ".join(short_name(t) for t in triple)


def statements(triples: Iterable[Triple]) -> list[str]:
    return sorted(statement(t) for t in triples)


def binding(row: Mapping[str, Term]) -> dict[str, JSONValue]:
    return {name: value(term) for name, term in row.items()}


def models_asked(given: str | None) -> frozenset[str] | None:
    """A ``?models=`` parameter, model names joined by commas (blanks around each dropped), as
    a set; ``None`` for none given or an empty one (every model).

    :raises InvalidModelName: a name that is not a model's
    """
    if given is None or given == "":
        return None
    return frozenset(check_model_name(name.strip()) for name in given.split(","))


def models_known(given: str | None, kb: KnowledgeBase) -> frozenset[str] | None:
    """:func:`models_asked`, each a model ``kb`` has; else the first that is not, in the order
    given, raises what a model's own route answers for it (404 ``unknown_model``; 400
    ``invalid_model_name`` for no model name, or a chain the server allows no model for), its
    ``detail["field"]`` the parameter, ``models``."""
    if given is None or given == "":
        return None
    for name in given.split(","):
        try:
            kb.model_name(name.strip())
        except OroError as error:
            error.detail = {**error.detail, "field": "models"}
            raise
    return models_asked(given)
